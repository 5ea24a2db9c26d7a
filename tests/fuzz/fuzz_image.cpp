// Fuzz target: the image readers the fringe command uses on its inputs:
// read_frame (camera frames), read_height_png / read_height_image (fringe
// profile, fringe eval) and the PNG text-chunk reader. Input: [0] selects
// the file extension (the readers go by content, but OpenCV's imdecode and
// the CLI look at names too), the rest is the file.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_common.hpp"
#include "io/height_image.hpp"
#include "io/image_file.hpp"

#include "fuzz/fuzz_check.h"

using namespace fringe;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static const char *ext[8] = {"png", "ppm", "jpg", "tiff", "bmp", "pgm", "tif", "png"};
	if (size < 1)
		return 0;
	const std::string path = fuzz::write_tmp(std::string("input.") + ext[data[0] & 7], data + 1, size - 1);
	auto allowed = [](const Status &s) { return s || s.code() == Error::BadInput; };
	cv::Mat bgr;
	Status s = read_frame(path, bgr);
	if (!allowed(s))
		FUZZ_FAIL("if (!allowed(s))");
	if (s && (bgr.empty() || bgr.type() != CV_8UC3))
		FUZZ_FAIL("if (s && (bgr.empty() || bgr.type() != CV_8UC3))");
	cv::Mat h;
	HeightPngInfo info;
	s = read_height_png(path, h, &info);
	if (!allowed(s))
		FUZZ_FAIL("if (!allowed(s))");
	if (s && (h.type() != CV_32FC1 || !(info.scale_mm > 0)))
		FUZZ_FAIL("if (s && (h.type() != CV_32FC1 || !(info.scale_mm > 0)))");
	s = read_height_image(path, h);
	if (!allowed(s))
		FUZZ_FAIL("if (!allowed(s))");
	if (s && h.type() != CV_32FC1)
		FUZZ_FAIL("if (s && h.type() != CV_32FC1)");
	std::map<std::string, std::string> text;
	s = png_read_text(std::string(reinterpret_cast<const char *>(data + 1), size - 1), text);
	if (!allowed(s))
		FUZZ_FAIL("if (!allowed(s))");
	return 0;
}
