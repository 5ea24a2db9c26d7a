// LibcameraCamera: a libcamera camera as a Camera (one RGB stream, manual
// exposure and gain, buffers mapped once, completed requests requeued when
// the Frame is dropped). Version differences live in libcamera_compat.hpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "devices/camera.hpp"

namespace fringe {

class LibcameraCamera : public Camera {
public:
	LibcameraCamera();
	~LibcameraCamera() override;

	// cfg.id: a libcamera id, or an index ("0", "1"), or empty for the first.
	// Error::NotFound (no such camera), Error::Device (busy, no RGB format,
	// no manual exposure when one is asked for, start failure).
	Status start(const CameraConfig &cfg) override;
	// Error::Timeout (no frame in time), Error::BadInput (this frame was
	// dropped: cancelled or an error frame; the next may be fine),
	// Error::Device (stopped, or the camera keeps failing).
	Status capture(Frame &out, int timeout_ms) override;
	void stop() override;
	uint32_t width() const override;
	uint32_t height() const override;
	std::string name() const override;
	// What validate() changed ("640x480 -> 636x480"), empty if nothing.
	std::string adjusted() const;

	// Every camera libcamera sees, with its RGB modes. A problem string
	// explains an unusable one; an empty list means none found.
	static Status list(std::vector<CameraInfo> &out);

private:
	struct Impl;
	std::unique_ptr<Impl> impl_;
};

} // namespace fringe
