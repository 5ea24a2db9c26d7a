#include "io/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "fringe/decode.h"
#include "fringe/hsv.h"
#include "io/image_file.hpp"
#include "io/preview.hpp"

namespace fringe {

namespace {

const cv::Vec3b CODE_BGR[FRINGE_MAX_K] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0},
					  {255, 0, 255}, {0, 255, 255}, {255, 255, 0}};

cv::Mat tile_codes(const cv::Mat &code)
{
	cv::Mat o(code.size(), CV_8UC3);
	for (int y = 0; y < code.rows; y++)
		for (int x = 0; x < code.cols; x++) {
			uint8_t c = code.at<uint8_t>(y, x);
			o.at<cv::Vec3b>(y, x) = c < FRINGE_MAX_K ? CODE_BGR[c] : cv::Vec3b(0, 0, 0);
		}
	return o;
}

cv::Mat tile_grey16(const cv::Mat &m, double full)
{
	cv::Mat g;
	m.convertTo(g, CV_8UC1, 255.0 / full);
	cv::Mat o;
	cv::cvtColor(g, o, cv::COLOR_GRAY2BGR);
	return o;
}

// Float map with NaN where invalid, in the Turbo map over its range.
cv::Mat tile_turbo(const cv::Mat &f)
{
	PreviewOptions po;
	po.clip_percent = 0;
	double lo, hi;
	if (!height_range(f, po, lo, hi)) {
		lo = 0;
		hi = 1;
	}
	return false_colour(f, lo, hi);
}

cv::Mat tile_orders(const cv::Mat &order)
{
	cv::Mat f(order.size(), CV_32FC1);
	for (int y = 0; y < order.rows; y++)
		for (int x = 0; x < order.cols; x++) {
			uint16_t k = order.at<uint16_t>(y, x);
			f.at<float>(y, x) = k == FRINGE_ORDER_UNKNOWN ? NAN : static_cast<float>(k);
		}
	return tile_turbo(f);
}

cv::Mat tile_phase(const cv::Mat &phase)
{
	cv::Mat f(phase.size(), CV_32FC1);
	for (int y = 0; y < phase.rows; y++)
		for (int x = 0; x < phase.cols; x++) {
			uint32_t p = phase.at<uint32_t>(y, x);
			f.at<float>(y, x) = p == FRINGE_PHASE_INVALID ? NAN : static_cast<float>(p / 65536.0);
		}
	return tile_turbo(f);
}

struct FlagColour {
	uint8_t flag;
	cv::Vec3b bgr;
	const char *name;
};
const FlagColour FLAG_COLOURS[] = {
	{FRINGE_PX_VALID, {255, 255, 255}, "valid"},  {FRINGE_PX_SATURATED, {0, 0, 255}, "saturated"},
	{FRINGE_PX_RANGE, {255, 255, 0}, "range"},    {FRINGE_PX_EDGE, {255, 0, 255}, "edge"},
	{FRINGE_PX_NO_ORDER, {0, 255, 255}, "no order"}, {FRINGE_PX_DARK, {160, 0, 0}, "dark"},
	{FRINGE_PX_ORDER_2D, {0, 128, 255}, "order 2-D"},
};

cv::Mat tile_flags(const cv::Mat &flags)
{
	cv::Mat o(flags.size(), CV_8UC3, cv::Scalar(0, 0, 0));
	for (int y = 0; y < flags.rows; y++)
		for (int x = 0; x < flags.cols; x++) {
			uint8_t f = flags.at<uint8_t>(y, x);
			for (const FlagColour &fc : FLAG_COLOURS)
				if (f & fc.flag) {
					o.at<cv::Vec3b>(y, x) = fc.bgr;
					break;
				}
		}
	return o;
}

cv::Mat tile_validity_from_height(const cv::Mat &h)
{
	cv::Mat o(h.size(), CV_8UC3, cv::Scalar(0, 0, 0));
	for (int y = 0; y < h.rows; y++)
		for (int x = 0; x < h.cols; x++)
			if (std::isfinite(h.at<float>(y, x)))
				o.at<cv::Vec3b>(y, x) = cv::Vec3b(255, 255, 255);
	return o;
}

bool plane_ok(const cv::Mat &m, cv::Size sz, int type)
{
	return !m.empty() && m.size() == sz && m.type() == type;
}

} // namespace

