#include "io/image_header.hpp"

#include <cstdint>

#include "io/height_image.hpp"

namespace fringe {

namespace {

uint32_t be16(const std::string &b, size_t at)
{
	return uint32_t(uint8_t(b[at])) << 8 | uint8_t(b[at + 1]);
}

// TIFF fields in the file's byte order.
struct Tiff {
	const std::string &b;
	bool le;
	uint32_t u16(size_t at) const
	{
		uint32_t x = uint8_t(b[at]), y = uint8_t(b[at + 1]);
		return le ? x | y << 8 : x << 8 | y;
	}
	uint32_t u32(size_t at) const
	{
		return le ? u16(at) | u16(at + 2) << 16 : u16(at) << 16 | u16(at + 2);
	}
};

Status bad(const std::string &what)
{
	return {Error::BadInput, what};
}

Status size_ok(const char *format, uint64_t w, uint64_t h)
{
	if (w == 0 || h == 0 || w > kMaxImagePixels || h > kMaxImagePixels || w * h > kMaxImagePixels)
		return bad(std::string(format) + " of " + std::to_string(w) + " x " + std::to_string(h) +
			   " pixels is empty or larger than any frame (at most " + std::to_string(kMaxImagePixels) +
			   ")");
	return Status::ok();
}

// JPEG: the first frame header (SOFn) among the marker segments.
Status jpeg_check(const std::string &b)
{
	size_t at = 2;
	while (at + 4 <= b.size()) {
		if (uint8_t(b[at]) != 0xff)
			return bad("corrupt JPEG: marker expected at byte " + std::to_string(at));
		uint32_t m = uint8_t(b[at + 1]);
		if (m == 0xff) { // fill byte
			at++;
			continue;
		}
		if (m == 0x01 || (m >= 0xd0 && m <= 0xd7)) { // no length
			at += 2;
			continue;
		}
		if (m == 0xd9 || m == 0xda)
			return bad("corrupt JPEG: image data before any frame header");
		uint32_t len = be16(b, at + 2);
		if (len < 2 || at + 2 + len > b.size())
			return bad("corrupt JPEG: segment runs past the end of the file");
		bool sof = m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc;
		if (sof) {
			if (len < 8)
				return bad("corrupt JPEG: frame header too short");
			return size_ok("JPEG", be16(b, at + 7), be16(b, at + 5));
		}
		at += 2 + len;
	}
	return bad("corrupt JPEG: no frame header");
}

// TIFF: width and length of the first image (the one decoders read).
Status tiff_check(const std::string &b)
{
	Tiff t{b, b[0] == 'I'};
	if (b.size() < 8)
		return bad("corrupt TIFF: header cut short");
	if (t.u16(2) == 43)
		return bad("BigTIFF is not a supported frame format");
	if (t.u16(2) != 42)
		return bad("corrupt TIFF: bad magic number");
	uint64_t ifd = t.u32(4);
	if (ifd < 8 || ifd + 2 > b.size())
		return bad("corrupt TIFF: directory outside the file");
	uint32_t n = t.u16(size_t(ifd));
	if (ifd + 2 + uint64_t(n) * 12 > b.size())
		return bad("corrupt TIFF: directory runs past the end of the file");
	uint64_t w = 0, h = 0;
	for (uint32_t i = 0; i < n; i++) {
		size_t e = size_t(ifd + 2 + uint64_t(i) * 12);
		uint32_t tag = t.u16(e), type = t.u16(e + 2);
		if (tag != 256 && tag != 257)
			continue;
		if ((type != 3 && type != 4) || t.u32(e + 4) < 1)
			return bad("corrupt TIFF: image size field of an unexpected type");
		uint64_t v = type == 3 ? t.u16(e + 8) : t.u32(e + 8);
		(tag == 256 ? w : h) = v;
	}
	return size_ok("TIFF", w, h);
}

// PNM (P1..P6): width and height, the first two numbers after the magic,
// with whitespace and # comments between.
Status pnm_check(const std::string &b)
{
	size_t at = 2;
	uint64_t v[2] = {0, 0};
	for (uint64_t &x : v) {
		for (;;) {
			while (at < b.size() && (b[at] == ' ' || b[at] == '\t' || b[at] == '\r' || b[at] == '\n' ||
						 b[at] == '\v' || b[at] == '\f'))
				at++;
			if (at < b.size() && b[at] == '#') {
				while (at < b.size() && b[at] != '\n')
					at++;
				continue;
			}
			break;
		}
		size_t digits = 0;
		while (at < b.size() && b[at] >= '0' && b[at] <= '9' && digits < 11) {
			x = x * 10 + uint64_t(b[at++] - '0');
			digits++;
		}
		if (digits == 0 || digits == 11)
			return bad("corrupt PNM: header without a valid width and height");
	}
	return size_ok("PNM", v[0], v[1]);
}

} // namespace

Status image_header_check(const std::string &b)
{
	static const char png_sig[] = "\x89PNG\r\n\x1a\n";
	if (b.size() >= 8 && b.compare(0, 8, png_sig, 8) == 0) {
		Status s = png_check(b);
		return s ? s : bad("corrupt PNG: " + s.message());
	}
	if (b.size() >= 3 && uint8_t(b[0]) == 0xff && uint8_t(b[1]) == 0xd8 && uint8_t(b[2]) == 0xff)
		return jpeg_check(b);
	if (b.size() >= 4 && ((b.compare(0, 2, "II") == 0 && b[3] == 0 && (b[2] == 42 || b[2] == 43)) ||
			      (b.compare(0, 2, "MM") == 0 && b[2] == 0 && (b[3] == 42 || b[3] == 43))))
		return tiff_check(b);
	if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6')
		return pnm_check(b);
	return bad("not a readable image (frames are PNG, TIFF, PPM or JPEG)");
}

} // namespace fringe
