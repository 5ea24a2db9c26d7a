// The real Raspberry Pi scanner head: a libcamera camera, the pattern on a
// DRM/KMS connector, a DLPC350 over USB and its trigger on a GPIO line, all
// from a small key = value board file the user edits (fringe-rpi.conf).
#pragma once

#include <cstdint>
#include <string>

#include "devices/drm_display.hpp"
#include "devices/head.hpp"

namespace fringe::rpi {

struct BoardConfig {
	CameraConfig camera;
	DrmConfig display;
	bool projector = true;             // a DLPC350 to configure over USB
	uint16_t usb_vid = 0x0451, usb_pid = 0x6401;
	ProjectorSetup projector_setup;
	bool trigger = true;               // a projector trigger line on GPIO
	TriggerConfig trigger_config;
	int settle_frames = 0;
};

// Where make_head looks when given an empty path: $FRINGE_RPI_CONFIG, else
// /etc/fringe/rpi.conf.
std::string default_config_path();

// Parses the board file (see fringe-rpi.conf). Error::NotFound (no file),
// Error::Usage naming the line of an unknown key or a bad value.
Status load_config(const std::string &path, BoardConfig &out);
Status parse_config(const std::string &text, const std::string &origin, BoardConfig &out);

// Builds the head from the board file. Opens the display here (so a missing
// device fails at once); the camera, projector and trigger are opened by the
// scan session. Nothing is written.
Status make_head(const std::string &config_path, Head &out);
Status make_head(const BoardConfig &cfg, Head &out);

} // namespace fringe::rpi
