// What `fringe decode`, `scan` and `stream` share: loading the calibration
// and its decoder, and turning a decoded frame into heights, points, files
// and an accuracy summary.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "boards.hpp"
#include "calib/calibration.hpp"
#include "cli.hpp"
#include "core/decoder.hpp"
#include "core/json.hpp"
#include "core/metrics.hpp"
#include "io/outputs.hpp"
#include "session/pipeline.hpp"
#include "session/scan_session.hpp"

namespace fringe::cli {

// The calibration (--calib FILE, required) checked against the camera size
// (0 = do not check), and a decoder for it (--threads N, default every core).
struct Calibrated {
	std::unique_ptr<calib::Calibration> cal;
	Decoder decoder;
	std::vector<std::string> warnings; // also printed on stderr when loaded
};
// A calibration without a camera model gives heights but no x, y: no
// cloud.ply is written and this is the warning.
extern const char *const kNoCameraWarning;
// The "warnings" list of a --json summary.
void warnings_json(Json &j, const Calibrated &c);
Status load_calibrated(const Args &a, uint32_t width, uint32_t height, Calibrated &out);

// For scan and stream: the head (--board ...), its calibration checked
// against the head's camera, and the (compensated) pattern to show in so.
Status open_calibrated_head(const Args &a, Board &board, Calibrated &c, ScanOptions &so);

// The band pipeline's options for these outputs (the points' colour only
// when a cloud or a mesh is written).
PipelineOptions pipeline_options(const OutputOptions &opt, bool stages);

// The frame judged and its heights and points (check_and_apply: after the
// band pipeline, or calib::apply after a plain decode), then the output files
// into dir (unless dir is empty). A frame in which nothing decodes is
// Error::NoFringes, and no file is written for it.
Status finish_result(const Calibrated &c, ScanResult &r, const OutputOptions &opt, const std::string &dir,
		     std::vector<std::string> *written, OutputSummary *summary);

// The counts of a finished result for the JSON summary: valid_pixels,
// points, and anchored (the share of proven fringes in runs of 2n that
// follow the sequence: near 1 for a clean frame, refused below 0.5).
void result_json(Json &j, const ScanResult &r, const OutputSummary &sum);

// Prints errors as text (stderr) and adds them to j (if given) as an object.
void report_errors(const Args &a, const std::string &name, const HeightErrors &e, Json *j);

} // namespace fringe::cli
