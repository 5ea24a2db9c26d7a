// A one-channel 32-bit float TIFF (baseline TIFF 6.0, little-endian), written
// by us so that it carries what a reader needs to interpret it:
//   ImageDescription (270)  units, scale and the invalid value, as given
//   Software (305)          "fringe <version>"
//   SampleFormat (339) = 3  IEEE float; BitsPerSample 32, one sample
//   Compression (259) = 8   Deflate (zlib), strips of about 64 KiB
// tifffile, PIL, OpenCV, GDAL and ImageJ read it.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

// f32: CV_32FC1. Error::BadInput for another type, Error::Internal if zlib fails.
Status encode_float_tiff(const cv::Mat &f32, const std::string &description, std::string &out);

} // namespace fringe
