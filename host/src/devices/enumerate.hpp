// What is attached: cameras (with modes), DRM connectors, DLPC350s on USB and
// GPIO chips, each with a `problem` when it cannot be used (and how to fix it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "devices/camera.hpp"
#include "devices/display.hpp"
#include "devices/gpiod_trigger.hpp"

namespace fringe {

struct UsbProjectorInfo {
	std::string name;    // "DLPC350 0451:6401 (bus 1 device 4)"
	uint16_t vid = 0, pid = 0;
	std::string firmware; // when it could be opened and asked
	std::string problem;
};

// The USB ids to look for: the DLPC350 (LightCrafter 4500) by default.
Status list_usb_projectors(std::vector<UsbProjectorInfo> &out, uint16_t vid = 0x0451, uint16_t pid = 0x6401,
			   bool query = true);

struct DeviceList {
	std::vector<CameraInfo> cameras;
	std::vector<DisplayInfo> displays;
	std::vector<UsbProjectorInfo> projectors;
	std::vector<GpioChipInfo> gpio;
	// A class whose listing itself failed (e.g. libcamera would not start):
	// its error, else empty.
	std::string camera_error, display_error, projector_error, gpio_error;
};

// Lists every class; never fails as a whole (each class's error is kept).
DeviceList enumerate_devices(uint16_t usb_vid = 0x0451, uint16_t usb_pid = 0x6401);

} // namespace fringe
