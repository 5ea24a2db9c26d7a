// Camera: where frames come from (libcamera, recorded files, the simulator).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace fringe {

enum class PixelFormat { RGB888, BGR888 };

struct CameraConfig {
	std::string id;              // camera id or index as text; empty = first camera
	uint32_t width = 0;          // requested size; 0 = the sensor's default
	uint32_t height = 0;
	PixelFormat format = PixelFormat::BGR888;
	int64_t exposure_us = 0;     // manual exposure; 0 = leave automatic
	double analogue_gain = 0.0;  // manual gain; 0 = leave automatic
	int64_t frame_duration_us = 0; // fixed frame duration; 0 = camera default
	unsigned buffers = 4;
};

// One captured frame: a borrowed view valid while the Frame lives. Dropping
// the Frame hands its buffer back to the camera (a libcamera request is
// requeued), so hold it only while decoding.
struct Frame {
	const uint8_t *data = nullptr;
	uint32_t width = 0, height = 0;
	uint32_t stride = 0;               // bytes per row
	PixelFormat format = PixelFormat::BGR888;
	uint64_t sequence = 0;             // frame counter from the camera
	int64_t timestamp_ns = 0;          // start of exposure, CLOCK_MONOTONIC
	int64_t exposure_us = 0;           // from metadata, 0 if unknown
	std::shared_ptr<void> hold;        // keeps the buffer; releases it on destruction
};

struct CameraInfo {
	std::string id;
	std::string model;
	std::vector<std::string> modes;    // "WxH-FORMAT" entries
	std::string problem;               // empty if usable, else why not and how to fix it
};

class Camera {
public:
	virtual ~Camera() = default;
	// Configures the stream (the camera may adjust the size: read
	// width()/height() after start()) and starts capturing.
	virtual Status start(const CameraConfig &cfg) = 0;
	// Waits up to timeout_ms for the next completed frame. Errors the scan
	// session relies on: Error::Timeout (nothing in time), Error::BadInput
	// (this frame was dropped or corrupt; the camera runs on and the session
	// retries a bounded number of times), anything else is fatal.
	virtual Status capture(Frame &out, int timeout_ms) = 0;
	virtual void stop() = 0;
	virtual uint32_t width() const = 0;
	virtual uint32_t height() const = 0;
	virtual std::string name() const = 0;
};

} // namespace fringe
