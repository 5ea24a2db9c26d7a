#include "io/height_image.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "fringe/common.h"
#include "io/atomic_file.hpp"
#include "io/image_header.hpp"
#include "io/tiff.hpp"

namespace fringe {

static const char PNG_SIG[8] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};

uint32_t png_crc32(const uint8_t *data, size_t n, uint32_t crc)
{
	// CRC-32 (ISO 3309, the PNG one): reflected polynomial 0xEDB88320.
	// A function-local static: initialised once, thread-safe.
	static const std::array<uint32_t, 256> table = [] {
		std::array<uint32_t, 256> t{};
		for (uint32_t i = 0; i < 256; i++) {
			uint32_t c = i;
			for (int k = 0; k < 8; k++)
				c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
			t[i] = c;
		}
		return t;
	}();
	crc = ~crc;
	for (size_t i = 0; i < n; i++)
		crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
	return ~crc;
}

static void put_be32(std::string &s, uint32_t v)
{
	s += static_cast<char>(v >> 24);
	s += static_cast<char>(v >> 16);
	s += static_cast<char>(v >> 8);
	s += static_cast<char>(v);
}

static uint32_t get_be32(const std::string &s, size_t at)
{
	const uint8_t *p = reinterpret_cast<const uint8_t *>(s.data()) + at;
	return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

// Walks the chunks: calls f(type, data offset, length) for each, checking
// lengths and CRCs; stops after IEND.
template <typename F> static Status png_chunks(const std::string &png, F f)
{
	if (png.size() < 8 || std::memcmp(png.data(), PNG_SIG, 8) != 0)
		return {Error::BadInput, "not a PNG file"};
	size_t at = 8;
	while (true) {
		if (at + 12 > png.size())
			return {Error::BadInput, "PNG truncated (no IEND)"};
		uint32_t len = get_be32(png, at);
		if (len > png.size() - at - 12)
			return {Error::BadInput, "PNG chunk longer than the file"};
		std::string type = png.substr(at + 4, 4);
		uint32_t crc = png_crc32(reinterpret_cast<const uint8_t *>(png.data()) + at + 4, len + 4);
		if (crc != get_be32(png, at + 8 + len))
			return {Error::BadInput, "PNG chunk " + type + " has a bad CRC"};
		f(type, at + 8, static_cast<size_t>(len));
		at += 12 + len;
		if (type == "IEND")
			return Status::ok();
	}
}

Status png_add_text(std::string &png, const std::map<std::string, std::string> &text)
{
	if (png.size() < 33 || std::memcmp(png.data(), PNG_SIG, 8) != 0 || png.compare(12, 4, "IHDR") != 0)
		return {Error::BadInput, "not a PNG (no IHDR first)"};
	std::string chunks;
	for (const auto &kv : text) {
		// Keyword: 1..79 printable Latin-1 characters, no leading/trailing space.
		if (kv.first.empty() || kv.first.size() > 79 || kv.first.front() == ' ' || kv.first.back() == ' ')
			return {Error::Internal, "bad PNG text keyword '" + kv.first + "'"};
		std::string body = kv.first + '\0' + kv.second;
		std::string chunk = "tEXt" + body;
		put_be32(chunks, static_cast<uint32_t>(body.size()));
		chunks += chunk;
		put_be32(chunks, png_crc32(reinterpret_cast<const uint8_t *>(chunk.data()), chunk.size()));
	}
	const size_t after_ihdr = 8 + 12 + get_be32(png, 8);
	png.insert(after_ihdr, chunks);
	return Status::ok();
}

Status png_read_text(const std::string &png, std::map<std::string, std::string> &text)
{
	text.clear();
	return png_chunks(png, [&](const std::string &type, size_t at, size_t len) {
		if (type != "tEXt")
			return;
		std::string body = png.substr(at, len);
		size_t z = body.find('\0');
		if (z == std::string::npos)
			return;
		text[body.substr(0, z)] = body.substr(z + 1);
	});
}

Status png_check(const std::string &png)
{
	Status s = png_chunks(png, [](const std::string &, size_t, size_t) {});
	if (!s)
		return s;
	if (png.size() < 33 || png.compare(12, 4, "IHDR") != 0 || get_be32(png, 8) != 13)
		return {Error::BadInput, "PNG without its IHDR header first"};
	const uint64_t w = get_be32(png, 16), h = get_be32(png, 20);
	if (w == 0 || h == 0 || w * h > kMaxImagePixels)
		return {Error::BadInput, "PNG of " + std::to_string(w) + " x " + std::to_string(h) +
						 " pixels is empty or larger than any frame (at most " +
						 std::to_string(kMaxImagePixels) + ")"};
	return Status::ok();
}

static std::string fmt_g(double v)
{
	char b[40];
	std::snprintf(b, sizeof b, "%.12g", v);
	return b;
}

Status encode_height_png(const cv::Mat &height_mm, const HeightPngOptions &opt, std::string &png,
			 HeightPngInfo *info)
{
	if (height_mm.empty() || height_mm.type() != CV_32FC1)
		return {Error::BadInput, "height PNG: the height map is missing or not CV_32FC1"};
	double lo = INFINITY, hi = -INFINITY;
	for (int y = 0; y < height_mm.rows; y++) {
		const float *h = height_mm.ptr<float>(y);
		for (int x = 0; x < height_mm.cols; x++)
			if (std::isfinite(h[x])) {
				lo = std::min(lo, static_cast<double>(h[x]));
				hi = std::max(hi, static_cast<double>(h[x]));
			}
	}
	if (!(lo <= hi))
		lo = hi = 0; // nothing valid: any encoding does
	double scale = opt.scale_mm;
	if (!(scale > 0)) {
		// Smallest 1, 2, 5 x 10^k mm (k >= -3) that fits the range in 65533
		// steps (one spare for the offset step, one for rounding).
		static const double m[3] = {1, 2, 5};
		scale = 0;
		for (int k = -3; k <= 6 && scale == 0; k++)
			for (int i = 0; i < 3 && scale == 0; i++) {
				double s = m[i] * std::pow(10.0, k);
				if ((hi - lo) / s <= 65533)
					scale = s;
			}
		if (scale == 0)
			return {Error::BadInput, "height PNG: height range too large"};
	}
	double offset = opt.offset_mm;
	if (!std::isfinite(offset))
		offset = scale * (std::floor(lo / scale) - 1);
	cv::Mat v(height_mm.size(), CV_16UC1);
	long clipped = 0;
	for (int y = 0; y < height_mm.rows; y++) {
		const float *h = height_mm.ptr<float>(y);
		uint16_t *o = v.ptr<uint16_t>(y);
		for (int x = 0; x < height_mm.cols; x++) {
			o[x] = 0;
			if (!std::isfinite(h[x]))
				continue;
			double q = std::round((h[x] - offset) / scale);
			if (q < 1 || q > 65535) {
				clipped++;
				continue;
			}
			o[x] = static_cast<uint16_t>(q);
		}
	}
	if (clipped > 0 && opt.strict) {
		char m[200];
		std::snprintf(m, sizeof m,
			      "%ld valid heights lie outside height.png's range %g .. %g mm (scale %g, offset %g); "
			      "refused by --png-strict",
			      clipped, offset + scale, offset + 65535 * scale, scale, offset);
		return {Error::Usage, m};
	}
	std::vector<uint8_t> buf;
	bool ok = false;
	try {
		ok = cv::imencode(".png", v, buf);
	} catch (const cv::Exception &) {
		ok = false;
	}
	if (!ok)
		return {Error::Internal, "height PNG: OpenCV could not encode the image"};
	png.assign(reinterpret_cast<const char *>(buf.data()), buf.size());
	char sw[64];
	std::snprintf(sw, sizeof sw, "libfringe %d.%d.%d", FRINGE_VERSION_MAJOR, FRINGE_VERSION_MINOR,
		      FRINGE_VERSION_PATCH);
	Status s = png_add_text(png, {{"fringe:scale_mm", fmt_g(scale)},
				      {"fringe:offset_mm", fmt_g(offset)},
				      {"fringe:invalid", "0"},
				      {"fringe:formula", "height_mm = offset_mm + value * scale_mm"},
				      {"Software", sw}});
	if (!s)
		return s;
	if (info) {
		info->scale_mm = scale;
		info->offset_mm = offset;
		info->clipped = clipped;
	}
	return Status::ok();
}

Status write_height_png(const std::string &path, const cv::Mat &height_mm, const HeightPngOptions &opt,
			HeightPngInfo *info)
{
	std::string png;
	Status s = encode_height_png(height_mm, opt, png, info);
	if (!s)
		return s.context(path);
	s = write_atomic_bytes(path, png);
	if (!s && s.code() != Error::Output && s.code() != Error::Interrupted)
		s = Status(Error::Output, s.message());
	return s;
}

static bool parse_double(const std::string &t, double &v)
{
	char *end = nullptr;
	v = std::strtod(t.c_str(), &end);
	return !t.empty() && end && *end == '\0' && std::isfinite(v);
}

Status read_height_png(const std::string &path, cv::Mat &height_mm, HeightPngInfo *info)
{
	std::string png;
	Status s = read_file_bytes(path, png);
	if (!s)
		return s;
	std::map<std::string, std::string> text;
	s = png_check(png);
	if (s)
		s = png_read_text(png, text);
	if (!s)
		return s.context(path);
	double scale = 0, offset = 0;
	if (!text.count("fringe:scale_mm") || !text.count("fringe:offset_mm") ||
	    !parse_double(text["fringe:scale_mm"], scale) || !parse_double(text["fringe:offset_mm"], offset) ||
	    !(scale > 0))
		return {Error::BadInput, path + ": not a height PNG (no valid fringe:scale_mm / fringe:offset_mm text)"};
	cv::Mat v;
	try {
		std::vector<uint8_t> buf(png.begin(), png.end());
		v = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
	} catch (const cv::Exception &) {
		v.release();
	}
	if (v.empty() || v.type() != CV_16UC1)
		return {Error::BadInput, path + ": not a 16-bit grey PNG"};
	height_mm.create(v.size(), CV_32FC1);
	for (int y = 0; y < v.rows; y++) {
		const uint16_t *p = v.ptr<uint16_t>(y);
		float *h = height_mm.ptr<float>(y);
		for (int x = 0; x < v.cols; x++)
			h[x] = p[x] ? static_cast<float>(offset + p[x] * scale) : std::numeric_limits<float>::quiet_NaN();
	}
	if (info) {
		info->scale_mm = scale;
		info->offset_mm = offset;
		info->clipped = 0;
		info->text = text;
	}
	return Status::ok();
}

Status write_height_tiff(const std::string &path, const cv::Mat &height_mm)
{
	if (height_mm.empty() || height_mm.type() != CV_32FC1)
		return {Error::BadInput, path + ": the height map is missing or not CV_32FC1"};
	std::string bytes;
	Status s = encode_float_tiff(height_mm,
				     "libfringe height map: float32 height above the reference plane; units: mm; "
				     "scale: 1 (value = height in mm); offset: 0; invalid: NaN",
				     bytes);
	return s ? write_atomic_bytes(path, bytes) : s.context(path);
}

Status read_height_image(const std::string &path, cv::Mat &height_mm)
{
	std::string bytes;
	Status s = read_file_bytes(path, bytes);
	if (!s)
		return s;
	if (bytes.size() >= 8 && std::memcmp(bytes.data(), PNG_SIG, 8) == 0)
		return read_height_png(path, height_mm);
	if (!(s = image_header_check(bytes)))
		return {Error::BadInput, path + ": " + s.message()};
	cv::Mat m;
	try {
		std::vector<uint8_t> buf(bytes.begin(), bytes.end());
		m = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
	} catch (const cv::Exception &) {
		m.release();
	}
	if (m.empty())
		return {Error::BadInput, path + ": not an image OpenCV can read"};
	if (m.channels() != 1)
		return {Error::BadInput, path + ": a height image has one channel, this one has " +
						 std::to_string(m.channels())};
	if (m.depth() != CV_32F && m.depth() != CV_64F)
		return {Error::BadInput, path + ": not a float height image (a 16-bit height PNG needs its "
						"fringe:scale_mm text; other integer images have no unit)"};
	if (m.type() == CV_32FC1)
		height_mm = m;
	else
		m.convertTo(height_mm, CV_32FC1);
	return Status::ok();
}

cv::Mat validity_mask(const cv::Mat &height_mm)
{
	cv::Mat m(height_mm.size(), CV_8UC1);
	for (int y = 0; y < height_mm.rows; y++) {
		const float *h = height_mm.ptr<float>(y);
		uint8_t *o = m.ptr<uint8_t>(y);
		for (int x = 0; x < height_mm.cols; x++)
			o[x] = std::isfinite(h[x]) ? 255 : 0;
	}
	return m;
}

Status write_mask_png(const std::string &path, const cv::Mat &height_mm)
{
	if (height_mm.empty() || height_mm.type() != CV_32FC1)
		return {Error::BadInput, path + ": the height map is missing or not CV_32FC1"};
	return write_image(path, validity_mask(height_mm));
}

} // namespace fringe
