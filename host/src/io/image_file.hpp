// Image files through OpenCV's codecs, atomically.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

// Encodes img in memory with cv::imencode (format from path's extension) and
// writes it with write_atomic_bytes; OpenCV's failures (false or an
// exception) are Error::Output. A failure leaves no file.
Status write_image(const std::string &path, const cv::Mat &img);

// Largest input file the readers take (frames, height images, profiles'
// heights): 512 MiB, above any 64 Mpx 8-bit frame.
constexpr size_t kMaxInputFileBytes = size_t(512) << 20;

// Reads a whole regular file of at most max_bytes. Error::NotFound if it does
// not exist, Error::Permission, Error::BadInput if it is not a regular file
// (a FIFO would block, a device like /dev/zero would never end: refused
// without reading), larger than max_bytes ("N bytes is too large for this
// file") or cannot be read.
Status read_file_bytes(const std::string &path, std::string &bytes, size_t max_bytes = kMaxInputFileBytes);

// Reads an image file of any type through read_file_bytes and the header
// size check (image_header.hpp), decoded with cv::imdecode(flags).
// Error::NotFound, Error::BadInput naming the problem.
Status read_image_file(const std::string &path, int flags, cv::Mat &img);

} // namespace fringe

namespace fringe {

// Reads a camera frame: an 8-bit, 3-channel image (PNG, JPEG, TIFF, PPM, BMP)
// into CV_8UC3 BGR. Error::NotFound (no such file), Error::BadInput naming
// the problem: empty, not an image, truncated (a PNG without its IEND chunk,
// a JPEG without its end marker), 16-bit, grey or with alpha.
Status read_frame(const std::string &path, cv::Mat &bgr);

} // namespace fringe
