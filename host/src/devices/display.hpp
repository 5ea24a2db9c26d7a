// PatternDisplay: shows the projector image (DRM/KMS on HDMI, a file, the simulator).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace fringe {

// An RGB888 image owned by the caller (rows of 3 * width bytes, dense).
struct RgbImage {
	uint32_t width = 0, height = 0;
	std::vector<uint8_t> rgb;
};

struct DisplayInfo {
	std::string name;                  // connector name, e.g. "HDMI-A-1"
	bool connected = false;
	std::vector<std::string> modes;    // "WxH@Hz" entries, preferred first
	std::string problem;               // empty if usable, else why not and how to fix it
};

class PatternDisplay {
public:
	virtual ~PatternDisplay() = default;
	// Shows img full screen (scaled 1:1, centred; it must fit the mode) and
	// waits up to timeout_ms until it is on screen. shown_ns gets the time
	// it went on screen (page-flip completion), CLOCK_MONOTONIC.
	virtual Status show(const RgbImage &img, int timeout_ms, int64_t &shown_ns) = 0;
	virtual uint32_t width() const = 0;   // current mode
	virtual uint32_t height() const = 0;
	virtual std::string name() const = 0;
};

} // namespace fringe