Status render_report(const ScanResult &r, const ReportOptions &opt, cv::Mat &img)
{
	cv::Size sz;
	if (!r.frame.empty())
		sz = r.frame.size();
	else if (!r.height_mm.empty())
		sz = r.height_mm.size();
	else if (!r.decode.flags.empty())
		sz = r.decode.flags.size();
	else
		return {Error::BadInput, "report: the result has neither a frame nor a height map"};
	const double scale = std::min(2.0, static_cast<double>(std::max(64, opt.tile_width)) / sz.width);
	const cv::Size ts(std::max(1, static_cast<int>(std::lround(sz.width * scale))),
			  std::max(1, static_cast<int>(std::lround(sz.height * scale))));
	const DecodeResult &d = r.decode;

	struct Tile {
		std::string label;
		cv::Mat img; // empty: not recorded
	};
	std::vector<Tile> tiles;
	tiles.push_back({"(a) input frame", plane_ok(r.frame, sz, CV_8UC3) ? r.frame : cv::Mat()});
	tiles.push_back({"(b) hue codes", plane_ok(d.code, sz, CV_8UC1) ? tile_codes(d.code) : cv::Mat()});
	tiles.push_back({"(c) normalised intensity N",
			 plane_ok(d.norm, sz, CV_16UC1) ? tile_grey16(d.norm, 32768.0) : cv::Mat()});
	tiles.push_back({"(d) wrapped phase",
			 plane_ok(d.wrapped, sz, CV_16UC1) ? tile_grey16(d.wrapped, 65535.0) : cv::Mat()});
	tiles.push_back({"(e) fringe orders", plane_ok(d.order, sz, CV_16UC1) ? tile_orders(d.order) : cv::Mat()});
	tiles.push_back({"(f) absolute phase", plane_ok(d.phase, sz, CV_32SC1) ? tile_phase(d.phase) : cv::Mat()});
	cv::Mat hmap;
	std::string hlabel = "(g) height";
	if (plane_ok(r.height_mm, sz, CV_32FC1)) {
		PreviewOptions po;
		double lo, hi;
		if (height_range(r.height_mm, po, lo, hi)) {
			char b[64];
			std::snprintf(b, sizeof b, " %.2f..%.2f mm", lo, hi);
			hlabel += b;
		} else {
			lo = 0;
			hi = 1;
		}
		hmap = false_colour(r.height_mm, lo, hi);
	}
	tiles.push_back({hlabel, hmap});
	cv::Mat vmap;
	if (plane_ok(d.flags, sz, CV_8UC1))
		vmap = tile_flags(d.flags);
	else if (plane_ok(r.height_mm, sz, CV_32FC1))
		vmap = tile_validity_from_height(r.height_mm);
	tiles.push_back({"(h) validity", vmap});

	const int face = cv::FONT_HERSHEY_SIMPLEX, strip = 26, gap = 6, cols = 4;
	const double fs = 0.5;
	const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
	const int head = 30, legend = 26;
	img.create(head + rows * (strip + ts.height + gap) + legend, cols * (ts.width + gap) + gap, CV_8UC3);
	img.setTo(cv::Scalar(255, 255, 255));
	for (size_t i = 0; i < tiles.size(); i++) {
		int cx = gap + static_cast<int>(i % cols) * (ts.width + gap);
		int cy = head + static_cast<int>(i / cols) * (strip + ts.height + gap);
		cv::putText(img, tiles[i].label, {cx, cy + strip - 8}, face, fs, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
		cv::Rect roi(cx, cy + strip, ts.width, ts.height);
		if (tiles[i].img.empty()) {
			img(roi).setTo(cv::Scalar(200, 200, 200));
			cv::putText(img, "not recorded", {cx + 8, cy + strip + ts.height / 2}, face, fs,
				    cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
		} else {
			cv::Mat t;
			cv::resize(tiles[i].img, t, ts, 0, 0, scale < 1 ? cv::INTER_AREA : cv::INTER_NEAREST);
			t.copyTo(img(roi));
		}
	}
	char title[256];
	std::snprintf(title, sizeof title, "decode report: %s, %dx%d, %ld valid px", r.source.empty() ? "frame" : r.source.c_str(),
		      sz.width, sz.height, d.valid);
	cv::putText(img, title, {gap, 20}, face, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
	// Legend of the validity tile.
	int lx = gap, ly = img.rows - legend + 4;
	cv::putText(img, "validity:", {lx, ly + 13}, face, fs, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
	lx += 80;
	for (const FlagColour &fc : FLAG_COLOURS) {
		cv::rectangle(img, cv::Rect(lx, ly + 2, 14, 14), cv::Scalar(fc.bgr[0], fc.bgr[1], fc.bgr[2]), -1);
		cv::rectangle(img, cv::Rect(lx, ly + 2, 14, 14), cv::Scalar(0, 0, 0), 1);
		int base = 0;
		cv::putText(img, fc.name, {lx + 18, ly + 13}, face, fs, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
		lx += 18 + cv::getTextSize(fc.name, face, fs, 1, &base).width + 14;
	}
	return Status::ok();
}

Status write_report(const std::string &path, const ScanResult &r, const ReportOptions &opt)
{
	cv::Mat img;
	Status s = render_report(r, opt, img);
	if (!s)
		return s.context(path);
	return write_image(path, img);
}

} // namespace fringe
