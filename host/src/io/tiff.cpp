#include "io/tiff.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include <zlib.h>

#include "fringe/common.h"

namespace fringe {
namespace {

void put16(std::string &o, uint16_t v)
{
	o += char(v & 0xFF);
	o += char(v >> 8);
}

void put32(std::string &o, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		o += char((v >> (8 * i)) & 0xFF);
}

void set32(std::string &o, size_t at, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		o[at + size_t(i)] = char((v >> (8 * i)) & 0xFF);
}

enum : uint16_t { kShort = 3, kLong = 4, kAscii = 2 };

} // namespace

Status encode_float_tiff(const cv::Mat &f32, const std::string &description, std::string &out)
{
	if (f32.empty() || f32.type() != CV_32FC1)
		return {Error::BadInput, "TIFF: the image is missing or not CV_32FC1"};
	const uint32_t w = uint32_t(f32.cols), h = uint32_t(f32.rows);
	const uint32_t rows_per_strip = std::max<uint32_t>(1, (64u << 10) / (4 * w));
	const uint32_t strips = (h + rows_per_strip - 1) / rows_per_strip;
	out.assign("II*\0\0\0\0\0", 8); // header; the IFD offset is set below
	std::vector<uint32_t> offsets, counts;
	std::vector<uint8_t> raw, z;
	for (uint32_t s = 0; s < strips; s++) {
		const uint32_t y0 = s * rows_per_strip, y1 = std::min(h, y0 + rows_per_strip);
		raw.resize(size_t(y1 - y0) * w * 4);
		for (uint32_t y = y0; y < y1; y++) { // little-endian samples
			const float *p = f32.ptr<float>(int(y));
			uint8_t *q = raw.data() + size_t(y - y0) * w * 4;
			for (uint32_t x = 0; x < w; x++) {
				uint32_t u;
				std::memcpy(&u, &p[x], 4);
				q[4 * x] = uint8_t(u);
				q[4 * x + 1] = uint8_t(u >> 8);
				q[4 * x + 2] = uint8_t(u >> 16);
				q[4 * x + 3] = uint8_t(u >> 24);
			}
		}
		uLongf zn = compressBound(uLong(raw.size()));
		z.resize(zn);
		if (compress2(z.data(), &zn, raw.data(), uLong(raw.size()), 6) != Z_OK)
			return {Error::Internal, "TIFF: zlib failed"};
		offsets.push_back(uint32_t(out.size()));
		counts.push_back(uint32_t(zn));
		out.append(reinterpret_cast<const char *>(z.data()), zn);
	}
	// Out-of-line values: strip offsets and counts, the two strings.
	auto pad = [&] {
		if (out.size() & 1)
			out += '\0';
	};
	pad();
	const uint32_t off_offsets = uint32_t(out.size());
	for (uint32_t v : offsets)
		put32(out, v);
	const uint32_t off_counts = uint32_t(out.size());
	for (uint32_t v : counts)
		put32(out, v);
	const std::string software = "fringe " + std::to_string(FRINGE_VERSION_MAJOR) + "." +
				     std::to_string(FRINGE_VERSION_MINOR) + "." + std::to_string(FRINGE_VERSION_PATCH);
	const uint32_t off_desc = uint32_t(out.size());
	out += description;
	out += '\0';
	pad();
	const uint32_t off_soft = uint32_t(out.size());
	out += software;
	out += '\0';
	pad();
	set32(out, 4, uint32_t(out.size()));
	struct Entry {
		uint16_t tag, type;
		uint32_t count, value; // value or offset; SHORTs are left-justified
	};
	const bool one = strips == 1;
	const Entry e[] = {
		{256, kLong, 1, w},
		{257, kLong, 1, h},
		{258, kShort, 1, 32},
		{259, kShort, 1, 8},
		{262, kShort, 1, 1},
		{270, kAscii, uint32_t(description.size() + 1), off_desc},
		{273, kLong, strips, one ? offsets[0] : off_offsets},
		{277, kShort, 1, 1},
		{278, kLong, 1, rows_per_strip},
		{279, kLong, strips, one ? counts[0] : off_counts},
		{284, kShort, 1, 1},
		{305, kAscii, uint32_t(software.size() + 1), off_soft},
		{339, kShort, 1, 3},
	};
	put16(out, uint16_t(sizeof e / sizeof e[0]));
	for (const Entry &x : e) {
		put16(out, x.tag);
		put16(out, x.type);
		put32(out, x.count);
		put32(out, x.value);
	}
	put32(out, 0); // no next IFD
	return Status::ok();
}

} // namespace fringe
