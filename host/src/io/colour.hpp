// Surface colour from a fringe frame.
//
// The projector lights the surface with fringes whose colour (each channel
// on or off, De Bruijn sequence) and intensity (raised cosine, peak at the
// fringe centre) vary along the coding direction; the camera sees
// albedo x illumination. So at the peak of a fringe whose colour includes
// channel c the camera's channel c is the surface's reflectance in c times
// the pattern's peak value, and between fringes it says nothing about c.
//
// Method (per line along the coding direction, per channel c):
//  1. Fringe peaks: pixels where V = max(R, G, B) is the maximum of V within
//     half a period on each side and stands at least `prominence` DN above
//     the minimum of V there.
//  2. Channel c is lit at a peak if c >= lit_fraction * V there (a red
//     fringe lights R only, a magenta one R and B). The value of c at the
//     peaks where it is lit samples the reflectance in c.
//  3. The colour of c at every pixel of the line is the linear interpolation
//     between the nearest lit samples of c before and after it (the upper
//     envelope of c through its lit peaks), held constant beyond the first
//     and the last sample. A channel with no lit sample on the line keeps
//     the frame's value.
// The result is the colour of the surface under white light of the
// pattern's peak value, at the resolution of the fringe spacing along the
// coding direction and of the pixel across it. It does not need the
// pattern's sequence, so it works for any alphabet and any run length.
#pragma once

#include <opencv2/core.hpp>

#include "core/decoder.hpp"
#include "core/status.hpp"

namespace fringe {

enum class CodingAxis {
	Auto,    // from the absolute phase's gradient (the decode)
	Rows,    // vertical fringes: the coding direction is along camera rows (x)
	Columns, // horizontal fringes: along camera columns (y)
};

struct ColourOptions {
	CodingAxis axis = CodingAxis::Auto;
	double period_px = 0;      // fringe period seen by the camera, px; 0 = from the decode's phase
	int prominence = 4;        // DN a fringe peak must stand above its surroundings
	double lit_fraction = 0.5; // channel c is lit at a peak if c >= lit_fraction * V
};

// Coding axis and period (camera px) measured from the absolute phase
// (median of the phase step between valid neighbours along each axis).
// Error::NoFringes if the decode has too few valid neighbours.
Status measure_fringes(const DecodeResult &dec, CodingAxis &axis, double &period_px);

// Estimates the surface colour (CV_8UC3, BGR) of frame (CV_8UC3, BGR).
// dec is used only for what opt leaves to measure (axis, period).
Status estimate_colour(const cv::Mat &frame, const DecodeResult &dec, const ColourOptions &opt,
		       cv::Mat &colour);
// The same for camera rows [y0, y1) of a frame whose coding axis is Rows,
// with the period given (2 .. 4096 px), into colour (allocated, frame's
// size): the band pipeline's step (session/pipeline.hpp).
void estimate_colour_rows(const cv::Mat &frame, double period_px, const ColourOptions &opt, int y0, int y1,
			  cv::Mat &colour);

} // namespace fringe
