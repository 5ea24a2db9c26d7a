#include "core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace fringe {

Status order_errors(const cv::Mat &pos, const cv::Mat &truth, double period_px, OrderErrors &out)
{
	out = OrderErrors();
	if (pos.type() != CV_32FC1 || truth.type() != CV_32FC1 || pos.size() != truth.size())
		return {Error::BadInput, "order errors: the position and its truth must be 32-bit float images of one size"};
	if (!(period_px > 0))
		return {Error::Usage, "order errors: the period must be positive"};
	for (int v = 0; v < pos.rows; v++) {
		const float *p = pos.ptr<float>(v), *t = truth.ptr<float>(v);
		for (int u = 0; u < pos.cols; u++) {
			if (!std::isfinite(p[u]) || !std::isfinite(t[u]))
				continue;
			const double e = std::abs(double(p[u]) - double(t[u]));
			out.compared++;
			out.wrong += e > 0.5 * period_px;
			out.worst_px = std::max(out.worst_px, e);
		}
	}
	out.rate = out.compared ? double(out.wrong) / double(out.compared) : 0.0;
	return Status::ok();
}

Status height_errors(const cv::Mat &height_mm, const cv::Mat &truth_mm, const cv::Mat &lit_seen,
		     HeightErrors &out, const cv::Mat &mask, double gross_mm)
{
	if (height_mm.type() != CV_32FC1 || truth_mm.type() != CV_32FC1 || lit_seen.type() != CV_8UC1)
		return {Error::BadInput, "height errors: heights must be 32-bit float, lit-and-seen 8-bit, one channel"};
	if (height_mm.size() != truth_mm.size() || lit_seen.size() != truth_mm.size())
		return {Error::BadInput, "height errors: height " + std::to_string(height_mm.cols) + "x" +
						 std::to_string(height_mm.rows) + " and truth " +
						 std::to_string(truth_mm.cols) + "x" + std::to_string(truth_mm.rows) +
						 " differ in size"};
	if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != truth_mm.size()))
		return {Error::BadInput, "height errors: the mask must be 8-bit, one channel, of the truth's size"};
	if (!(gross_mm > 0))
		return {Error::Usage, "height errors: the gross-error threshold must be positive"};
	HeightErrors r;
	std::vector<float> abs_e;
	double sum = 0, sum_abs = 0, sum_sq = 0, mx = 0;
	long gross = 0;
	for (int y = 0; y < truth_mm.rows; y++) {
		const float *h = height_mm.ptr<float>(y), *t = truth_mm.ptr<float>(y);
		const uint8_t *ls = lit_seen.ptr<uint8_t>(y);
		const uint8_t *m = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
		for (int x = 0; x < truth_mm.cols; x++) {
			if (m && !m[x])
				continue;
			bool have = std::isfinite(h[x]);
			if (!ls[x] || !std::isfinite(t[x])) {
				r.outside += have;
				continue;
			}
			r.lit_seen++;
			if (!have)
				continue;
			double e = static_cast<double>(h[x]) - t[x];
			double a = std::abs(e);
			r.valid++;
			sum += e;
			sum_abs += a;
			sum_sq += e * e;
			mx = std::max(mx, a);
			gross += a > gross_mm;
			abs_e.push_back(static_cast<float>(a));
		}
	}
	if (r.valid > 0) {
		double n = static_cast<double>(r.valid);
		r.mean_mm = sum / n;
		r.mean_abs_mm = sum_abs / n;
		r.rms_mm = std::sqrt(sum_sq / n);
		r.max_mm = mx;
		size_t k = static_cast<size_t>(std::ceil(0.95 * n)) - 1;
		std::nth_element(abs_e.begin(), abs_e.begin() + static_cast<long>(k), abs_e.end());
		r.p95_mm = abs_e[k];
		r.gross_rate = static_cast<double>(gross) / n;
	}
	r.coverage = r.lit_seen > 0 ? static_cast<double>(r.valid) / static_cast<double>(r.lit_seen) : 0;
	out = r;
	return Status::ok();
}

} // namespace fringe
