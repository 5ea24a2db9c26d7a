// Height images: 16-bit PNG with a scale and an offset, 32-bit float TIFF,
// validity mask PNG.
//
// height.png (CV_16UC1, grey, 16 bit):
//     value = round((height_mm - offset_mm) / scale_mm), 1..65535
//     value 0 = invalid (no height, or a height outside the range)
//     height_mm = offset_mm + value * scale_mm   (precision: scale_mm / 2)
// with these tEXt chunks (Latin-1 keyword, text):
//     fringe:scale_mm    e.g. "0.001"
//     fringe:offset_mm   e.g. "-3.217"
//     fringe:invalid     "0"
//     fringe:formula     "height_mm = offset_mm + value * scale_mm"
//     Software           "libfringe x.y.z"
// By default the scale is the smallest of 1, 2, 5 x 10^k mm (k >= -3) that
// fits the frame's height range in 65534 steps, and the offset is a whole
// multiple of the scale one step below the lowest height, so the lowest
// valid height is value 1. Both can be fixed instead (pipelines that want
// the same encoding for every frame).
//
// height.tiff: CV_32FC1, height in mm, NaN where invalid (one IEEE float
// sample per pixel, written by OpenCV's libtiff codec).
// mask.png: CV_8UC1, 255 where the height is valid, 0 elsewhere.
#pragma once

#include <cmath>
#include <map>
#include <string>

#include <opencv2/core.hpp>

#include "core/status.hpp"
#include "io/image_file.hpp"

namespace fringe {

struct HeightPngOptions {
	double scale_mm = 0;     // 0 = automatic (see above)
	double offset_mm = NAN;  // NaN = automatic
	bool strict = false;     // heights outside the range: Error::Usage instead of 0 (clipped)
};

struct HeightPngInfo {
	double scale_mm = 0, offset_mm = 0;
	long clipped = 0; // valid heights outside the range, written as 0
	std::map<std::string, std::string> text; // every tEXt chunk (when read)
};

// Encodes height (CV_32FC1 mm, NaN invalid) to PNG bytes with the tEXt chunks.
Status encode_height_png(const cv::Mat &height_mm, const HeightPngOptions &opt, std::string &png,
			 HeightPngInfo *info = nullptr);
Status write_height_png(const std::string &path, const cv::Mat &height_mm, const HeightPngOptions &opt,
			HeightPngInfo *info = nullptr);
// Reads a height PNG back to CV_32FC1 mm (NaN where 0). Error::NotFound,
// Error::BadInput (not a PNG, bad CRC, no scale/offset chunks, not 16-bit grey).
Status read_height_png(const std::string &path, cv::Mat &height_mm, HeightPngInfo *info = nullptr);

Status write_height_tiff(const std::string &path, const cv::Mat &height_mm);
// Reads a height image as CV_32FC1 mm: a single-channel float image (our
// TIFF), or a 16-bit height PNG with its tEXt scale and offset. Other images
// (8-bit, colour, integer without a scale) are Error::BadInput.
Status read_height_image(const std::string &path, cv::Mat &height_mm);

// Mask of finite heights (255 valid, 0 invalid).
cv::Mat validity_mask(const cv::Mat &height_mm);
Status write_mask_png(const std::string &path, const cv::Mat &height_mm);

// PNG chunk tools (exposed for the tests and for other PNG writers).
uint32_t png_crc32(const uint8_t *data, size_t n, uint32_t crc = 0);
// Inserts tEXt chunks right after IHDR. Error::BadInput if png is not a PNG.
Status png_add_text(std::string &png, const std::map<std::string, std::string> &text);
// Every tEXt chunk of a PNG; checks every chunk's CRC.
Status png_read_text(const std::string &png, std::map<std::string, std::string> &text);
// Largest image (pixels) the readers decode: 64 Mpx, beyond any camera frame.
constexpr uint64_t kMaxImagePixels = uint64_t(1) << 26;
// Checks a PNG before it is decoded: every chunk inside the file with its CRC,
// IHDR first, ending at IEND, and a size of 1..kMaxImagePixels pixels (libpng
// otherwise allocates what a chunk length or the header announces, GBs for a
// few bytes of input). Error::BadInput naming the problem.
Status png_check(const std::string &png);

} // namespace fringe
