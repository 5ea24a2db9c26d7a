// Atomic output: every file the product writes goes through here, so a
// failure (or a crash) never leaves a partial file under the final name.
#pragma once

#include <functional>
#include <string>

#include "core/status.hpp"

namespace fringe {

// Creates dir and its parents if missing. Error::Output if it cannot.
Status ensure_dir(const std::string &dir);

// Calls write(tmp) to produce the file at a temporary name beside path
// (same folder, so rename() is atomic), fsyncs it, then renames it over
// path. On any failure the temporary file is removed and path is untouched.
Status write_atomic(const std::string &path, const std::function<Status(const std::string &tmp)> &write);

// write_atomic for a byte buffer.
Status write_atomic_bytes(const std::string &path, const std::string &bytes);

} // namespace fringe
