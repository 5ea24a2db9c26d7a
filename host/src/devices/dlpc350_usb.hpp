// DLPC350 projector control over USB HID: the transport seam, its libusb
// implementation, and the ProjectorControl built on the packet protocol.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "devices/dlpc350_protocol.hpp"
#include "devices/projector.hpp"

namespace fringe {

// One HID report channel (64-byte reports, no report IDs).
class HidTransport {
public:
	virtual ~HidTransport() = default;
	// Sends one report. Error::Timeout, or Error::Device (vanished, I/O).
	virtual Status write(const dlpc350::Packet &p, int timeout_ms) = 0;
	// Receives one report; n is the number of bytes received (0 for a
	// zero-length packet). Error::Timeout when nothing arrives in time.
	virtual Status read(dlpc350::Packet &p, size_t &n, int timeout_ms) = 0;
	virtual std::string name() const = 0;
};

// libusb implementation: explicit context, kernel-driver auto-detach, HID
// interface and its interrupt endpoints found from the descriptors.
class UsbHidTransport : public HidTransport {
public:
	~UsbHidTransport() override;
	// Opens the first device with vid:pid. Error::NotFound (none on the bus),
	// Error::Permission (with the udev rule to install), Error::Device.
	static Status open(uint16_t vid, uint16_t pid, std::unique_ptr<HidTransport> &out);
	Status write(const dlpc350::Packet &p, int timeout_ms) override;
	Status read(dlpc350::Packet &p, size_t &n, int timeout_ms) override;
	std::string name() const override { return name_; }

private:
	UsbHidTransport() = default;
	struct Impl;
	std::unique_ptr<Impl> impl_;
	std::string name_;
};

struct Dlpc350Options {
	uint16_t vid = 0x0451, pid = 0x6401;
	int write_timeout_ms = 1000;     // per OUT report
	int read_timeout_ms = 2000;      // per reply (TI's SDK uses 2 s)
	int poll_timeout_ms = 3000;      // validate / mode change / wake polls
	int poll_interval_ms = 20;
	unsigned max_stale_replies = 8;  // replies with an old sequence byte skipped per command
};

// The DLPC350 as a ProjectorControl. The transport comes from `opener`
// (UsbHidTransport::open by default; tests hand in a fake).
class Dlpc350 : public ProjectorControl {
public:
	using Opener = std::function<Status(std::unique_ptr<HidTransport> &)>;
	explicit Dlpc350(const Dlpc350Options &opt = {}, Opener opener = nullptr);

	Status open() override;
	Status info(ProjectorInfo &out) override;
	// The "structured light from HDMI" sequence (docs/hardware.md §1.4) for a
	// 24-bit colour frame shown as three 8-bit patterns (G, R, B bit-plane
	// groups) on VSYNC, or plain video mode when setup.pattern_mode is false.
	Status configure(const ProjectorSetup &setup) override;
	Status standby(bool on) override;
	std::string name() const override;

	// One command: a write with ACK, or a read with its reply data.
	Status write(const dlpc350::Command &c, const std::vector<uint8_t> &data);
	Status read(const dlpc350::Command &c, const std::vector<uint8_t> &args, std::vector<uint8_t> &reply);
	Status read_u8(const dlpc350::Command &c, uint8_t &v);
	// Starts validation and polls until the busy bit clears (Error::Timeout)
	// or reports the errors in the result (Error::Device). v = the last read.
	Status validate(uint8_t &v);
	bool is_open() const { return static_cast<bool>(t_); }

private:
	Status transact(bool read, const dlpc350::Command &c, const std::vector<uint8_t> &data,
			std::vector<uint8_t> *reply);
	Status poll_u8(const dlpc350::Command &c, uint8_t mask, uint8_t want, uint8_t &v);
	Status lost(const Status &s);

	Dlpc350Options opt_;
	Opener opener_;
	std::unique_ptr<HidTransport> t_;
	uint8_t seq_ = 0;
};

} // namespace fringe
