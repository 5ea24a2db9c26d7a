#include "devices/dlpc350_usb.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include <libusb.h>

namespace fringe {

using namespace dlpc350;

// ---- libusb transport -----------------------------------------------------

namespace {

std::string usb_err(int r)
{
	return std::string(libusb_error_name(r));
}

Status usb_status(int r, const std::string &what)
{
	switch (r) {
	case LIBUSB_ERROR_TIMEOUT:
		return {Error::Timeout, what + ": timed out"};
	case LIBUSB_ERROR_NO_DEVICE:
		return {Error::Device, what + ": the projector vanished from USB (unplugged or re-enumerating)"};
	case LIBUSB_ERROR_ACCESS:
		return {Error::Permission, what + ": no permission (install platform/rpi/99-fringe.rules and join "
						  "group plugdev)"};
	case LIBUSB_ERROR_NOT_FOUND:
		return {Error::NotFound, what + ": " + usb_err(r)};
	default:
		return {Error::Device, what + ": " + usb_err(r)};
	}
}

int init_context(libusb_context **ctx)
{
#if defined(LIBUSB_API_VERSION) && LIBUSB_API_VERSION >= 0x0100010A
	return libusb_init_context(ctx, nullptr, 0);
#else
	return libusb_init(ctx);
#endif
}

} // namespace

struct UsbHidTransport::Impl {
	libusb_context *ctx = nullptr;
	libusb_device_handle *h = nullptr;
	int iface = -1;
	uint8_t ep_in = 0, ep_out = 0; // ep_out 0: no interrupt OUT, use SET_REPORT
	uint16_t in_size = kPacketSize;
	~Impl()
	{
		if (h) {
			if (iface >= 0)
				libusb_release_interface(h, iface);
			libusb_close(h);
		}
		if (ctx)
			libusb_exit(ctx);
	}
};

UsbHidTransport::~UsbHidTransport() = default;

Status UsbHidTransport::open(uint16_t vid, uint16_t pid, std::unique_ptr<HidTransport> &out)
{
	char id[16];
	std::snprintf(id, sizeof id, "%04x:%04x", vid, pid);
	std::unique_ptr<UsbHidTransport> t(new UsbHidTransport());
	t->impl_ = std::make_unique<Impl>();
	Impl &m = *t->impl_;
	int r = init_context(&m.ctx);
	if (r < 0) {
		m.ctx = nullptr;
		return {Error::Device, std::string("usb: cannot initialise libusb: ") + usb_err(r)};
	}
	libusb_device **list = nullptr;
	ssize_t n = libusb_get_device_list(m.ctx, &list);
	if (n < 0)
		return usb_status(static_cast<int>(n), "usb: cannot list devices");
	libusb_device *dev = nullptr;
	for (ssize_t i = 0; i < n && !dev; i++) {
		libusb_device_descriptor d;
		if (libusb_get_device_descriptor(list[i], &d) == 0 && d.idVendor == vid && d.idProduct == pid)
			dev = libusb_ref_device(list[i]);
	}
	libusb_free_device_list(list, 1);
	if (!dev)
		return {Error::NotFound, std::string("usb: no DLPC350 (") + id + ") on the bus"};
	char where[32];
	std::snprintf(where, sizeof where, " (bus %u device %u)", libusb_get_bus_number(dev),
		      libusb_get_device_address(dev));
	t->name_ = std::string("DLPC350 ") + id + where;

	// Find the HID interface and its interrupt endpoints in the descriptor.
	libusb_config_descriptor *cfg = nullptr;
	r = libusb_get_active_config_descriptor(dev, &cfg);
	if (r < 0) {
		libusb_unref_device(dev);
		return usb_status(r, "usb: " + t->name_ + ": no configuration descriptor");
	}
	for (uint8_t i = 0; i < cfg->bNumInterfaces && m.iface < 0; i++) {
		if (cfg->interface[i].num_altsetting < 1)
			continue;
		const libusb_interface_descriptor &a = cfg->interface[i].altsetting[0];
		if (a.bInterfaceClass != LIBUSB_CLASS_HID)
			continue;
		uint8_t in = 0, outp = 0;
		uint16_t insz = kPacketSize;
		for (uint8_t e = 0; e < a.bNumEndpoints; e++) {
			const libusb_endpoint_descriptor &ep = a.endpoint[e];
			if ((ep.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) != LIBUSB_TRANSFER_TYPE_INTERRUPT)
				continue;
			if (ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) {
				in = ep.bEndpointAddress;
				insz = ep.wMaxPacketSize;
			} else {
				outp = ep.bEndpointAddress;
			}
		}
		if (in) {
			m.iface = a.bInterfaceNumber;
			m.ep_in = in;
			m.ep_out = outp;
			m.in_size = insz;
		}
	}
	libusb_free_config_descriptor(cfg);
	if (m.iface < 0) {
		libusb_unref_device(dev);
		return {Error::Device, "usb: " + t->name_ + " has no HID interface with an interrupt IN endpoint"};
	}
	r = libusb_open(dev, &m.h);
	libusb_unref_device(dev);
	if (r < 0) {
		m.h = nullptr;
		return usb_status(r, "usb: cannot open " + t->name_);
	}
	// usbhid owns the device on Linux: let libusb detach it while we hold it.
	r = libusb_set_auto_detach_kernel_driver(m.h, 1);
	if (r < 0 && r != LIBUSB_ERROR_NOT_SUPPORTED)
		return usb_status(r, "usb: " + t->name_ + ": kernel driver auto-detach");
	const int iface = m.iface;
	m.iface = -1; // not claimed yet
	r = libusb_claim_interface(m.h, iface);
	if (r < 0)
		return usb_status(r, "usb: " + t->name_ + ": cannot claim interface " + std::to_string(iface) +
					     (r == LIBUSB_ERROR_BUSY ? " (another program holds it)" : ""));
	m.iface = iface;
	out = std::move(t);
	return Status::ok();
}

Status UsbHidTransport::write(const Packet &p, int timeout_ms)
{
	Impl &m = *impl_;
	int done = 0, r;
	if (m.ep_out) {
		r = libusb_interrupt_transfer(m.h, m.ep_out, const_cast<uint8_t *>(p.data()), int(p.size()), &done,
					      static_cast<unsigned>(timeout_ms));
	} else {
		// HID SET_REPORT(output, id 0) on the control pipe.
		r = libusb_control_transfer(m.h, LIBUSB_ENDPOINT_OUT | LIBUSB_REQUEST_TYPE_CLASS | LIBUSB_RECIPIENT_INTERFACE,
					    0x09, 0x0200, static_cast<uint16_t>(m.iface), const_cast<uint8_t *>(p.data()),
					    static_cast<uint16_t>(p.size()), static_cast<unsigned>(timeout_ms));
		done = r;
	}
	if (r < 0)
		return usb_status(r, "usb: write to " + name_);
	if (static_cast<size_t>(done) != p.size())
		return {Error::Device, "usb: short write to " + name_ + " (" + std::to_string(done) + " of 64 bytes)"};
	return Status::ok();
}

Status UsbHidTransport::read(Packet &p, size_t &n, int timeout_ms)
{
	Impl &m = *impl_;
	uint8_t buf[512];
	int len = std::min<int>(m.in_size ? m.in_size : int(kPacketSize), int(sizeof buf)), done = 0;
	int r = libusb_interrupt_transfer(m.h, m.ep_in, buf, len, &done, static_cast<unsigned>(timeout_ms));
	n = 0;
	if (r < 0)
		return usb_status(r, "usb: read from " + name_);
	n = std::min<size_t>(static_cast<size_t>(done), p.size());
	p.fill(0);
	std::copy(buf, buf + n, p.begin());
	return Status::ok();
}

// ---- DLPC350 ---------------------------------------------------------------

Dlpc350::Dlpc350(const Dlpc350Options &opt, Opener opener) : opt_(opt), opener_(std::move(opener))
{
	if (!opener_) {
		uint16_t vid = opt_.vid, pid = opt_.pid;
		opener_ = [vid, pid](std::unique_ptr<HidTransport> &out) { return UsbHidTransport::open(vid, pid, out); };
	}
}

std::string Dlpc350::name() const
{
	return t_ ? t_->name() : "DLPC350 (not open)";
}

Status Dlpc350::open()
{
	t_.reset();
	Status s = opener_(t_);
	if (!s)
		return s.context("projector");
	// Check the link with a status read.
	uint8_t hw = 0;
	return read_u8(cmd::HwStatus, hw).context("projector");
}

Status Dlpc350::lost(const Status &s)
{
	// A device that vanished or stopped answering cannot be trusted to be in
	// step (its sequence, a half-read reply): drop it; open() again.
	if (s.code() == Error::Device || s.code() == Error::Timeout)
		t_.reset();
	return s;
}

Status Dlpc350::transact(bool rd, const Command &c, const std::vector<uint8_t> &data, std::vector<uint8_t> *reply)
{
	if (!t_)
		return {Error::Device, std::string("dlpc350: ") + c.name + ": projector not open"};
	seq_ = static_cast<uint8_t>(seq_ == 255 ? 1 : seq_ + 1); // 0 is left out: a zeroed buffer never matches
	std::vector<Packet> pk;
	Status s = encode(rd, true, seq_, c, data, pk);
	if (!s)
		return s;
	for (const Packet &p : pk) {
		s = t_->write(p, opt_.write_timeout_ms);
		if (!s)
			return lost(s.context(std::string("dlpc350: ") + c.name));
	}
	ReplyParser rp;
	rp.reset(seq_, rd);
	auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(opt_.read_timeout_ms);
	while (!rp.done()) {
		auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now())
				    .count();
		if (left <= 0)
			return lost({Error::Timeout, std::string("dlpc350: ") + c.name + ": no reply within " +
							     std::to_string(opt_.read_timeout_ms) + " ms"});
		Packet in;
		size_t n = 0;
		s = t_->read(in, n, static_cast<int>(left));
		if (!s)
			return lost(s.context(std::string("dlpc350: ") + c.name));
		s = rp.feed(in.data(), n);
		if (!s) {
			// A NACK leaves the link in step; anything else does not.
			bool nack = n >= 1 && (in[0] & kFlagNack);
			Status e(s.code(), std::string(c.name) + ": " + s.message());
			return nack ? e : lost(e);
		}
		if (rp.stale() > opt_.max_stale_replies)
			return lost({Error::Device, std::string("dlpc350: ") + c.name + ": " +
							    std::to_string(rp.stale()) + " replies with the wrong sequence"});
	}
	if (reply)
		*reply = rp.data();
	return Status::ok();
}

