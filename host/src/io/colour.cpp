#include "io/colour.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "fringe/decode.h"

namespace fringe {

// Median of |phase step| between valid horizontal (or vertical) neighbours,
// in fringes per pixel. Subsampled to at most ~200k pairs.
static double median_step(const cv::Mat &phase, bool along_x)
{
	std::vector<double> d;
	const int step = std::max(1, static_cast<int>(phase.total() / 200000));
	for (int y = 0; y + (along_x ? 0 : 1) < phase.rows; y++) {
		const uint32_t *p = phase.ptr<uint32_t>(y);
		const uint32_t *pn = along_x ? p : phase.ptr<uint32_t>(y + 1);
		for (int x = (y % step); x + (along_x ? 1 : 0) < phase.cols; x += step) {
			uint32_t a = p[x], b = along_x ? p[x + 1] : pn[x];
			if (a == FRINGE_PHASE_INVALID || b == FRINGE_PHASE_INVALID)
				continue;
			d.push_back(std::fabs((static_cast<double>(b) - static_cast<double>(a)) / 65536.0));
		}
	}
	if (d.size() < 16)
		return NAN;
	std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
	return d[d.size() / 2];
}

Status measure_fringes(const DecodeResult &dec, CodingAxis &axis, double &period_px)
{
	if (dec.phase.empty() || dec.phase.type() != CV_32SC1)
		return {Error::NoFringes, "no absolute phase to measure the fringes on"};
	double sx = median_step(dec.phase, true), sy = median_step(dec.phase, false);
	if (!(sx > 0) && !(sy > 0))
		return {Error::NoFringes, "too few valid pixels to measure the fringe period"};
	bool rows = !(sy > sx); // NaN on one axis picks the other
	if (rows && !(sx > 0))
		rows = false;
	axis = rows ? CodingAxis::Rows : CodingAxis::Columns;
	double s = rows ? sx : sy;
	if (!(s > 1e-4))
		return {Error::NoFringes, "the phase does not change along the coding direction"};
	period_px = 1.0 / s;
	return Status::ok();
}

// std::lround of a DN in [0, 255] (a + (b - a) t with t in [0, 1] is never
// below min(a, b), rounding being monotonic), without the library call: the
// fraction x - trunc(x) is exact, and a half rounds up.
static inline uint8_t round_dn(double x)
{
	if (!(x >= 0 && x < 256))
		return static_cast<uint8_t>(std::lround(x));
	const int r = static_cast<int>(x);
	return static_cast<uint8_t>(x - r >= 0.5 ? r + 1 : r);
}

// One line: n pixels of BGR (stride apart in the source), out likewise.
static void colour_line(const cv::Vec3b *const *px, cv::Vec3b *const *out, int n, int half,
			const ColourOptions &opt, std::vector<uint8_t> &v, std::vector<int> &peaks,
			std::vector<int> &queue)
{
	v.resize(static_cast<size_t>(n));
	for (int i = 0; i < n; i++)
		v[i] = std::max({(*px[i])[0], (*px[i])[1], (*px[i])[2]});
	// Fringe peaks (on a plateau, the first pixel of it): i is the first
	// maximum of V over [i - half, i + half] (clipped to the line) and
	// stands prominence above its minimum. The window's maximum and minimum
	// slide with i: queues of pixel indices, the maximum's with V not
	// increasing (so its front is the window's first maximum), the
	// minimum's with V increasing; each pixel enters and leaves once.
	peaks.clear();
	queue.resize(2 * static_cast<size_t>(n));
	int *qmax = queue.data(), *qmin = queue.data() + n;
	int hmax = 0, tmax = 0, hmin = 0, tmin = 0, next = 0;
	for (int i = 0; i < n; i++) {
		const int lo = std::max(0, i - half), hi = std::min(n - 1, i + half);
		for (; next <= hi; next++) {
			while (tmax > hmax && v[qmax[tmax - 1]] < v[next])
				tmax--;
			qmax[tmax++] = next;
			while (tmin > hmin && v[qmin[tmin - 1]] >= v[next])
				tmin--;
			qmin[tmin++] = next;
		}
		while (qmax[hmax] < lo)
			hmax++;
		while (qmin[hmin] < lo)
			hmin++;
		if (qmax[hmax] == i && v[i] >= v[qmin[hmin]] + opt.prominence)
			peaks.push_back(i);
	}
	for (int c = 0; c < 3; c++) {
		int prev = -1; // last lit sample of c
		for (int pi = 0; pi <= static_cast<int>(peaks.size()); pi++) {
			int i = -1;
			if (pi < static_cast<int>(peaks.size())) {
				i = peaks[pi];
				if ((*px[i])[c] < opt.lit_fraction * v[i])
					continue;
			}
			if (prev < 0 && i < 0) { // no lit sample on the line
				for (int k = 0; k < n; k++)
					(*out[k])[c] = (*px[k])[c];
				break;
			}
			int from = prev < 0 ? 0 : prev, to = i < 0 ? n - 1 : i;
			double a = prev < 0 ? (*px[i])[c] : (*px[prev])[c];
			double b = i < 0 ? a : (*px[i])[c];
			if (prev < 0)
				a = b;
			for (int k = from; k <= to; k++) {
				double t = to > from ? static_cast<double>(k - from) / (to - from) : 0.0;
				(*out[k])[c] = round_dn(a + (b - a) * t);
			}
			prev = i;
			if (i < 0)
				break;
		}
	}
}

// Lines [l0, l1) along the coding axis (rows: camera rows) into colour.
static void colour_lines(const cv::Mat &frame, bool rows, int half, const ColourOptions &opt, int l0, int l1,
			 cv::Mat &colour)
{
	const int n = rows ? frame.cols : frame.rows;
	std::vector<const cv::Vec3b *> px(static_cast<size_t>(n));
	std::vector<cv::Vec3b *> out(static_cast<size_t>(n));
	std::vector<uint8_t> v;
	std::vector<int> peaks, queue;
	for (int l = l0; l < l1; l++) {
		for (int i = 0; i < n; i++) {
			int x = rows ? i : l, y = rows ? l : i;
			px[i] = &frame.at<cv::Vec3b>(y, x);
			out[i] = &colour.at<cv::Vec3b>(y, x);
		}
		colour_line(px.data(), out.data(), n, half, opt, v, peaks, queue);
	}
}

static int half_period(double period) { return std::max(1, static_cast<int>(std::lround(period / 2))); }

Status estimate_colour(const cv::Mat &frame, const DecodeResult &dec, const ColourOptions &opt,
		       cv::Mat &colour)
{
	if (frame.empty() || frame.type() != CV_8UC3)
		return {Error::BadInput, "colour: the frame is missing or not CV_8UC3"};
	CodingAxis axis = opt.axis;
	double period = opt.period_px;
	if (axis == CodingAxis::Auto || !(period > 0)) {
		CodingAxis a;
		double p;
		Status s = measure_fringes(dec, a, p);
		if (!s)
			return s.context("colour");
		if (axis == CodingAxis::Auto)
			axis = a;
		if (!(period > 0))
			period = p;
	}
	if (!(period >= 2 && period < 4096))
		return {Error::BadInput, "colour: absurd fringe period " + show(period) + " px"};
	colour.create(frame.size(), CV_8UC3);
	const bool rows = axis == CodingAxis::Rows;
	colour_lines(frame, rows, half_period(period), opt, 0, rows ? frame.rows : frame.cols, colour);
	return Status::ok();
}

void estimate_colour_rows(const cv::Mat &frame, double period_px, const ColourOptions &opt, int y0, int y1,
			  cv::Mat &colour)
{
	colour_lines(frame, true, half_period(period_px), opt, y0, y1, colour);
}

} // namespace fringe
