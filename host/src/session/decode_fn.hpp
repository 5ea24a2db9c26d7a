// A DecodeFn that runs fringe::Decoder (libfringe, row bands on all cores).
#pragma once

#include "core/decoder.hpp"
#include "session/scan_session.hpp"

namespace fringe {

// dec must outlive the returned function. stages: also fill the stage planes.
DecodeFn decode_with(const Decoder &dec, bool stages = false);

} // namespace fringe
