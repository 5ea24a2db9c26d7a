// Lossless compression of a plane of 32-bit values (a calibration's
// per-pixel maps, docs/FORMATS.md, "Calibration file"): each value minus the planar
// prediction left + up - upper-left (wrapping, so any 32-bit pattern
// round-trips), the difference zigzag-coded (small of either sign -> small),
// its four bytes split into four byte planes (the high ones are mostly 0),
// then zlib. A smooth map costs about the bits of its noise.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace fringe {

// Appends the coded plane (width * height values, row-major) to out.
Status encode_plane(const uint32_t *values, uint32_t width, uint32_t height, std::string &out);

// Decodes data (size bytes) into exactly width * height values. The output
// is sized by the caller's width and height, never by the data: a stream
// that inflates to more or fewer bytes, or that is damaged, is
// Error::BadInput naming the fault.
Status decode_plane(const uint8_t *data, size_t size, uint32_t width, uint32_t height, uint32_t *values);

} // namespace fringe
