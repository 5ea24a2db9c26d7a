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
