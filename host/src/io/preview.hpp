// False-colour height preview: the height map in OpenCV's Turbo colour map
// (blue low, red high), invalid pixels dark grey, a colour bar on the right
// with ticks labelled in mm, and a title line with the range and the count of
// valid pixels.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

struct PreviewOptions {
	double lo_mm = NAN, hi_mm = NAN; // colour range; NaN = from the data
	double clip_percent = 0.5;       // automatic range: this percentile to 100 - it (0 = min, max)
	std::string title = "height";
};

// The range a preview would use: opt's where given, else percentiles of the
// valid heights. Returns false if nothing is valid.
bool height_range(const cv::Mat &height_mm, const PreviewOptions &opt, double &lo, double &hi);

// height (CV_32FC1, NaN invalid) to BGR with the Turbo map over [lo, hi]
// (clamped), invalid pixels `invalid`.
cv::Mat false_colour(const cv::Mat &height_mm, double lo, double hi,
		     const cv::Vec3b &invalid = cv::Vec3b(48, 48, 48));

// "Nice" tick values (1, 2, 5 x 10^k steps) covering [lo, hi], at most max_ticks.
std::vector<double> nice_ticks(double lo, double hi, int max_ticks);
// A tick label with as many decimals as the step needs.
std::string tick_label(double v, double step);

// Renders the preview (CV_8UC3). Error::BadInput if height is not CV_32FC1.
Status render_preview(const cv::Mat &height_mm, const PreviewOptions &opt, cv::Mat &img);
Status write_preview(const std::string &path, const cv::Mat &height_mm, const PreviewOptions &opt);

} // namespace fringe
