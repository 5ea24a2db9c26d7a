// fringe devices: what scanner-head hardware this machine has, and what is
// wrong with any that cannot be used.
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "core/json.hpp"
#include "devices/enumerate.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"(usage: fringe devices [--json] [--usb-vid ID --usb-pid ID]

Lists cameras (libcamera, with their RGB modes), display connectors (DRM/KMS,
with their modes), DLP controllers on USB (DLPC350, with firmware) and GPIO
chips. Each entry that cannot be used says why and how to fix it; a class
with nothing in it says "none found".

options:
  --usb-vid ID --usb-pid ID   the projector's USB ids (default 0x0451 0x6401)

example:
  fringe devices --json
)";

void section(const char *title, size_t n, const std::string &err)
{
	std::cout << title << ":";
	if (!err.empty())
		std::cout << " cannot list: " << err << "\n";
	else if (n == 0)
		std::cout << " none found\n";
	else
		std::cout << "\n";
}

void problem(const std::string &p)
{
	if (!p.empty())
		std::cout << "      problem: " << p << "\n";
}

Status run(const Args &a)
{
	Status s = a.only({"usb-vid", "usb-pid"});
	long vid, pid;
	if (!s || !(s = a.integer("usb-vid", 0x0451, 0, 0xFFFF, vid)) || !(s = a.integer("usb-pid", 0x6401, 0, 0xFFFF, pid)))
		return s;
	DeviceList l = enumerate_devices(uint16_t(vid), uint16_t(pid));
	if (a.json) {
		Json j;
		j.begin_object();
		j.begin_array("cameras");
		for (const auto &c : l.cameras) {
			j.begin_object().str("id", c.id).str("model", c.model).begin_array("modes");
			for (const auto &m : c.modes)
				j.str(nullptr, m);
			j.end_array().str("problem", c.problem).end_object();
		}
		j.end_array().str("cameras_error", l.camera_error);
		j.begin_array("displays");
		for (const auto &d : l.displays) {
			j.begin_object().str("name", d.name).boolean("connected", d.connected).begin_array("modes");
			for (const auto &m : d.modes)
				j.str(nullptr, m);
			j.end_array().str("problem", d.problem).end_object();
		}
		j.end_array().str("displays_error", l.display_error);
		j.begin_array("projectors");
		for (const auto &p : l.projectors)
			j.begin_object()
				.str("name", p.name)
				.integer("usb_vid", p.vid)
				.integer("usb_pid", p.pid)
				.str("firmware", p.firmware)
				.str("problem", p.problem)
				.end_object();
		j.end_array().str("projectors_error", l.projector_error);
		j.begin_array("gpio_chips");
		for (const auto &g : l.gpio)
			j.begin_object()
				.str("name", g.name)
				.str("label", g.label)
				.integer("lines", g.lines)
				.str("problem", g.problem)
				.end_object();
		j.end_array().str("gpio_error", l.gpio_error).end_object();
		std::printf("%s\n", j.text().c_str());
		return Status::ok();
	}
	section("cameras", l.cameras.size(), l.camera_error);
	for (const auto &c : l.cameras) {
		std::cout << "  " << c.id << (c.model.empty() ? "" : " (" + c.model + ")") << "\n";
		if (!c.modes.empty()) {
			std::cout << "      modes:";
			for (const auto &m : c.modes)
				std::cout << " " << m;
			std::cout << "\n";
		}
		problem(c.problem);
	}
	section("displays", l.displays.size(), l.display_error);
	for (const auto &d : l.displays) {
		std::cout << "  " << d.name << (d.connected ? " (connected)" : "") << "\n";
		if (!d.modes.empty()) {
			std::cout << "      modes:";
			for (size_t i = 0; i < d.modes.size() && i < 12; i++)
				std::cout << " " << d.modes[i];
			if (d.modes.size() > 12)
				std::cout << " (+" << d.modes.size() - 12 << " more)";
			std::cout << "\n";
		}
		problem(d.problem);
	}
	section("projectors (USB)", l.projectors.size(), l.projector_error);
	for (const auto &p : l.projectors) {
		std::cout << "  " << p.name << (p.firmware.empty() ? "" : ", firmware " + p.firmware) << "\n";
		problem(p.problem);
	}
	section("gpio chips", l.gpio.size(), l.gpio_error);
	for (const auto &g : l.gpio) {
		std::cout << "  " << g.name;
		if (!g.label.empty())
			std::cout << " [" << g.label << "] " << g.lines << " lines";
		std::cout << "\n";
		problem(g.problem);
	}
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("devices", "list cameras, displays, projectors and GPIO chips (and what is wrong with them)", kUsage,
	       run);

} // namespace fringe::cli
