// The pattern description file: a small YAML file (OpenCV FileStorage) that
// fully describes a projected pattern, written beside every pattern image so
// any frame can be decoded with the sequence it was made with. Format in
// docs/FORMATS.md.
#pragma once

#include <string>

#include "core/status.hpp"
#include "devices/display.hpp"
#include "fringe/pattern.h"

namespace fringe {

Status save_pattern(const std::string &path, const fringe_pattern &pat);
// Loads and checks (fringe_pattern_check); Error::BadInput naming the field on failure.
Status load_pattern(const std::string &path, fringe_pattern &pat);

// Renders the pattern (profile: NULL or a compensated coding-direction
// profile of 3 * coding-length bytes) into an RGB image.
Status render_pattern(const fringe_pattern &pat, const uint8_t *profile, RgbImage &out);

} // namespace fringe
