// Lossless compression of a plane of 32-bit values (a calibration's
// per-pixel maps, docs/FORMATS.md, "Calibration file"). Each value minus a
// prediction from its left, upper and upper-left neighbours (wrapping, so any
// 32-bit pattern round-trips), the difference zigzag-coded (small of either
// sign -> small), its four bytes split into four byte planes (the high ones
// are mostly 0), then zlib. A smooth map costs about the bits of its noise.
//
// Coding 1 predicts the value itself: left + up - upper-left.
// Coding 2 predicts a value v of a pixel whose partner value w (another map,
// known to both sides) is given: round(P / w), with P the prediction
// left + up - upper-left of the neighbours' products v * w (64-bit, exact;
// 0 where w is 0). For the height stage's s = a / b (2.30) given m = 1 / a
// (um), the product is 1 / b: the model's slope at the reference, smoother
// than either (4 bits per pixel fewer than coding 1 on the demo's s).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace fringe {

// Appends the coded plane (width * height values, row-major) to out; with
// partner (width * height values), coding 2, else coding 1.
Status encode_plane(const uint32_t *values, uint32_t width, uint32_t height, std::string &out,
		    const uint32_t *partner = nullptr);

// Decodes data (size bytes) into exactly width * height values, by coding 2
// with the same partner plane the encoder had, else coding 1. The output
// is sized by the caller's width and height, never by the data: a stream
// that inflates to more or fewer bytes, or that is damaged, is
// Error::BadInput naming the fault.
Status decode_plane(const uint8_t *data, size_t size, uint32_t width, uint32_t height, uint32_t *values,
		    const uint32_t *partner = nullptr);

} // namespace fringe
