#include "devices/enumerate.hpp"

#include <cstdio>

#include <libusb.h>

#include "devices/dlpc350_usb.hpp"
#include "devices/drm_display.hpp"
#include "devices/libcamera_camera.hpp"

namespace fringe {

Status list_usb_projectors(std::vector<UsbProjectorInfo> &out, uint16_t vid, uint16_t pid, bool query)
{
	out.clear();
	libusb_context *ctx = nullptr;
#if defined(LIBUSB_API_VERSION) && LIBUSB_API_VERSION >= 0x0100010A
	int r = libusb_init_context(&ctx, nullptr, 0);
#else
	int r = libusb_init(&ctx);
#endif
	if (r < 0)
		return {Error::Device, std::string("usb: cannot initialise libusb: ") + libusb_error_name(r)};
	libusb_device **list = nullptr;
	ssize_t n = libusb_get_device_list(ctx, &list);
	if (n < 0) {
		libusb_exit(ctx);
		return {Error::Device, std::string("usb: cannot list devices: ") + libusb_error_name(int(n))};
	}
	for (ssize_t i = 0; i < n; i++) {
		libusb_device_descriptor d;
		if (libusb_get_device_descriptor(list[i], &d) != 0 || d.idVendor != vid || d.idProduct != pid)
			continue;
		UsbProjectorInfo p;
		p.vid = vid;
		p.pid = pid;
		char b[64];
		std::snprintf(b, sizeof b, "DLPC350 %04x:%04x (bus %u device %u)", vid, pid,
			      libusb_get_bus_number(list[i]), libusb_get_device_address(list[i]));
		p.name = b;
		libusb_device_handle *h = nullptr;
		r = libusb_open(list[i], &h);
		if (r == LIBUSB_ERROR_ACCESS)
			p.problem = "no permission: install platform/rpi/99-fringe.rules into /etc/udev/rules.d, "
				    "join group plugdev, and replug the projector";
		else if (r < 0)
			p.problem = std::string("cannot open: ") + libusb_error_name(r);
		if (h)
			libusb_close(h);
		out.push_back(p);
	}
	libusb_free_device_list(list, 1);
	libusb_exit(ctx);
	// Ask the usable ones for their firmware (one at a time: one per bus id).
	if (query) {
		for (UsbProjectorInfo &p : out) {
			if (!p.problem.empty())
				continue;
			Dlpc350Options o;
			o.vid = vid;
			o.pid = pid;
			Dlpc350 dev(o);
			ProjectorInfo info;
			Status s = dev.open();
			if (s)
				s = dev.info(info);
			if (s)
				p.firmware = info.firmware;
			else
				p.problem = s.message();
		}
	}
	return Status::ok();
}

DeviceList enumerate_devices(uint16_t usb_vid, uint16_t usb_pid)
{
	DeviceList l;
	Status s = LibcameraCamera::list(l.cameras);
	if (!s)
		l.camera_error = s.message();
	s = DrmDisplay::list(l.displays);
	if (!s)
		l.display_error = s.message();
	s = list_usb_projectors(l.projectors, usb_vid, usb_pid);
	if (!s)
		l.projector_error = s.message();
	s = list_gpio_chips(l.gpio);
	if (!s)
		l.gpio_error = s.message();
	return l;
}

} // namespace fringe
