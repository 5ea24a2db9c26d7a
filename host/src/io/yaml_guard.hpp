// Checks on YAML text before it reaches cv::FileStorage. OpenCV 4.6's
// FileStorage parser loops forever on some malformed !!binary (base64)
// values (found by tests/fuzz/fuzz_calib), so every loader of our YAML files
// (calibration, pattern, scene, faults) vets the text first. The files we
// write only use the block form:
//     key: !!binary |
//        <indented lines of base64 characters>
// and anything else after a !!binary tag is refused. It also loops on a
// document that begins on the "---" line ("--- - [..." with an unclosed
// list, tests/fuzz/corpus/pattern_file/hang-*): our files put nothing after
// "---", so such a line is refused too, as is content between the %YAML
// line and "---", and base64 data without OpenCV's element-type header.
#pragma once

#include <string>

#include <opencv2/core/persistence.hpp>

#include "core/status.hpp"

namespace fringe {

// Error::BadInput naming `what` when a !!binary value is not a block of
// base64 lines or a "---" line carries content, else ok.
Status check_yaml_text(const std::string &text, const std::string &what);

// Reads a YAML file for a loader: Error::NotFound if it does not exist,
// Error::BadInput if it is not a regular file (a device or a FIFO would
// never end), larger than max_bytes, or fails check_yaml_text.
Status read_yaml_file(const std::string &path, std::string &text, size_t max_bytes = size_t(256) << 20);

// read_yaml_file, then fs opened on the text. A missing file is
// Error::NotFound "cannot open <kind> <path>"; text OpenCV cannot parse is
// Error::BadInput "<path>: <unreadable>" (with OpenCV's reason if it threw).
Status open_yaml(const std::string &path, const std::string &kind, size_t max_bytes, const std::string &unreadable,
		 cv::FileStorage &fs);

} // namespace fringe
