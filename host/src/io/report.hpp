// Stage-by-stage report of one decode (after the thesis's figure 4.1): eight
// labelled tiles, four per row:
//   (a) input frame          (b) hue codes            (c) normalised intensity  (d) wrapped phase
//   (e) fringe orders        (f) absolute phase       (g) height                (h) validity
// Hue codes are drawn in the default pattern colours (code 0 red, 1 green,
// 2 blue, 3 magenta, 4 yellow, 5 cyan; unclassified black); N and the
// wrapped phase in grey (0 black, 1 or one turn white); orders, absolute
// phase and height in the Turbo map over their range (unknown dark grey);
// validity by flag (valid white, dark blue, saturated red, no order yellow,
// edge magenta, out of range cyan). A stage plane that was not recorded
// (decode without stages) is drawn as a grey tile saying so.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/scan_result.hpp"
#include "core/status.hpp"

namespace fringe {

struct ReportOptions {
	int tile_width = 480; // px; tiles are the frame scaled to this width (never enlarged past 2x)
};

Status render_report(const ScanResult &r, const ReportOptions &opt, cv::Mat &img);
Status write_report(const std::string &path, const ScanResult &r, const ReportOptions &opt);

} // namespace fringe
