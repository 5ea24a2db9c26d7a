// Colour calibration: the camera's channel mixing measured on the reference
// plane, for the decoder's colour stage (fringe/colour.h).
//
// On the bare plane (white, uniform) camera channel c at the peak of a fringe
// of pattern colour s, above the troughs' level, is
//     I_c(s) = sum_p M[c][p] colour_s[p] / 255  (times the plane's albedo and light),
// so with the decoded fringes as labels (order K -> colour seq[K]) the mean
// peak-minus-trough RGB of each colour gives k equations for the 3 x 3 mixing
// M (projector channel p -> camera channel c): crosstalk off the diagonal,
// white balance on it. M is normalised so that its largest diagonal entry is
// 1; the diagonal is the response the colour stage white-balances by.
#pragma once

#include <opencv2/core.hpp>

#include "core/decoder.hpp"
#include "core/status.hpp"
#include "fringe/fringe.h"

namespace fringe::calib {

struct ColourMixing {
	bool measured = false;
	double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}; // rows: camera R, G, B; columns: projector R, G, B
	long peak_pixels[FRINGE_MAX_K] = {};                 // fringe-peak pixels used per colour
};

// Fits mix from a reference-plane frame (CV_8UC3, BGR) and its decode with
// stage planes (order, wrapped). Error::NoFringes when a colour has fewer
// than 100 peak pixels or the colours do not span the three channels.
Status fit_colour_mixing(const cv::Mat &frame, const DecodeResult &dec, const fringe_pattern &pat,
			 ColourMixing &mix);

// The colour stage's configuration for a measured mixing: on, with its
// diagonal as the response.
fringe_colour_config colour_stage_config(const ColourMixing &mix);

} // namespace fringe::calib
