// A calibration made up for a synthetic frame (tests and the benchmark):
// the reference phase is the frame's own decoded phase less 0.05 fringe, so
// every decoded pixel gets a height of a few mm, through the per-pixel model
// 1/h = a + b/d (a = 1/500 per mm, b = 0.01 fringe per mm), and pinhole rays
// from a camera 500 mm above the centre of the frame.
#pragma once

#include "calib/calibration.hpp"

namespace fringe {

// cfg: the decoder's configuration (its pattern is copied); img: the frame.
Status synth_calibration(const fringe_decode_config &cfg, const fringe_image &img, calib::Calibration &cal);

} // namespace fringe
