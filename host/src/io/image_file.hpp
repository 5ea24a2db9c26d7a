// Image files through OpenCV's codecs, atomically.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

// Writes img with cv::imwrite (format from path's extension) through
// write_atomic, turning OpenCV's failures (false or an exception) into
// Error::Output; a failure leaves no file.
Status write_image(const std::string &path, const cv::Mat &img);

// Reads a whole file. Error::NotFound if it does not exist, Error::BadInput
// if it cannot be read.
Status read_file_bytes(const std::string &path, std::string &bytes);

} // namespace fringe

namespace fringe {

// Reads a camera frame: an 8-bit, 3-channel image (PNG, JPEG, TIFF, PPM, BMP)
// into CV_8UC3 BGR. Error::NotFound (no such file), Error::BadInput naming
// the problem: empty, not an image, truncated (a PNG without its IEND chunk,
// a JPEG without its end marker), 16-bit, grey or with alpha.
Status read_frame(const std::string &path, cv::Mat &bgr);

} // namespace fringe