Status Dlpc350::write(const Command &c, const std::vector<uint8_t> &data)
{
	return transact(false, c, data, nullptr);
}

Status Dlpc350::read(const Command &c, const std::vector<uint8_t> &args, std::vector<uint8_t> &reply)
{
	return transact(true, c, args, &reply);
}

Status Dlpc350::read_u8(const Command &c, uint8_t &v)
{
	std::vector<uint8_t> r;
	Status s = read(c, {}, r);
	if (!s)
		return s;
	v = r[0]; // the parser guarantees at least one byte for a read
	return Status::ok();
}

Status Dlpc350::poll_u8(const Command &c, uint8_t mask, uint8_t want, uint8_t &v)
{
	auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(opt_.poll_timeout_ms);
	for (;;) {
		Status s = read_u8(c, v);
		if (!s)
			return s;
		if ((v & mask) == want)
			return Status::ok();
		if (std::chrono::steady_clock::now() >= deadline)
			return {Error::Timeout, std::string("dlpc350: ") + c.name + " did not reach the expected state within " +
							std::to_string(opt_.poll_timeout_ms) + " ms (reads " +
							std::to_string(v) + ")"};
		std::this_thread::sleep_for(std::chrono::milliseconds(opt_.poll_interval_ms));
	}
}

Status Dlpc350::validate(uint8_t &v)
{
	Status s = write(cmd::Validate, {0});
	if (!s)
		return s;
	s = poll_u8(cmd::Validate, kValidateBusy, 0, v);
	if (!s)
		return s.code() == Error::Timeout ? Status(Error::Timeout, "dlpc350: validation still busy after " +
										   std::to_string(opt_.poll_timeout_ms) + " ms")
						  : s;
	if (v & kValidateErrors)
		return {Error::Device, "dlpc350: the pattern sequence does not validate: " + validate_text(v)};
	return Status::ok();
}

