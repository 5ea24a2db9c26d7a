// Height-error metrics against ground truth (docs/method.md §6), shared by
// `fringe eval`, the demo and the end-to-end tests.
#pragma once

#include <cmath>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

struct HeightErrors {
	long lit_seen = 0;        // pixels lit and seen (inside the mask): the coverage denominator
	long valid = 0;           // of those, pixels with a finite measured and true height
	long outside = 0;         // finite measured heights where the truth is not lit-and-seen
	double mean_mm = NAN;     // mean of e = measured - true, over valid pixels
	double mean_abs_mm = NAN; // mean |e|
	double rms_mm = NAN;      // sqrt(mean e^2)
	double p95_mm = NAN;      // 95th percentile of |e| (nearest rank)
	double max_mm = NAN;      // max |e|
	double coverage = 0;      // valid / lit_seen (0 when nothing is lit and seen)
	double gross_rate = 0;    // fraction of valid pixels with |e| > gross_mm
};

// height_mm and truth_mm: CV_32FC1, NaN where invalid / nothing; lit_seen:
// CV_8UC1, nonzero where lit and seen; mask (optional, CV_8UC1, same size):
// only nonzero pixels count. Error::BadInput on a size or type mismatch.
Status height_errors(const cv::Mat &height_mm, const cv::Mat &truth_mm, const cv::Mat &lit_seen,
		     HeightErrors &out, const cv::Mat &mask = cv::Mat(), double gross_mm = 1.0);

// Fringe-order errors: a pixel whose decoded projector coding position
// (position_px, CV_32FC1 projector px, NaN where invalid: phase.tiff) is off
// the true one (truth_px, the simulator's proj_col or proj_row) by more than
// half a fringe period has a wrong order (its height is gross however good
// the demodulation).
struct OrderErrors {
	long compared = 0;     // pixels with a finite position and truth
	long wrong = 0;        // of them, off by more than period / 2
	double rate = 0;       // wrong / compared
	double worst_px = 0;   // largest |position - truth|, projector px
};
Status order_errors(const cv::Mat &position_px, const cv::Mat &truth_px, double period_px, OrderErrors &out);

} // namespace fringe
