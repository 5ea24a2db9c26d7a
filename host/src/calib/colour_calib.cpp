#include "calib/colour_calib.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace fringe::calib {

Status fit_colour_mixing(const cv::Mat &frame, const DecodeResult &dec, const fringe_pattern &pat,
			 ColourMixing &mix)
{
	if (frame.type() != CV_8UC3 || dec.order.empty() || dec.wrapped.empty() || dec.order.size() != frame.size())
		return {Error::Internal, "colour mixing: needs the frame and a decode with stage planes"};
	// peaks: wrapped phase within 1/16 turn of the fringe's middle; troughs: within 1/32 turn of its ends
	double peak[FRINGE_MAX_K][3] = {}, trough[3] = {};
	long np[FRINGE_MAX_K] = {}, nt = 0;
	for (int v = 0; v < frame.rows; v++) {
		const cv::Vec3b *px = frame.ptr<cv::Vec3b>(v);
		const uint8_t *f = dec.flags.ptr<uint8_t>(v);
		const uint16_t *o = dec.order.ptr<uint16_t>(v), *w = dec.wrapped.ptr<uint16_t>(v);
		for (int u = 0; u < frame.cols; u++) {
			if (!(f[u] & FRINGE_PX_VALID) || o[u] >= pat.count || (f[u] & FRINGE_PX_SATURATED))
				continue;
			int d = std::abs(static_cast<int>(w[u]) - 32768);
			if (d < 4096) {
				int s = pat.seq[o[u]];
				for (int c = 0; c < 3; c++)
					peak[s][c] += px[u][2 - c]; // BGR -> RGB
				np[s]++;
			} else if (d > 32768 - 2048) {
				for (int c = 0; c < 3; c++)
					trough[c] += px[u][2 - c];
				nt++;
			}
		}
	}
	if (nt < 100)
		return {Error::NoFringes, "colour mixing: only " + std::to_string(nt) + " trough pixels on the reference plane"};
	// least squares over the k colours: I(s) = M colour_s, i.e. M = I C^T (C C^T)^-1
	cv::Mat I(3, pat.k, CV_64F), C(3, pat.k, CV_64F);
	for (int s = 0; s < pat.k; s++) {
		mix.peak_pixels[s] = np[s];
		if (np[s] < 100)
			return {Error::NoFringes, "colour mixing: colour " + std::to_string(s) + " peaks at only " +
							  std::to_string(np[s]) + " pixels of the reference plane"};
		for (int c = 0; c < 3; c++) {
			I.at<double>(c, s) = peak[s][c] / np[s] - trough[c] / nt;
			C.at<double>(c, s) = pat.colors[s][c] / 255.0;
		}
	}
	cv::Mat CCt = C * C.t(), M;
	if (std::fabs(cv::determinant(CCt)) < 1e-9)
		return {Error::NoFringes, "colour mixing: the pattern's colours do not light all three channels apart"};
	M = I * C.t() * CCt.inv();
	double top = std::max({M.at<double>(0, 0), M.at<double>(1, 1), M.at<double>(2, 2)});
	if (!(top > 1.0))
		return {Error::NoFringes, "colour mixing: the fringes have no contrast on the reference plane"};
	for (int c = 0; c < 3; c++)
		for (int p = 0; p < 3; p++)
			mix.m[c][p] = M.at<double>(c, p) / top;
	mix.measured = true;
	return Status::ok();
}

fringe_colour_config colour_stage_config(const ColourMixing &mix)
{
	fringe_colour_config c{};
	c.on = 1;
	int top = 0;
	for (int i = 0; i < 3; i++) {
		c.response_q12[i] = static_cast<uint16_t>(std::clamp(std::lround(mix.m[i][i] * 4096.0), 256L, 4096L));
		if (c.response_q12[i] > c.response_q12[top])
			top = i;
	}
	c.response_q12[top] = 4096; // the largest exactly 4096 (the library's convention)
	return c;
}

} // namespace fringe::calib