Status Dlpc350::info(ProjectorInfo &out)
{
	out = {};
	out.name = name();
	std::vector<uint8_t> r;
	Status s = read(cmd::Version, {}, r);
	VersionInfo v;
	if (s)
		s = parse_version(r, v);
	if (s)
		s = read_u8(cmd::HwStatus, out.hw_status);
	if (s)
		s = read_u8(cmd::SysStatus, out.sys_status);
	if (s)
		s = read_u8(cmd::MainStatus, out.main_status);
	if (!s)
		return s.context("projector");
	out.firmware = v.app_text();
	return Status::ok();
}

Status Dlpc350::configure(const ProjectorSetup &setup)
{
	uint8_t v = 0;
	Status s = read_u8(cmd::HwStatus, v);
	if (!s)
		return s.context("projector");
	if (!(v & kHwInitOk) || (v & kHwErrors))
		return {Error::Device, "projector: hardware status " + hw_status_text(v)};
	auto step = [&](const Command &c, const std::vector<uint8_t> &d) {
		if (s)
			s = write(c, d);
	};
	step(cmd::StartStop, {static_cast<uint8_t>(Sequence::Stop)});
	const uint8_t led_cur[3] = {setup.led_current[0], setup.led_current[1], setup.led_current[2]};
	if (!setup.pattern_mode) {
		step(cmd::DisplayMode, {static_cast<uint8_t>(DisplayMode::Video)});
		if (s)
			s = poll_u8(cmd::DisplayMode, 0xFF, 0, v);
		step(cmd::InputSource, input_source(InputSource::Parallel, 1));
		step(cmd::LedCurrent, led_current(led_cur[0], led_cur[1], led_cur[2]));
		step(cmd::LedEnable, led_enable(true, true, true, true));
		return s.context("projector: video mode");
	}
	// Pattern mode from the video port: one 24-bit input frame as three 8-bit
	// patterns. In the DLPC350's 24-bit buffer bit planes 0-7 are green,
	// 8-15 red and 16-23 blue, so 8-bit pattern numbers 0, 1, 2 are G, R, B,
	// each lit by its own LED.
	const unsigned n = 3;
	const uint8_t group_led[n] = {2 /* G */, 1 /* R */, 4 /* B */};
	uint32_t period = setup.frame_period_us / n; // each pattern's share of the input frame
	std::vector<uint8_t> exp;
	Status e = exposure_period(period, period, exp);
	if (!e)
		return e.context("projector");
	std::vector<uint8_t> lut;
	for (unsigned i = 0; i < n; i++) {
		LutEntry le;
		le.trigger = i == 0 ? LutTrigger::ExternalPos : LutTrigger::None; // first on VSYNC, the rest follow
		le.pattern = static_cast<uint8_t>(i);
		le.bit_depth = 8;
		le.leds = group_led[i];
		le.buffer_swap = i == 0;
		uint8_t b[3];
		e = lut_entry(le, b);
		if (!e)
			return e.context("projector");
		lut.insert(lut.end(), b, b + 3);
	}
	step(cmd::DisplayMode, {static_cast<uint8_t>(DisplayMode::Pattern)});
	if (s)
		s = poll_u8(cmd::DisplayMode, 0xFF, 1, v);
	step(cmd::PatternSource, {static_cast<uint8_t>(PatternSource::Video)});
	step(cmd::LutConfig, lut_config(n, true, n, 1));
	step(cmd::TriggerMode, {static_cast<uint8_t>(TriggerMode::Vsync)});
	step(cmd::ExposurePeriod, exp);
	step(cmd::MboxOpen, {static_cast<uint8_t>(Mailbox::PatternLut)});
	step(cmd::MboxOffset, {0});
	step(cmd::MboxData, lut);
	step(cmd::MboxOpen, {static_cast<uint8_t>(Mailbox::Close)});
	const uint8_t rise = static_cast<uint8_t>(std::clamp(setup.trigger_delay_code, 0, 0xD5));
	step(cmd::TrigOut1, trig_out1(!setup.trigger_active_high, rise, kDelayZero));
	step(cmd::TrigOut2, trig_out2(!setup.trigger_active_high, rise));
	step(cmd::LedCurrent, led_current(led_cur[0], led_cur[1], led_cur[2]));
	step(cmd::LedEnable, led_enable(true, true, true, true));
	if (s)
		s = validate(v);
	step(cmd::StartStop, {static_cast<uint8_t>(Sequence::Start)});
	// Coming out of video mode the first start is sometimes ignored
	// (pycrafter4500): check the sequencer runs, start once more if not.
	if (s)
		s = read_u8(cmd::MainStatus, v);
	if (s && !(v & 0x02)) {
		step(cmd::StartStop, {static_cast<uint8_t>(Sequence::Start)});
		if (s)
			s = poll_u8(cmd::MainStatus, 0x02, 0x02, v);
	}
	return s.context("projector: pattern mode");
}

Status Dlpc350::standby(bool on)
{
	Status s = write(cmd::Power, {static_cast<uint8_t>(on ? 1 : 0)});
	uint8_t v = 0;
	if (s)
		s = poll_u8(cmd::Power, 0x01, on ? 1 : 0, v);
	if (s && !on)
		s = poll_u8(cmd::HwStatus, kHwInitOk, kHwInitOk, v);
	return s.context(on ? "projector: standby" : "projector: wake");
}

} // namespace fringe
