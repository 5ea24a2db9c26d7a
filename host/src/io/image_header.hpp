// The image formats the fringe command reads, vetted from their headers
// before a decoder sees them: a decoder allocates whatever size a header
// announces (a few bytes can ask for gigabytes), so the size is checked first.
#pragma once

#include <string>

#include "core/status.hpp"

namespace fringe {

// Checks that bytes hold a PNG, JPEG, TIFF or binary/ASCII PNM (PBM, PGM,
// PPM) whose header gives a size of 1..kMaxImagePixels pixels (PNGs get
// png_check's full chunk walk). Any other format, or a header that is cut
// short or inconsistent, is Error::BadInput naming the problem.
Status image_header_check(const std::string &bytes);

} // namespace fringe
