// Board selection: the one place in the product that names every board.
// `--board sim` (default) builds the simulated head from a scene file;
// `--board rpi` builds the real head from its board file. Commands get a Head
// and never name a board themselves.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "cli.hpp"
#include "devices/head.hpp"

namespace fringe::cli {

struct Board {
	std::string name;   // "sim" or "rpi"
	std::string source; // the scene file or the board file
	Head head;
	// The simulator only: the ground truth under a pattern (height mm NaN
	// where nothing, lit-and-seen mask, 1 + index of the object seen in
	// objects); empty on a real board.
	std::function<Status(const RgbImage &pattern, cv::Mat &height_mm, cv::Mat &lit_seen, cv::Mat &object)> truth;
	std::vector<std::string> objects; // the scene's object names ("object N" when unnamed)
};

// The options open_board reads, for Args::only(), and their help text.
const std::vector<std::string> &board_option_keys();
const char *board_options_help();

// --board sim|rpi, --scene FILE (sim), --seed N (sim), --faults FILE (sim),
// --config FILE (rpi). Error::Usage for an unknown board. On sim, a
// non-empty scene replaces --scene and seed_offset is added to --seed (one
// head per scene of a sequence, e.g. calibrate-camera's board poses).
Status open_board(const Args &a, Board &out, const std::string &scene = "", uint64_t seed_offset = 0);

} // namespace fringe::cli
