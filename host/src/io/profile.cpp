#include "io/profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

#include "io/atomic_file.hpp"
#include "io/image_file.hpp"
#include "io/preview.hpp"

namespace fringe {

static bool parse_num(const std::string &t, double &v)
{
	char *end = nullptr;
	v = std::strtod(t.c_str(), &end);
	return !t.empty() && end && *end == '\0' && std::isfinite(v);
}

Status ProfileSpec::parse(const std::string &text, ProfileSpec &out)
{
	const std::string usage = " (expected row:Y, col:X or line:X0,Y0,X1,Y1 in px)";
	size_t colon = text.find(':');
	if (colon == std::string::npos)
		return {Error::Usage, "bad profile '" + text + "'" + usage};
	std::string kind = text.substr(0, colon), rest = text.substr(colon + 1);
	std::vector<double> v;
	size_t at = 0;
	while (true) {
		size_t comma = rest.find(',', at);
		double d;
		if (!parse_num(rest.substr(at, comma == std::string::npos ? std::string::npos : comma - at), d))
			return {Error::Usage, "bad number in profile '" + text + "'" + usage};
		v.push_back(d);
		if (comma == std::string::npos)
			break;
		at = comma + 1;
	}
	ProfileSpec s;
	if (kind == "row" && v.size() == 1 && v[0] == std::floor(v[0])) {
		s.kind = Row;
		s.y0 = s.y1 = v[0];
	} else if ((kind == "col" || kind == "column") && v.size() == 1 && v[0] == std::floor(v[0])) {
		s.kind = Column;
		s.x0 = s.x1 = v[0];
	} else if (kind == "line" && v.size() == 4) {
		s.kind = Line;
		s.x0 = v[0];
		s.y0 = v[1];
		s.x1 = v[2];
		s.y1 = v[3];
		if (s.x0 == s.x1 && s.y0 == s.y1)
			return {Error::Usage, "profile '" + text + "' has both ends at one point"};
	} else {
		return {Error::Usage, "bad profile '" + text + "'" + usage};
	}
	out = s;
	return Status::ok();
}

static std::string num_name(double v)
{
	char b[32];
	std::snprintf(b, sizeof b, "%g", v);
	std::string s = b;
	std::replace(s.begin(), s.end(), '.', 'p');
	std::replace(s.begin(), s.end(), '-', 'm');
	return s;
}

std::string ProfileSpec::name() const
{
	switch (kind) {
	case Row: return "row" + num_name(y0);
	case Column: return "col" + num_name(x0);
	case Line: break;
	}
	return "line_" + num_name(x0) + "_" + num_name(y0) + "_" + num_name(x1) + "_" + num_name(y1);
}

// Bilinear sample of channel ch of a float map; NaN if a neighbour that has
// weight is not finite.
static double bilinear(const cv::Mat &m, int ch, double x, double y)
{
	const int cn = m.channels();
	int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
	double fx = x - ix, fy = y - iy;
	double acc = 0;
	for (int dy = 0; dy < 2; dy++)
		for (int dx = 0; dx < 2; dx++) {
			double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
			if (w == 0)
				continue;
			int xx = std::min(ix + dx, m.cols - 1), yy = std::min(iy + dy, m.rows - 1);
			double v = m.ptr<float>(yy)[xx * cn + ch];
			if (!std::isfinite(v))
				return NAN;
			acc += w * v;
		}
	return acc;
}

Status sample_profile(const cv::Mat &height_mm, const cv::Mat &points, const ProfileSpec &spec,
		      std::vector<ProfileSample> &out)
{
	if (height_mm.empty() || height_mm.type() != CV_32FC1)
		return {Error::BadInput, "profile: the height map is missing or not CV_32FC1"};
	if (!points.empty() && (points.type() != CV_32FC3 || points.size() != height_mm.size()))
		return {Error::BadInput, "profile: the points plane is not CV_32FC3 of the height map's size"};
	double x0 = spec.x0, y0 = spec.y0, x1 = spec.x1, y1 = spec.y1;
	const double W = height_mm.cols - 1, H = height_mm.rows - 1;
	if (spec.kind == ProfileSpec::Row) {
		x0 = 0;
		x1 = W;
		y1 = y0;
	} else if (spec.kind == ProfileSpec::Column) {
		y0 = 0;
		y1 = H;
		x1 = x0;
	}
	for (double v : {x0, x1})
		if (v < 0 || v > W)
			return {Error::Usage, "profile " + spec.name() + " leaves the image (x 0.." +
						      std::to_string(height_mm.cols - 1) + ")"};
	for (double v : {y0, y1})
		if (v < 0 || v > H)
			return {Error::Usage, "profile " + spec.name() + " leaves the image (y 0.." +
						      std::to_string(height_mm.rows - 1) + ")"};
	const double len = std::hypot(x1 - x0, y1 - y0);
	const int n = static_cast<int>(std::ceil(len - 1e-9)) + 1;
	out.clear();
	out.reserve(static_cast<size_t>(n));
	for (int i = 0; i < n; i++) {
		double t = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0;
		double x = x0 + (x1 - x0) * t, y = y0 + (y1 - y0) * t;
		ProfileSample s;
		s.distance_px = len * t;
		s.height_mm = bilinear(height_mm, 0, x, y);
		s.x_mm = points.empty() ? NAN : bilinear(points, 0, x, y);
		s.y_mm = points.empty() ? NAN : bilinear(points, 1, x, y);
		out.push_back(s);
	}
	return Status::ok();
}

static void put_num(std::string &s, double v)
{
	char b[40];
	if (std::isfinite(v))
		std::snprintf(b, sizeof b, "%.9g", v);
	else
		std::snprintf(b, sizeof b, "nan");
	s += b;
}

std::string profile_csv(const std::vector<ProfileSample> &p)
{
	std::string s = "distance_px,x_mm,y_mm,height_mm\n";
	for (const ProfileSample &q : p) {
		put_num(s, q.distance_px);
		s += ',';
		put_num(s, q.x_mm);
		s += ',';
		put_num(s, q.y_mm);
		s += ',';
		put_num(s, q.height_mm);
		s += '\n';
	}
	return s;
}

cv::Mat render_profile_plot(const std::vector<ProfileSample> &p, const std::string &title, cv::Size size)
{
	cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
	const int face = cv::FONT_HERSHEY_SIMPLEX;
	const double fs = 0.5;
	const cv::Scalar black(0, 0, 0), grid(220, 220, 220), curve(180, 90, 20);
	const int L = 90, R = 20, T = 40, B = 60;
	const cv::Rect area(L, T, size.width - L - R, size.height - T - B);

	// Horizontal axis: mm from the world x, y of the valid samples (mean mm
	// per px between the first and the last), px without points.
	double mm_per_px = NAN;
	int first = -1, last = -1;
	for (int i = 0; i < static_cast<int>(p.size()); i++)
		if (std::isfinite(p[i].x_mm) && std::isfinite(p[i].y_mm)) {
			if (first < 0)
				first = i;
			last = i;
		}
	if (first >= 0 && last > first && p[last].distance_px > p[first].distance_px)
		mm_per_px = std::hypot(p[last].x_mm - p[first].x_mm, p[last].y_mm - p[first].y_mm) /
			    (p[last].distance_px - p[first].distance_px);
	const bool in_mm = std::isfinite(mm_per_px) && mm_per_px > 0;
	const double k = in_mm ? mm_per_px : 1.0;
	double u0 = 0, u1 = p.empty() ? 1 : p.back().distance_px * k;
	if (!(u1 > u0))
		u1 = u0 + 1;
	double h0 = INFINITY, h1 = -INFINITY;
	for (const ProfileSample &q : p)
		if (std::isfinite(q.height_mm)) {
			h0 = std::min(h0, q.height_mm);
			h1 = std::max(h1, q.height_mm);
		}
	const bool any = h0 <= h1;
	if (!any) {
		h0 = 0;
		h1 = 1;
	}
	double m = std::max((h1 - h0) * 0.05, 0.05);
	h0 -= m;
	h1 += m;
	auto px = [&](double u, double h) {
		return cv::Point(area.x + static_cast<int>(std::lround((u - u0) / (u1 - u0) * (area.width - 1))),
				 area.y + static_cast<int>(std::lround((h1 - h) / (h1 - h0) * (area.height - 1))));
	};
	int base = 0;
	std::vector<double> ut = nice_ticks(u0, u1, 10), ht = nice_ticks(h0, h1, 8);
	double us = ut.size() > 1 ? ut[1] - ut[0] : 1, hs = ht.size() > 1 ? ht[1] - ht[0] : 1;
	for (double u : ut) {
		cv::Point a = px(u, h0), b = px(u, h1);
		cv::line(img, a, b, grid, 1);
		std::string t = tick_label(u, us);
		int w = cv::getTextSize(t, face, fs, 1, &base).width;
		cv::putText(img, t, {a.x - w / 2, a.y + 20}, face, fs, black, 1, cv::LINE_AA);
	}
	for (double h : ht) {
		cv::Point a = px(u0, h), b = px(u1, h);
		cv::line(img, a, b, grid, 1);
		std::string t = tick_label(h, hs);
		int w = cv::getTextSize(t, face, fs, 1, &base).width;
		cv::putText(img, t, {a.x - w - 6, a.y + 5}, face, fs, black, 1, cv::LINE_AA);
	}
	cv::rectangle(img, area, black, 1);
	for (size_t i = 1; i < p.size(); i++) {
		if (!std::isfinite(p[i - 1].height_mm) || !std::isfinite(p[i].height_mm))
			continue;
		cv::line(img, px(p[i - 1].distance_px * k, p[i - 1].height_mm), px(p[i].distance_px * k, p[i].height_mm),
			 curve, 2, cv::LINE_AA);
	}
	// Isolated valid samples still show.
	for (size_t i = 0; i < p.size(); i++) {
		bool prev = i > 0 && std::isfinite(p[i - 1].height_mm);
		bool next = i + 1 < p.size() && std::isfinite(p[i + 1].height_mm);
		if (std::isfinite(p[i].height_mm) && !prev && !next)
			cv::circle(img, px(p[i].distance_px * k, p[i].height_mm), 2, curve, -1, cv::LINE_AA);
	}
	std::string xl = in_mm ? "distance along the profile [mm]" : "distance along the profile [px]";
	int w = cv::getTextSize(xl, face, fs, 1, &base).width;
	cv::putText(img, xl, {area.x + (area.width - w) / 2, size.height - 15}, face, fs, black, 1, cv::LINE_AA);
	cv::Mat yl(24, 200, CV_8UC3, cv::Scalar(255, 255, 255));
	cv::putText(yl, "height [mm]", {40, 17}, face, fs, black, 1, cv::LINE_AA);
	cv::rotate(yl, yl, cv::ROTATE_90_COUNTERCLOCKWISE);
	int yy = std::max(0, area.y + (area.height - yl.rows) / 2);
	if (yy + yl.rows <= img.rows)
		yl.copyTo(img(cv::Rect(4, yy, yl.cols, yl.rows)));
	std::string t = title + (any ? "" : " (no valid height)");
	cv::putText(img, t, {L, 25}, face, 0.6, black, 1, cv::LINE_AA);
	return img;
}

Status write_profile(const std::string &dir, const cv::Mat &height_mm, const cv::Mat &points,
		     const ProfileSpec &spec, std::vector<std::string> *written)
{
	std::vector<ProfileSample> p;
	Status s = sample_profile(height_mm, points, spec, p);
	if (!s)
		return s;
	const std::string base = (dir.empty() ? std::string(".") : dir) + "/profile_" + spec.name();
	s = write_atomic_bytes(base + ".csv", profile_csv(p));
	if (!s)
		return s.code() == Error::Output || s.code() == Error::Interrupted ? s : Status(Error::Output, s.message());
	if (written)
		written->push_back(base + ".csv");
	char title[128];
	std::snprintf(title, sizeof title, "profile %s: (%g, %g) to (%g, %g) px", spec.name().c_str(),
		      spec.kind == ProfileSpec::Row ? 0.0 : spec.x0, spec.kind == ProfileSpec::Column ? 0.0 : spec.y0,
		      spec.kind == ProfileSpec::Row ? height_mm.cols - 1.0 : spec.x1,
		      spec.kind == ProfileSpec::Column ? height_mm.rows - 1.0 : spec.y1);
	s = write_image(base + ".png", render_profile_plot(p, title));
	if (!s)
		return s;
	if (written)
		written->push_back(base + ".png");
	return Status::ok();
}

} // namespace fringe
