// hw_checks: the real device backends (libcamera, libgpiod, libusb, DRM)
// and the scan session against the emulated scanner head. Runs inside the
// guest, started by guest.sh once per group, with the head described by the
// environment guest.sh exports (EMUHEAD_*).
//
// Usage: hw_checks camera|gpio|projector|display|session
// Prints one line per check, "PASS <group>.<check>: <detail>" or
// "FAIL <group>.<check>: <detail>" (INFO lines are progress), and exits 1
// if any check failed.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <thread>
#include <time.h>
#include <unistd.h>
#include <vector>

#include "devices/dlpc350_usb.hpp"

namespace {

using namespace fringe;

// ---- reporting ---------------------------------------------------------

std::string group;
int failures = 0;

std::string fmt(const char *f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char *f, ...)
{
	char b[2048];
	va_list ap;
	va_start(ap, f);
	vsnprintf(b, sizeof b, f, ap);
	va_end(ap);
	return b;
}

void pass(const std::string &name, const std::string &detail)
{
	std::printf("PASS %s.%s: %s\n", group.c_str(), name.c_str(), detail.c_str());
	std::fflush(stdout);
}

void fail(const std::string &name, const std::string &detail)
{
	std::printf("FAIL %s.%s: %s\n", group.c_str(), name.c_str(), detail.c_str());
	std::fflush(stdout);
	failures++;
}

void info(const std::string &msg)
{
	std::printf("INFO %s: %s\n", group.c_str(), msg.c_str());
	std::fflush(stdout);
}

// Reports a check from a Status: PASS with `detail`, or FAIL with the error.
bool check(const std::string &name, const Status &s, const std::string &detail)
{
	if (s)
		pass(name, detail);
	else
		fail(name, std::string(error_name(s.code())) + ": " + s.message());
	return static_cast<bool>(s);
}

bool expect(const std::string &name, bool ok, const std::string &detail)
{
	if (ok)
		pass(name, detail);
	else
		fail(name, detail);
	return ok;
}

// ---- the emulated head's environment -----------------------------------

std::string env(const char *k)
{
	const char *v = std::getenv(k);
	return v ? v : "";
}

int64_t mono_ns()
{
	timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

double ms_since(int64_t t0)
{
	return double(mono_ns() - t0) / 1e6;
}

bool write_file(const std::string &path, const std::string &text)
{
	int fd = ::open(path.c_str(), O_WRONLY);
	if (fd < 0)
		return false;
	bool ok = ::write(fd, text.data(), text.size()) == ssize_t(text.size());
	::close(fd);
	return ok;
}

std::string read_file(const std::string &path)
{
	std::ifstream f(path);
	std::stringstream ss;
	ss << f.rdbuf();
	return ss.str();
}

// The DLPC350 emulator: its control FIFO and its log.
struct Emulator {
	std::string ctl = env("EMUHEAD_EMU_CTL"), log = env("EMUHEAD_EMU_LOG");

	bool send(const std::string &cmd) const { return write_file(ctl, cmd + "\n"); }
	// The log's size now: lines() from this mark on are what happened since.
	size_t mark() const
	{
		struct stat st;
		return ::stat(log.c_str(), &st) == 0 ? size_t(st.st_size) : 0;
	}
	std::vector<std::string> lines(size_t from, const std::string &kind = "") const
	{
		std::string all = read_file(log);
		std::vector<std::string> out;
		std::istringstream in(from < all.size() ? all.substr(from) : "");
		for (std::string l; std::getline(in, l);) {
			size_t sp = l.find(' ');
			if (sp == std::string::npos)
				continue;
			if (kind.empty() || l.compare(sp + 1, kind.size(), kind) == 0)
				out.push_back(l);
		}
		return out;
	}
	// Waits until the emulator has logged a control command (it reads the FIFO
	// asynchronously).
	bool control(const std::string &cmd) const
	{
		size_t m = mark();
		if (!send(cmd))
			return false;
		for (int i = 0; i < 100; i++) {
			for (const std::string &l : lines(m, "CTL "))
				if (l.find("CTL " + cmd) != std::string::npos)
					return true;
			std::this_thread::sleep_for(std::chrono::milliseconds(20));
		}
		return false;
	}
};

// "CMD seq=.. flags=.. cmd=1A:24 NAME W len=1 [02] -> ACK": the command
// (CMD2:CMD3), direction, data and verdict of one logged message.
struct LoggedCmd {
	std::string cmd, dir, data, verdict;
};

std::vector<LoggedCmd> parse_cmds(const std::vector<std::string> &lines)
{
	std::vector<LoggedCmd> out;
	for (const std::string &l : lines) {
		LoggedCmd c;
		size_t p = l.find("cmd=");
		if (p == std::string::npos)
			continue;
		c.cmd = l.substr(p + 4, 5);
		std::istringstream in(l.substr(p + 10));
		std::string name;
		in >> name >> c.dir;
		size_t b = l.find('['), e = l.find(']');
		if (b != std::string::npos && e != std::string::npos)
			c.data = l.substr(b + 1, e - b - 1);
		size_t v = l.find("-> ");
		if (v != std::string::npos)
			c.verdict = l.substr(v + 3);
		out.push_back(c);
	}
	return out;
}

// ---- projector: the libusb DLPC350 backend against the emulator ---------

Dlpc350Options quick_options()
{
	Dlpc350Options o;
	o.read_timeout_ms = 1000; // the timeout checks wait this long
	return o;
}

void projector_checks()
{
	Emulator emu;
	const std::string gadget = env("EMUHEAD_GADGET"), udc = env("EMUHEAD_UDC");
	if (emu.ctl.empty() || gadget.empty() || udc.empty()) {
		fail("setup", "EMUHEAD_EMU_CTL / EMUHEAD_GADGET / EMUHEAD_UDC not set (the gadget did not come up)");
		return;
	}
	auto owner = std::make_unique<Dlpc350>(quick_options());
	Dlpc350 &p = *owner;
	int64_t t0 = mono_ns();
	if (!check("open", p.open(), "the libusb backend finds 0451:6401, detaches usbhid and claims the HID interface"))
		return;
	info(fmt("open took %.0f ms: %s", ms_since(t0), p.name().c_str()));
	expect("name", p.name().find("0451:6401") != std::string::npos, p.name());

	ProjectorInfo pi;
	Status s = p.info(pi);
	if (check("info", s, fmt("firmware %s, status hw %02X sys %02X main %02X", pi.firmware.c_str(), pi.hw_status,
				      pi.sys_status, pi.main_status)))
		expect("info.values", pi.firmware == "4.4.0" && pi.hw_status == 0x01 && pi.sys_status == 0x01,
		       fmt("emulator reports firmware 4.4.0, hw 01, sys 01; backend read '%s' %02X %02X",
			   pi.firmware.c_str(), pi.hw_status, pi.sys_status));

	// The scanner's command sequence (hardware.md §1.4), checked on the
	// emulator's side: order, payloads, no NACK, a passing validation.
	ProjectorSetup setup;
	size_t m = emu.mark();
	t0 = mono_ns();
	s = p.configure(setup);
	double cfg_ms = ms_since(t0);
	if (check("configure", s, fmt("pattern mode, %u us frame period, in %.0f ms", setup.frame_period_us, cfg_ms))) {
		std::vector<LoggedCmd> cmds = parse_cmds(emu.lines(m, "CMD "));
		std::vector<std::string> writes;
		std::map<std::string, std::string> data;
		int nacks = 0;
		for (const LoggedCmd &c : cmds) {
			if (c.verdict.rfind("NACK", 0) == 0)
				nacks++;
			if (c.dir == "W") {
				writes.push_back(c.cmd);
				data[c.cmd] = c.data;
			}
		}
		auto pos = [&](const std::string &c) {
			auto it = std::find(writes.begin(), writes.end(), c);
			return it == writes.end() ? -1 : int(it - writes.begin());
		};
		auto last = [&](const std::string &c) {
			auto it = std::find(writes.rbegin(), writes.rend(), c);
			return it == writes.rend() ? -1 : int(writes.rend() - it - 1);
		};
		std::string seq;
		for (const std::string &w : writes)
			seq += w + " ";
		info("configure wrote: " + seq);
		bool order = !writes.empty() && writes.front() == "1A:24" && data.count("1A:24") &&
			     pos("1A:1B") > 0 && pos("1A:22") > pos("1A:1B") && pos("1A:31") > 0 && pos("1A:23") > 0 &&
			     pos("1A:29") > 0 && pos("1A:33") > 0 && pos("1A:34") > pos("1A:33") &&
			     last("1A:33") > pos("1A:34") && pos("1A:1A") > last("1A:33") && pos("1A:1A") > pos("1A:29") &&
			     last("1A:24") > pos("1A:1A") && writes.back() == "1A:24";
		expect("configure.order", order,
		       "stop first; pattern mode before its source; LUT config, trigger mode, exposure and the LUT "
		       "mailbox before validation; start last" + std::string(order ? "" : ": got " + seq));
		expect("configure.payloads",
		       data["1A:1B"] == "01" && data["1A:22"] == "00" && data["1A:23"] == "00" && data["1A:24"] == "02",
		       fmt("display mode [%s] (01), pattern source [%s] (00), VSYNC trigger [%s] (00), last start/stop [%s] (02)",
			   data["1A:1B"].c_str(), data["1A:22"].c_str(), data["1A:23"].c_str(), data["1A:24"].c_str()));
		expect("configure.acks", nacks == 0, fmt("%d NACKed commands in %zu", nacks, cmds.size()));
		std::vector<std::string> warn = emu.lines(m, "WARN");
		expect("configure.started", !emu.lines(m, "START").empty() && warn.empty(),
		       emu.lines(m, "START").empty() ? "the emulator's sequencer never started"
						     : warn.empty() ? "the emulator's sequencer runs after a passing validation"
								    : warn.front());
	}

	// An unknown command is NACKed; the link stays in step.
	std::vector<uint8_t> r;
	s = p.read({0x7F, 0x7E, "bogus"}, {}, r);
	expect("nack.unknown", s.code() == Error::Device && s.message().find("NACK") != std::string::npos,
	       s ? "the bogus read 7F:7E succeeded" : std::string(error_name(s.code())) + ": " + s.message());
	uint8_t v = 0;
	s = p.read_u8(dlpc350::cmd::HwStatus, v);
	check("nack.in_step", s, fmt("the next command after a NACK works (hw status %02X)", v));

	// A command the controller fails (forced NACK) fails configure() cleanly.
	if (emu.control("nack 1A:1B")) {
		s = p.configure(setup);
		expect("nack.configure", s.code() == Error::Device && s.message().find("display mode") != std::string::npos,
		       s ? "configure() succeeded although display mode was NACKed"
			 : std::string(error_name(s.code())) + ": " + s.message());
		emu.control("nack-clear");
		check("nack.recover", p.configure(setup), "configure() works again once the NACKs stop");
	} else {
		fail("nack.configure", "the emulator did not take the control command");
	}

	// Validation: polls through busy; reports an invalid exposure/period.
	emu.control("busy 5");
	m = emu.mark();
	s = p.validate(v);
	size_t polls = 0;
	for (const LoggedCmd &c : parse_cmds(emu.lines(m, "CMD ")))
		polls += c.cmd == "1A:1A" && c.dir == "R";
	check("validate.busy", s, fmt("validation passed after %zu status reads (busy for 5)", polls));
	emu.control("busy 2");
	// Exposure 5000 us in a 5100 us period: less than 230 us apart.
	s = p.write(dlpc350::cmd::ExposurePeriod, {0x88, 0x13, 0, 0, 0xEC, 0x13, 0, 0});
	if (s)
		s = p.validate(v);
	expect("validate.invalid", s.code() == Error::Device,
	       s ? "a 5000/5100 us exposure/period validated"
		 : fmt("%s: %s (result %02X)", error_name(s.code()), s.message().c_str(), v));
	check("validate.restore", p.configure(setup), "configure() restores a valid sequence");

	// Timeout: the projector stops answering. The backend gives up after its
	// read timeout, drops the link, and a new open() works once it answers.
	if (emu.control("silent")) {
		t0 = mono_ns();
		s = p.read_u8(dlpc350::cmd::HwStatus, v);
		double ms = ms_since(t0);
		expect("timeout", s.code() == Error::Timeout && ms >= 900 && ms < 3000,
		       fmt("%s after %.0f ms (read timeout 1000 ms): %s", error_name(s.code()), ms, s.message().c_str()));
		expect("timeout.dropped", !p.is_open(), "the link is dropped after a timeout (a reply may be half-read)");
		emu.control("answer");
		check("timeout.reopen", p.open(), "open() works again once the projector answers");
	} else {
		fail("timeout", "the emulator did not take the control command");
	}

	// One owner at a time: a second instance is told the interface is busy.
	{
		Dlpc350 other(quick_options());
		s = other.open();
		expect("exclusive", s.code() == Error::Device && s.message().find("another program") != std::string::npos,
		       s ? "a second instance opened the projector while the first held it"
			 : std::string(error_name(s.code())) + ": " + s.message());
	}
	owner.reset(); // releases the interface

	// Unbind mid-command: the device vanishes while the backend waits for a
	// reply. It must fail with a device error at once, not wait out its
	// timeout; open() then reports it missing; after a rebind open() works.
	Dlpc350Options slow = quick_options();
	slow.read_timeout_ms = 8000;
	Dlpc350 q(slow);
	if (check("unbind.open", q.open(), "a second backend instance opens the projector")) {
		emu.control("silent");
		Status ts;
		double ms = 0;
		std::thread th([&] {
			int64_t a = mono_ns();
			uint8_t x = 0;
			ts = q.read_u8(dlpc350::cmd::MainStatus, x);
			ms = ms_since(a);
		});
		std::this_thread::sleep_for(std::chrono::milliseconds(500));
		int64_t tu = mono_ns();
		bool unbound = write_file(gadget + "/UDC", "\n");
		th.join();
		info(fmt("UDC unbind took effect; the command returned %.0f ms after the unbind", ms_since(tu)));
		expect("unbind.midcommand", unbound && ts.code() == Error::Device && ms < 7000,
		       fmt("%s after %.0f ms (read timeout 8000 ms): %s", error_name(ts.code()), ms, ts.message().c_str()));
		Dlpc350 gone(quick_options());
		s = gone.open();
		expect("unbind.notfound", s.code() == Error::NotFound,
		       s ? "open() succeeded with the projector unbound"
			 : std::string(error_name(s.code())) + ": " + s.message());
		emu.control("answer");
		write_file(gadget + "/UDC", udc + "\n");
		t0 = mono_ns();
		Status os;
		do {
			std::this_thread::sleep_for(std::chrono::milliseconds(250));
			os = q.open();
		} while (!os && ms_since(t0) < 20000);
		check("unbind.rebind", os, fmt("open() works %.1f s after the UDC is bound again", ms_since(t0) / 1000));
		if (os)
			check("unbind.configure", q.configure(setup), "configure() on the re-enumerated projector");
	}

	// Standby and wake (on the re-opened instance).
	if (q.is_open() || q.open()) {
		m = emu.mark();
		s = q.standby(true);
		check("standby", s, "standby(true), the emulator stopped its sequencer: " +
					    std::string(emu.lines(m, "STOP").empty() ? "no" : "yes"));
		check("wake", q.standby(false), "standby(false), hardware status back to init OK");
	} else {
		fail("standby", "cannot open the projector again");
	}
}

// ---- main ---------------------------------------------------------------

const std::map<std::string, std::function<void()>> groups = {
	{"projector", projector_checks},
};

} // namespace

int main(int argc, char **argv)
{
	if (argc != 2 || !groups.count(argv[1])) {
		std::fprintf(stderr, "usage: hw_checks GROUP  (");
		for (const auto &g : groups)
			std::fprintf(stderr, " %s", g.first.c_str());
		std::fprintf(stderr, " )\n");
		return 2;
	}
	group = argv[1];
	groups.at(group)();
	return failures ? 1 : 0;
}
