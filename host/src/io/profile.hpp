// Cross-section profiles of a height map along a row, a column or a line.
//
// Samples are one pixel apart along the line from (x0, y0) to (x1, y1)
// (both ends included; a row or a column is sampled at every pixel). Each
// sample's height and x, y are bilinear interpolations of the maps (exact
// at whole pixels), NaN if a neighbour with a non-zero weight is invalid.
// CSV: a header line, then one line per sample:
//     distance_px,x_mm,y_mm,height_mm
// with "nan" where invalid (numpy, pandas and spreadsheets read it).
// Plot: height (mm) against the distance along the line in mm (from the
// world x, y of the valid samples; in px when there are no points).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

struct ProfileSpec {
	enum Kind { Row, Column, Line } kind = Row;
	double x0 = 0, y0 = 0, x1 = 0, y1 = 0; // Line: end points, px; Row: y0; Column: x0
	// "row:480", "col:640" (or "column:640"), "line:0,0,1279,959".
	static Status parse(const std::string &text, ProfileSpec &out);
	// "row480", "col640", "line_0_0_1279_959": used in file names.
	std::string name() const;
};

struct ProfileSample {
	double distance_px, x_mm, y_mm, height_mm;
};

// Samples height (CV_32FC1, NaN invalid) and points (CV_32FC3 or empty: x,
// y NaN) along spec. Error::Usage if the line leaves the image.
Status sample_profile(const cv::Mat &height_mm, const cv::Mat &points, const ProfileSpec &spec,
		      std::vector<ProfileSample> &out);

std::string profile_csv(const std::vector<ProfileSample> &p);
// Renders the plot (CV_8UC3, about size).
cv::Mat render_profile_plot(const std::vector<ProfileSample> &p, const std::string &title,
			    cv::Size size = cv::Size(960, 480));

// Writes <dir>/profile_<name>.csv and .png; appends the paths to written.
Status write_profile(const std::string &dir, const cv::Mat &height_mm, const cv::Mat &points,
		     const ProfileSpec &spec, std::vector<std::string> *written = nullptr);

} // namespace fringe
