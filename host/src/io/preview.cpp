#include "io/preview.hpp"

#include <algorithm>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "io/image_file.hpp"

namespace fringe {

bool height_range(const cv::Mat &height_mm, const PreviewOptions &opt, double &lo, double &hi)
{
	std::vector<float> v;
	v.reserve(height_mm.total());
	for (int y = 0; y < height_mm.rows; y++) {
		const float *h = height_mm.ptr<float>(y);
		for (int x = 0; x < height_mm.cols; x++)
			if (std::isfinite(h[x]))
				v.push_back(h[x]);
	}
	lo = opt.lo_mm;
	hi = opt.hi_mm;
	if (std::isfinite(lo) && std::isfinite(hi))
		return lo < hi;
	if (v.empty())
		return false;
	double p = std::clamp(opt.clip_percent, 0.0, 49.0) / 100.0;
	size_t ilo = static_cast<size_t>(p * static_cast<double>(v.size() - 1));
	size_t ihi = v.size() - 1 - ilo;
	std::nth_element(v.begin(), v.begin() + static_cast<long>(ilo), v.end());
	double dlo = v[ilo];
	std::nth_element(v.begin(), v.begin() + static_cast<long>(ihi), v.end());
	double dhi = v[ihi];
	if (!std::isfinite(lo))
		lo = dlo;
	if (!std::isfinite(hi))
		hi = dhi;
	if (!(hi > lo)) { // a flat surface: a 1 mm band around it
		double m = (lo + hi) / 2;
		lo = m - 0.5;
		hi = m + 0.5;
	}
	return true;
}

cv::Mat false_colour(const cv::Mat &height_mm, double lo, double hi, const cv::Vec3b &invalid)
{
	cv::Mat idx(height_mm.size(), CV_8UC1);
	const double k = hi > lo ? 255.0 / (hi - lo) : 0.0;
	for (int y = 0; y < height_mm.rows; y++) {
		const float *h = height_mm.ptr<float>(y);
		uint8_t *o = idx.ptr<uint8_t>(y);
		for (int x = 0; x < height_mm.cols; x++)
			o[x] = std::isfinite(h[x]) ? cv::saturate_cast<uint8_t>((h[x] - lo) * k) : 0;
	}
	cv::Mat out;
	cv::applyColorMap(idx, out, cv::COLORMAP_TURBO);
	for (int y = 0; y < height_mm.rows; y++) {
		const float *h = height_mm.ptr<float>(y);
		cv::Vec3b *o = out.ptr<cv::Vec3b>(y);
		for (int x = 0; x < height_mm.cols; x++)
			if (!std::isfinite(h[x]))
				o[x] = invalid;
	}
	return out;
}

std::vector<double> nice_ticks(double lo, double hi, int max_ticks)
{
	std::vector<double> t;
	if (!(hi > lo) || max_ticks < 2)
		return t;
	double raw = (hi - lo) / (max_ticks - 1), mag = std::pow(10.0, std::floor(std::log10(raw)));
	double step = mag * 10;
	for (double m : {1.0, 2.0, 5.0, 10.0})
		if (m * mag >= raw) {
			step = m * mag;
			break;
		}
	for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
		t.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
	return t;
}

std::string tick_label(double v, double step)
{
	int dec = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
	char b[32];
	std::snprintf(b, sizeof b, "%.*f", std::min(dec, 6), v);
	return b;
}

Status render_preview(const cv::Mat &height_mm, const PreviewOptions &opt, cv::Mat &img)
{
	if (height_mm.empty() || height_mm.type() != CV_32FC1)
		return {Error::BadInput, "preview: the height map is missing or not CV_32FC1"};
	double lo = 0, hi = 1;
	bool any = height_range(height_mm, opt, lo, hi);
	cv::Mat map = false_colour(height_mm, lo, hi);
	// Small maps are enlarged (nearest) so the labels stay legible.
	int zoom = std::max(1, 480 / std::max(1, height_mm.rows));
	if (zoom > 1)
		cv::resize(map, map, cv::Size(), zoom, zoom, cv::INTER_NEAREST);

	const int H = map.rows, W = map.cols;
	const double fs = std::clamp(H / 1000.0, 0.45, 1.0);
	const int thick = fs > 0.7 ? 2 : 1, face = cv::FONT_HERSHEY_SIMPLEX;
	int base = 0;
	const int th = cv::getTextSize("0", face, fs, thick, &base).height;
	const int pad = th, top = 3 * th, bar_w = std::max(16, W / 40), bar_h = H;
	const int label_w = cv::getTextSize("-0000.000", face, fs, thick, &base).width;
	img.create(top + H + pad, W + pad + bar_w + pad / 2 + label_w + pad, CV_8UC3);
	img.setTo(cv::Scalar(255, 255, 255));
	map.copyTo(img(cv::Rect(0, top, W, H)));

	// Colour bar: hi at the top.
	cv::Mat ramp(bar_h, 1, CV_32FC1);
	for (int y = 0; y < bar_h; y++)
		ramp.at<float>(y) = static_cast<float>(hi - (hi - lo) * y / std::max(1, bar_h - 1));
	cv::Mat bar;
	cv::resize(false_colour(ramp, lo, hi), bar, cv::Size(bar_w, bar_h), 0, 0, cv::INTER_NEAREST);
	const int bx = W + pad;
	bar.copyTo(img(cv::Rect(bx, top, bar_w, bar_h)));
	cv::rectangle(img, cv::Rect(bx, top, bar_w, bar_h), cv::Scalar(0, 0, 0), 1);
	std::vector<double> ticks = nice_ticks(lo, hi, std::max(3, bar_h / (3 * th)));
	double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1;
	for (double t : ticks) {
		int y = top + static_cast<int>(std::lround((hi - t) / (hi - lo) * (bar_h - 1)));
		cv::line(img, {bx + bar_w, y}, {bx + bar_w + pad / 2, y}, cv::Scalar(0, 0, 0), 1);
		cv::putText(img, tick_label(t, step), {bx + bar_w + pad / 2 + 2, y + th / 2}, face, fs,
			    cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
	}
	long valid = cv::countNonZero(height_mm == height_mm); // NaN != NaN
	char title[160];
	if (any)
		std::snprintf(title, sizeof title, "%s [mm], colour %.3f .. %.3f mm, %ld valid px of %ld",
			      opt.title.c_str(), lo, hi, valid, static_cast<long>(height_mm.total()));
	else
		std::snprintf(title, sizeof title, "%s [mm]: no valid pixel", opt.title.c_str());
	// The title shrinks to fit narrow maps.
	double tfs = fs;
	while (tfs > 0.3 && cv::getTextSize(title, face, tfs, thick, &base).width > img.cols - pad)
		tfs *= 0.9;
	cv::putText(img, title, {pad / 2, 2 * th}, face, tfs, cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
	cv::putText(img, "mm", {bx, top - th / 2}, face, fs, cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
	return Status::ok();
}

Status write_preview(const std::string &path, const cv::Mat &height_mm, const PreviewOptions &opt)
{
	cv::Mat img;
	Status s = render_preview(height_mm, opt, img);
	if (!s)
		return s.context(path);
	return write_image(path, img);
}

} // namespace fringe
