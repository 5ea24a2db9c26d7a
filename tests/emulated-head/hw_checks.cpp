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
#include <cmath>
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
#include <xf86drm.h>

#include "devices/dlpc350_usb.hpp"
#include "devices/drm_display.hpp"
#include "devices/enumerate.hpp"
#include "devices/gpiod_trigger.hpp"
#include "devices/libcamera_camera.hpp"
#include "platform/rpi/rpi_board.hpp"
#include "session/scan_session.hpp"
#include "core/decoder.hpp"
#include "io/pattern_file.hpp"
#include "session/decode_fn.hpp"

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

std::string trim_value(std::string s)
{
	while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
		s.pop_back();
	return s;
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

	// The scanner's command sequence (docs/hardware.md §1.4), checked on the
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

// ---- shared helpers for the device groups --------------------------------

double median(std::vector<double> v)
{
	if (v.empty())
		return 0;
	std::sort(v.begin(), v.end());
	return v[v.size() / 2];
}

// gpio-sim drives an input line through its "pull" attribute.
std::string sim_attr(int line, const char *attr)
{
	return env("EMUHEAD_GPIO_SIM") + "/sim_gpio" + std::to_string(line) + "/" + attr;
}

bool sim_pull(int line, bool up)
{
	return write_file(sim_attr(line, "pull"), up ? "pull-up" : "pull-down");
}

int env_int(const char *k, int def)
{
	std::string v = env(k);
	return v.empty() ? def : std::atoi(v.c_str());
}

// An RGB test image: vertical stripes, shifted by `phase` px.
RgbImage stripes(uint32_t w, uint32_t h, uint32_t phase)
{
	RgbImage img;
	img.width = w;
	img.height = h;
	img.rgb.resize(size_t(w) * h * 3);
	for (uint32_t y = 0; y < h; y++)
		for (uint32_t x = 0; x < w; x++) {
			uint8_t *p = &img.rgb[(size_t(y) * w + x) * 3];
			uint32_t band = ((x + phase) / 16) % 3;
			p[0] = band == 0 ? 255 : 0;
			p[1] = band == 1 ? 255 : 0;
			p[2] = band == 2 ? 255 : 0;
		}
	return img;
}

// Distinct colours along the middle row of a frame (vimc shows colour bars).
size_t distinct_colours(const Frame &f)
{
	std::vector<uint32_t> seen;
	const uint8_t *row = f.data + size_t(f.stride) * (f.height / 2);
	for (uint32_t x = 0; x < f.width; x += 4) {
		uint32_t c = uint32_t(row[3 * x]) << 16 | uint32_t(row[3 * x + 1]) << 8 | row[3 * x + 2];
		if (std::find(seen.begin(), seen.end(), c) == seen.end())
			seen.push_back(c);
	}
	return seen.size();
}

// ---- camera: the libcamera backend on vimc ------------------------------

void camera_checks()
{
	std::vector<CameraInfo> cams;
	Status s = LibcameraCamera::list(cams);
	std::string ids;
	const CameraInfo *vimc = nullptr;
	for (const CameraInfo &c : cams) {
		ids += (ids.empty() ? "" : ", ") + c.id + (c.problem.empty() ? "" : " (" + c.problem + ")");
		if (!vimc && c.id.find("vimc") != std::string::npos)
			vimc = &c;
	}
	if (!check("list", s, ids))
		return;
	if (!expect("list.vimc", vimc && vimc->problem.empty() && !vimc->modes.empty(),
		    vimc ? fmt("%s: %zu RGB modes, first %s", vimc->id.c_str(), vimc->modes.size(),
			       vimc->modes.empty() ? "-" : vimc->modes.front().c_str())
			 : "no vimc camera among: " + ids))
		return;

	LibcameraCamera cam;
	CameraConfig cfg;
	cfg.id = vimc->id;
	cfg.width = 640;
	cfg.height = 480;
	cfg.format = PixelFormat::BGR888;
	cfg.buffers = 4;
	int64_t t0 = mono_ns();
	s = cam.start(cfg);
	if (!check("start", s,
		   fmt("%ux%u BGR888 (%s) in %.0f ms", cam.width(), cam.height(),
		       cam.adjusted().empty() ? "as asked" : ("adjusted " + cam.adjusted()).c_str(), ms_since(t0))))
		return;
	expect("start.size", cam.width() >= 600 && cam.width() <= 640 && cam.height() == 480,
	       fmt("%ux%u for 640x480 (vimc under libcamera 0.0.3 gives 636x480)", cam.width(), cam.height()));

	// 12 frames through 4 buffers: every buffer is recycled at least twice.
	const int n = 12;
	int got = 0;
	bool fields = true, order = true, clock = true, content = true;
	std::string why;
	uint64_t last_seq = 0;
	int64_t last_ts = 0, t_first = 0;
	std::vector<double> dt;
	t0 = mono_ns();
	for (int i = 0; i < n; i++) {
		Frame f;
		int64_t before = mono_ns();
		s = cam.capture(f, 5000);
		int64_t after = mono_ns();
		if (!s) {
			why = fmt("frame %d: %s: %s", i, error_name(s.code()), s.message().c_str());
			break;
		}
		got++;
		if (!f.data || f.width != cam.width() || f.height != cam.height() || f.stride < 3 * f.width || !f.hold) {
			fields = false;
			why = fmt("frame %d: data %p %ux%u stride %u", i, static_cast<const void *>(f.data), f.width,
				  f.height, f.stride);
		}
		if (i > 0 && (f.sequence <= last_seq || f.timestamp_ns <= last_ts)) {
			order = false;
			why = fmt("frame %d: sequence %" PRIu64 " after %" PRIu64 ", ts %" PRId64 " after %" PRId64, i,
				  f.sequence, last_seq, f.timestamp_ns, last_ts);
		}
		// A sensor timestamp on CLOCK_MONOTONIC: before capture() returned,
		// and not older than the wait plus a few frames of queueing.
		if (f.timestamp_ns > after || f.timestamp_ns < before - 2000000000LL) {
			clock = false;
			why = fmt("frame %d: timestamp %" PRId64 " outside [%" PRId64 " - 2 s, %" PRId64 "]", i,
				  f.timestamp_ns, before, after);
		}
		if (f.data && distinct_colours(f) < 4) {
			content = false;
			why = fmt("frame %d: %zu distinct colours on the middle row (vimc draws colour bars)", i,
				  distinct_colours(f));
		}
		if (i > 0)
			dt.push_back(double(f.timestamp_ns - last_ts) / 1e6);
		else
			t_first = f.timestamp_ns;
		last_seq = f.sequence;
		last_ts = f.timestamp_ns;
	}
	double total_ms = ms_since(t0);
	if (expect("capture", got == n, fmt("%d of %d frames through %u buffers in %.0f ms%s", got, n, cfg.buffers,
					    total_ms, got == n ? "" : (": " + why).c_str()))) {
		expect("capture.fields", fields, fields ? "data, size, stride and buffer hold set on every frame" : why);
		expect("capture.order", order, order ? "sequence numbers and timestamps strictly increase" : why);
		expect("capture.timestamps", clock,
		       clock ? fmt("sensor timestamps on CLOCK_MONOTONIC, median interval %.1f ms over %.0f ms",
				   median(dt), double(last_ts - t_first) / 1e6)
			     : why);
		expect("capture.content", content, content ? "every frame shows vimc's colour bars" : why);
	}

	// Recycling: frames held keep their buffers; once all are held, no
	// frame can come; dropping them lets capture go on.
	std::vector<Frame> held;
	Status hs;
	for (int i = 0; i < 12; i++) {
		Frame f;
		hs = cam.capture(f, 1500);
		if (!hs)
			break;
		held.push_back(std::move(f));
	}
	bool starved = hs.code() == Error::Timeout && held.size() >= 2 && held.size() <= 8;
	size_t nheld = held.size();
	held.clear();
	Frame again;
	Status as = cam.capture(again, 5000);
	expect("recycle", starved && as,
	       fmt("%zu frames held -> %s; after releasing them: %s", nheld,
		   hs ? "still capturing (buffers not held?)" : error_name(hs.code()),
		   as ? "capturing again" : as.message().c_str()));
	again = Frame{};

	// stop(): clean, and capture() then says so; a restart works.
	cam.stop();
	Frame f;
	s = cam.capture(f, 200);
	expect("stop", s.code() == Error::Device, s ? "capture() after stop() returned a frame"
						   : std::string(error_name(s.code())) + ": " + s.message());
	s = cam.start(cfg);
	if (s)
		s = cam.capture(f, 5000);
	f = Frame{};
	check("restart", s, "start() after stop(), one frame");
	cam.stop();

	// Manual exposure on a camera without the control: a clear error.
	CameraConfig ex = cfg;
	ex.exposure_us = 10000;
	LibcameraCamera cam2;
	s = cam2.start(ex);
	expect("exposure.unsupported", s.code() == Error::Device,
	       s ? "start() with exposure_us accepted on vimc (it has no ExposureTime control)"
		 : std::string(error_name(s.code())) + ": " + s.message());
	cam2.stop();
}

// ---- gpio: the libgpiod backend on gpio-sim ------------------------------

void gpio_checks()
{
	const std::string label = env("EMUHEAD_GPIO_LABEL"), chip = env("EMUHEAD_GPIO_CHIP");
	const int spare = env_int("EMUHEAD_SPARE_LINE", 3), strobe_line = env_int("EMUHEAD_STROBE_LINE", 2);
	if (chip.empty()) {
		fail("setup", "EMUHEAD_GPIO_CHIP not set (the gpio-sim chip did not come up)");
		return;
	}
	info("libgpiod " + gpiod_version());
	std::vector<GpioChipInfo> chips;
	Status s = list_gpio_chips(chips);
	const GpioChipInfo *sim = nullptr;
	for (const GpioChipInfo &c : chips)
		if (c.label == label)
			sim = &c;
	if (check("list", s, fmt("%zu chips", chips.size())))
		expect("list.sim", sim && sim->lines == 4 && sim->problem.empty(),
		       sim ? fmt("%s '%s', %u lines", sim->name.c_str(), sim->label.c_str(), sim->lines)
			   : "no chip labelled " + label);

	// Edges on a line only this check drives: by label, rising edges.
	TriggerConfig tc;
	tc.chip = label;
	tc.input_line = spare;
	tc.strobe_line = strobe_line;
	tc.edge = Edge::Rising;
	{
		GpiodTrigger t;
		s = t.open(tc);
		if (!check("open", s, "by label '" + label + "': " + t.name()))
			return;
		sim_pull(spare, false);
		(void)t.flush();
		int ok = 0;
		std::string why;
		std::vector<double> lat;
		for (int i = 0; i < 5; i++) {
			int64_t a = mono_ns();
			sim_pull(spare, true);
			int64_t b = mono_ns();
			int64_t ts = 0;
			s = t.wait_edge(1000, ts);
			int64_t c = mono_ns();
			sim_pull(spare, false); // a falling edge the rising-edge wait must skip
			if (!s) {
				why = fmt("edge %d: %s", i, s.message().c_str());
				continue;
			}
			if (ts < a || ts > b) {
				why = fmt("edge %d: timestamp %" PRId64 " outside the pull write [%" PRId64 ", %" PRId64 "]", i,
					  ts, a, b);
				continue;
			}
			lat.push_back(double(c - ts) / 1e6);
			ok++;
		}
		expect("edges", ok == 5,
		       ok == 5 ? fmt("5 rising edges, each kernel timestamp inside its pull write; delivered %.1f ms after "
				     "(median)",
				     median(lat))
			       : why);
		int64_t ts = 0;
		int64_t a = mono_ns();
		s = t.wait_edge(300, ts);
		double ms = ms_since(a);
		expect("timeout", s.code() == Error::Timeout && ms >= 290 && ms < 1500,
		       fmt("%s after %.0f ms for a 300 ms wait (the last falling edges are not rising ones)",
			   s ? "an edge" : error_name(s.code()), ms));

		// gpio-sim raises its interrupt through an irq_work: edges closer
		// together than the guest takes to run it merge, so space them.
		for (int i = 0; i < 3; i++) {
			sim_pull(spare, true);
			std::this_thread::sleep_for(std::chrono::milliseconds(10));
			sim_pull(spare, false);
			std::this_thread::sleep_for(std::chrono::milliseconds(10));
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(50));
		s = t.flush();
		unsigned fl = t.flushed();
		Status w = t.wait_edge(200, ts);
		expect("flush", s && fl >= 3 && w.code() == Error::Timeout,
		       fmt("flush() discarded %u events of 3 pulses; the next wait: %s", fl,
			   w ? "an old edge" : error_name(w.code())));

		// Strobe: the output goes high for the pulse, then low.
		std::atomic<bool> run{true};
		std::atomic<int> highs{0}, samples{0};
		std::thread poll([&] {
			while (run) {
				if (trim_value(read_file(sim_attr(strobe_line, "value"))) == "1")
					highs++;
				samples++;
				std::this_thread::sleep_for(std::chrono::microseconds(500));
			}
		});
		std::this_thread::sleep_for(std::chrono::milliseconds(20));
		a = mono_ns();
		s = t.strobe(100000);
		ms = ms_since(a);
		std::this_thread::sleep_for(std::chrono::milliseconds(20));
		run = false;
		poll.join();
		std::string after = trim_value(read_file(sim_attr(strobe_line, "value")));
		expect("strobe", s && highs > 0 && after == "0" && ms >= 99,
		       fmt("strobe(100 ms) took %.0f ms; the line read high in %d of %d samples, then %s", ms,
			   highs.load(), samples.load(), after.c_str()));
	}

	// Active-low: a physical falling edge is a logical rising one.
	{
		GpiodTrigger t;
		TriggerConfig lo = tc;
		lo.strobe_line = -1;
		lo.active_low = true;
		lo.chip = chip; // by name this time
		sim_pull(spare, false);
		if (check("open.active_low", t.open(lo), "by name '" + chip + "', active low")) {
			sim_pull(spare, true); // logical falling: not waited for
			std::this_thread::sleep_for(std::chrono::milliseconds(20));
			int64_t a = mono_ns();
			sim_pull(spare, false);
			int64_t b = mono_ns(), ts = 0;
			s = t.wait_edge(1000, ts);
			expect("active_low", s && ts >= a && ts <= b,
			       s ? fmt("the falling pull was reported (%s its write)", ts >= a && ts <= b ? "inside" : "outside")
				 : s.message());
		}
	}

	// The projector's trigger outputs: the emulator pulses TRIG_OUT_1 once per
	// pattern and TRIG_OUT_2 once per pass through the LUT after "start".
	Emulator emu;
	Dlpc350 p(quick_options());
	if (!p.open()) {
		fail("projector_stream", "cannot open the projector");
		return;
	}
	for (int which = 0; which < 2; which++) {
		const int line = which == 0 ? env_int("EMUHEAD_TRIG1_LINE", 0) : env_int("EMUHEAD_TRIG2_LINE", 1);
		const std::string nm = which == 0 ? "trig_out1" : "trig_out2";
		GpiodTrigger t;
		TriggerConfig pc;
		pc.chip = label;
		pc.input_line = line;
		pc.edge = Edge::Rising;
		if (!check(nm + ".open", t.open(pc), fmt("line %d", line)))
			continue;
		ProjectorSetup setup;
		size_t m = emu.mark();
		s = p.configure(setup);
		if (!check(nm + ".configure", s, "projector configured and started"))
			continue;
		(void)t.flush();
		const int want = which == 0 ? 45 : 20;
		std::vector<int64_t> ts;
		for (int i = 0; i < want; i++) {
			int64_t x = 0;
			s = t.wait_edge(500, x);
			if (!s)
				break;
			ts.push_back(x);
		}
		s = p.write(dlpc350::cmd::StartStop, {0});
		// Every edge must be one the emulator made: inside one of its writes.
		std::vector<std::pair<int64_t, int64_t>> made;
		for (const std::string &l : emu.lines(m, "TRIG1")) {
			if (which == 1 && l.find(" TRIG2") == std::string::npos)
				continue;
			int64_t a = 0, b = 0;
			size_t pa = l.find("t0="), pb = l.find("t1=");
			if (pa != std::string::npos && pb != std::string::npos) {
				a = std::atoll(l.c_str() + pa + 3);
				b = std::atoll(l.c_str() + pb + 3);
				made.emplace_back(a, b);
			}
		}
		// Each edge is matched to the emulator's write that made it. Edges
		// may be lost in between: gpio-sim's interrupt simulator drops an
		// edge that comes while the line's IRQ is still masked for the
		// previous event's oneshot thread, which under TCG can take longer
		// than the 5.6 ms TRIG_OUT_1 period (a real GPIO controller latches
		// it). So a few lost edges are allowed and counted.
		size_t matched = 0, gaps = 0;
		long prev = -1;
		for (int64_t x : ts)
			for (size_t k = 0; k < made.size(); k++)
				if (x >= made[k].first && x <= made[k].second + (which == 1 ? 2000000 : 0)) {
					matched++;
					gaps += prev >= 0 && long(k) != prev + 1;
					prev = long(k);
					break;
				}
		std::vector<double> iv;
		for (size_t i = 1; i < ts.size(); i++)
			iv.push_back(double(ts[i] - ts[i - 1]) / 1e3);
		// TRIG_OUT_1: once per pattern (three 8-bit patterns per 16667 us
		// input frame); TRIG_OUT_2: once per frame. The emulator's pacing
		// under TCG lags by milliseconds, so the period bound is loose: the
		// exact part is that the backend saw every edge, with its time.
		const double period_us = which == 0 ? setup.frame_period_us / 3.0 : setup.frame_period_us;
		const double med = median(iv);
		const size_t max_gaps = which == 0 ? size_t(want / 3) : 2;
		expect(nm + ".stream", int(ts.size()) == want && matched == ts.size() && gaps <= max_gaps &&
					       med > 0.7 * period_us && med < 3 * period_us,
		       fmt("%zu edges, %zu matched to the emulator's writes (%zu lost between them, at most %zu allowed), "
			   "median interval %.0f us (programmed %.0f us)",
			   ts.size(), matched, gaps, max_gaps, med, period_us));
		int64_t x = 0;
		(void)t.flush();
		Status w = t.wait_edge(300, x);
		expect(nm + ".stopped", s && w.code() == Error::Timeout,
		       fmt("after pattern stop: %s", w ? "edges still come" : error_name(w.code())));
	}
}

// ---- display: the DRM backend on vkms ------------------------------------

void display_checks()
{
	std::vector<DisplayInfo> all;
	Status s = DrmDisplay::list(all);
	std::string names;
	for (const DisplayInfo &d : all)
		names += (names.empty() ? "" : ", ") + d.name + (d.connected ? "" : " (disconnected)") +
			 (d.problem.empty() ? "" : " (" + d.problem + ")");
	if (check("list", s, names))
		expect("list.connected", std::any_of(all.begin(), all.end(), [](const DisplayInfo &d) {
			       return d.connected && !d.modes.empty();
		       }), names);

	DrmDisplay d;
	s = d.open(DrmConfig{});
	if (!check("open", s, d.name() + fmt(" %ux%u", d.width(), d.height()) +
				      (d.mode_note().empty() ? "" : " (" + d.mode_note() + ")")))
		return;
	// The card the backend picked is vkms.
	std::string drv, card = d.name().substr(0, d.name().find(' '));
	int fd = ::open(card.c_str(), O_RDWR | O_CLOEXEC);
	if (fd >= 0) {
		if (drmVersionPtr v = drmGetVersion(fd)) {
			drv = v->name;
			drmFreeVersion(v);
		}
		::close(fd);
	}
	expect("open.vkms", drv == "vkms", "driver of " + d.name() + ": " + (drv.empty() ? "?" : drv));

	// 30 flips of alternating images: flip timestamps on CLOCK_MONOTONIC,
	// spaced by whole vblank periods, the vblank sequence counting on.
	RgbImage a = stripes(d.width(), d.height(), 0), b = stripes(d.width(), d.height(), 8);
	int ok = 0;
	bool clock = true, mono = true;
	std::vector<double> iv;
	int64_t last = 0;
	uint32_t seq0 = 0, seqn = 0;
	std::string why;
	for (int i = 0; i < 30; i++) {
		int64_t before = mono_ns(), shown = 0;
		s = d.show(i % 2 ? b : a, 1000, shown);
		int64_t after = mono_ns();
		if (!s) {
			why = fmt("show %d: %s: %s", i, error_name(s.code()), s.message().c_str());
			break;
		}
		ok++;
		if (shown < before - 1000000 || shown > after) {
			clock = false;
			why = fmt("show %d: flip time %" PRId64 " outside [%" PRId64 ", %" PRId64 "]", i, shown, before, after);
		}
		if (i > 0) {
			if (shown <= last)
				mono = false;
			iv.push_back(double(shown - last) / 1e6);
		} else {
			seq0 = d.last_sequence();
		}
		seqn = d.last_sequence();
		last = shown;
	}
	if (expect("show", ok == 30, fmt("%d of 30 page flips%s", ok, ok == 30 ? "" : (": " + why).c_str()))) {
		expect("show.clock", clock && mono, clock && mono ? "flip times rise, each inside its show() call" : why);
		// vkms runs a 60 Hz vblank timer: intervals are whole periods.
		const double period = median(iv) > 0 ? 1000.0 / 60 : 0;
		int whole = 0;
		for (double x : iv) {
			double k = std::round(x / period);
			whole += k >= 1 && std::fabs(x - k * period) < 1.5;
		}
		expect("show.vblank", whole >= int(iv.size() * 8 / 10),
		       fmt("%d of %zu intervals whole 16.67 ms periods; median %.2f ms; vblank sequence %u -> %u, %u "
			   "skipped before the last",
			   whole, iv.size(), median(iv), seq0, seqn, d.skipped()));
		expect("show.sequence", seqn > seq0 && seqn - seq0 >= 29, fmt("vblank sequence %u -> %u", seq0, seqn));
	}
	RgbImage big = stripes(d.width() + 16, d.height(), 0);
	int64_t shown = 0;
	s = d.show(big, 1000, shown);
	expect("show.too_big", s.code() == Error::BadInput,
	       s ? "an image wider than the mode was shown" : std::string(error_name(s.code())) + ": " + s.message());
	d.close();
	s = d.open(DrmConfig{});
	if (s)
		s = d.show(a, 1000, shown);
	check("reopen", s, "close() restores the CRTC; open() and show() again");
	d.close();
}

// ---- session: a scan on the emulated head --------------------------------

struct EmulatedHead {
	Head head;
	DrmDisplay *display = nullptr;
	Dlpc350 *projector = nullptr;
};

Status make_head(EmulatedHead &eh, bool with_trigger)
{
	auto cam = std::make_unique<LibcameraCamera>();
	auto disp = std::make_unique<DrmDisplay>();
	Status s = disp->open(DrmConfig{});
	if (!s)
		return s;
	eh.display = disp.get();
	auto proj = std::make_unique<Dlpc350>(quick_options());
	eh.projector = proj.get();
	eh.head.camera = std::move(cam);
	eh.head.display = std::move(disp);
	eh.head.projector = std::move(proj);
	eh.head.camera_config.width = 640;
	eh.head.camera_config.height = 480;
	eh.head.camera_config.format = PixelFormat::BGR888;
	if (with_trigger) {
		eh.head.trigger = std::make_unique<GpiodTrigger>();
		// TRIG_OUT_2 marks the start of each input frame's pattern sequence
		// (TRIG_OUT_1 fires once per 8-bit pattern, three times a frame).
		eh.head.trigger_config.chip = env("EMUHEAD_GPIO_LABEL");
		eh.head.trigger_config.input_line = env_int("EMUHEAD_TRIG2_LINE", 1);
		eh.head.trigger_config.edge = Edge::Rising;
	}
	eh.head.settle_frames = 0;
	return Status::ok();
}

void session_checks()
{
	Emulator emu;
	auto ehp = std::make_unique<EmulatedHead>();
	EmulatedHead &eh = *ehp;
	Status s = make_head(eh, true);
	if (!check("head", s, "vimc camera, vkms display, DLPC350 emulator, gpio-sim TRIG_OUT_2 line"))
		return;
	ScanOptions opt;
	opt.trigger_timeout_ms = 1000;
	opt.capture_timeout_ms = 5000;
	const uint32_t pw = eh.display->width(), ph = eh.display->height();

	// The real pattern at the display's size, and the real decoder.
	fringe_pattern_config pc{};
	pc.width = pw;
	pc.height = ph;
	auto pat = std::make_unique<fringe_pattern>();
	int r = fringe_pattern_init(pat.get(), &pc);
	s = r < 0 ? Status(Error::Internal, fringe_strerror(r)) : render_pattern(*pat, nullptr, opt.pattern);
	if (!check("pattern", s, fmt("%ux%u, %u fringes", pw, ph, pat->count)))
		return;
	Decoder dec;
	fringe_decode_config dc{};
	dc.pattern = pat.get();
	dc.mode = FRINGE_MODE_COLOUR;
	dc.width = 636; // what vimc gives for 640x480 (checked below)
	dc.height = 480;
	dc.period_q16 = 16u << 16;
	bool have_dec = check("decoder", dec.init(dc), "libfringe decoder for 636x480");
	DecodeFn decode = have_dec ? decode_with(dec) : DecodeFn();

	// One scan: open (configure the projector, open the trigger, start the
	// camera), show, wait for the trigger edge, capture a fresh frame, decode.
	ScanResult res;
	ScanStats st;
	size_t m = emu.mark();
	int64_t t0 = mono_ns();
	s = run_scan(eh.head, opt, decode, res, &st);
	double ms = ms_since(t0);
	info(fmt("run_scan: %s in %.0f ms; shown %" PRId64 " on %" PRId64 " frame %" PRId64 " (by trigger %d, %u early "
		 "edges, %u stale frames, %u dropped)",
		 s ? "ok" : s.message().c_str(), ms, st.shown_ns, st.on_ns, st.frame_ns, st.by_trigger, st.early_edges,
		 st.stale, st.dropped));
	bool sequenced = !res.frame.empty() && st.by_trigger && st.shown_ns > 0 && st.on_ns >= st.shown_ns &&
			 st.frame_ns >= st.on_ns && res.timestamp_ns == st.frame_ns;
	// The edge the session took is one the emulator made on TRIG_OUT_2.
	bool edge_real = false;
	for (const std::string &l : emu.lines(m, "TRIG1")) {
		size_t pa = l.find("t0="), pb = l.find("t1=");
		if (l.find(" TRIG2") == std::string::npos || pa == std::string::npos || pb == std::string::npos)
			continue;
		int64_t a = std::atoll(l.c_str() + pa + 3), b = std::atoll(l.c_str() + pb + 3);
		edge_real |= st.on_ns >= a && st.on_ns <= b + 2000000;
	}
	const long px = long(res.frame.cols) * res.frame.rows;
	const bool no_fringes = s.code() == Error::NoFringes || (s && res.decode.valid * 100 < px);
	expect("scan", no_fringes && !res.frame.empty(),
	       s.code() == Error::NoFringes ? "vimc's colour bars: no fringes, reported as such: " + s.message()
	       : s ? fmt("decode ran: %ld of %ld pixels valid on vimc's colour bars (the session returns ok; "
			 "nothing maps 0 valid pixels to NoFringes)",
			 res.decode.valid, px)
		   : std::string(error_name(s.code())) + ": " + s.message());
	expect("scan.sequence", sequenced,
	       fmt("flip %.1f ms -> trigger edge -> frame +%.1f ms after the edge; frame %dx%d",
		   double(st.on_ns - st.shown_ns) / 1e6, double(st.frame_ns - st.on_ns) / 1e6, res.frame.cols,
		   res.frame.rows));
	expect("scan.edge", edge_real, "the edge the session waited for is one the emulator wrote on TRIG_OUT_2");
	// The projector edge comes at least half a frame after the flip (the
	// DLPC350's one-frame latency model).
	expect("scan.latency", st.on_ns - st.shown_ns >= 16667000 / 2,
	       fmt("pattern taken as on %.1f ms after the flip", double(st.on_ns - st.shown_ns) / 1e6));

	// One head at a time holds the devices (DRM master, the USB interface).
	ehp.reset();

	// Continuous: three frames, each newer than the last, on one show.
	auto eh2p = std::make_unique<EmulatedHead>();
	EmulatedHead &eh2 = *eh2p;
	s = make_head(eh2, true);
	std::vector<int64_t> ts;
	if (s) {
		ScanOptions so = opt;
		so.count = 3;
		s = run_stream(eh2.head, so, DecodeFn(), [&](const ScanResult &rr, const ScanStats &) {
			ts.push_back(rr.timestamp_ns);
			return Status::ok();
		});
	}
	expect("stream", s && ts.size() == 3 && ts[1] > ts[0] && ts[2] > ts[1],
	       s ? fmt("%zu frames, timestamps rising", ts.size()) : std::string(error_name(s.code())) + ": " + s.message());

	eh2p.reset();

	// No trigger edge: the projector's sequence is stopped after open().
	auto eh3p = std::make_unique<EmulatedHead>();
	EmulatedHead &eh3 = *eh3p;
	s = make_head(eh3, true);
	if (s) {
		ScanSession ss(eh3.head, opt);
		s = ss.open();
		if (s)
			s = eh3.projector->write(dlpc350::cmd::StartStop, {0});
		if (s) {
			t0 = mono_ns();
			s = ss.show();
			ms = ms_since(t0);
			expect("no_edge", s.code() == Error::Timeout,
			       fmt("%s after %.0f ms: %s", s ? "shown" : error_name(s.code()), ms, s.message().c_str()));
		} else {
			fail("no_edge", s.message());
		}
		ss.close();
	} else {
		fail("no_edge", "head: " + s.message());
	}

	eh3p.reset();

	// The projector does not answer: open() fails with a timeout.
	auto eh4p = std::make_unique<EmulatedHead>();
	EmulatedHead &eh4 = *eh4p;
	s = make_head(eh4, true);
	if (s && emu.control("silent")) {
		ScanSession ss(eh4.head, opt);
		t0 = mono_ns();
		s = ss.open();
		ms = ms_since(t0);
		emu.control("answer");
		expect("projector_silent", s.code() == Error::Timeout,
		       fmt("open() %s after %.0f ms: %s", s ? "succeeded" : error_name(s.code()), ms, s.message().c_str()));
	} else {
		fail("projector_silent", s ? "the emulator did not take the control command" : "head: " + s.message());
	}

	eh4p.reset();

	// Sync on the display alone (no trigger line): the session falls back
	// to flip + latency.
	{
		EmulatedHead eh5;
		s = make_head(eh5, false);
		if (s) {
			ScanResult r5;
			ScanStats s5;
			s = run_scan(eh5.head, opt, DecodeFn(), r5, &s5);
			expect("no_trigger", s && !s5.by_trigger && s5.on_ns - s5.shown_ns == 16667000 && s5.frame_ns >= s5.on_ns,
			       s ? fmt("pattern on at flip + %.3f ms, frame %.1f ms after", double(s5.on_ns - s5.shown_ns) / 1e6,
				       double(s5.frame_ns - s5.on_ns) / 1e6)
				 : s.message());
		} else {
			fail("no_trigger", "head: " + s.message());
		}
	}

	// The Raspberry Pi board, from a board file naming the emulated devices:
	// the same make_head a real head uses, then one scan.
	const std::string conf = "camera.id = 0\ncamera.width = 640\ncamera.height = 480\ncamera.format = BGR888\n"
				 "camera.exposure_us = 0\ncamera.gain = 0\n"
				 "display.connector = Virtual-1\ndisplay.width = 0\ndisplay.height = 0\n"
				 "projector.enabled = yes\nprojector.frame_period_us = 16667\n"
				 "gpio.enabled = yes\ngpio.chip = " + env("EMUHEAD_GPIO_LABEL") +
				 "\ngpio.trigger_line = " + std::to_string(env_int("EMUHEAD_TRIG2_LINE", 1)) +
				 "\ngpio.strobe_line = " + std::to_string(env_int("EMUHEAD_STROBE_LINE", 2)) +
				 "\ngpio.edge = rising\nsession.settle_frames = 1\n";
	rpi::BoardConfig bc;
	s = rpi::parse_config(conf, "emulated-head.conf", bc);
	Head board;
	if (s)
		s = rpi::make_head(bc, board);
	if (check("board", s, "platform/rpi make_head from a board file naming the emulated devices")) {
		ScanResult rb;
		ScanStats sb;
		s = run_scan(board, opt, DecodeFn(), rb, &sb);
		expect("board.scan", s && sb.by_trigger && sb.settled == 1 && sb.frame_ns > sb.on_ns && !rb.frame.empty(),
		       s ? fmt("by trigger %d, %u frame settled, frame %.1f ms after the edge, %dx%d from %s",
			       sb.by_trigger, sb.settled, double(sb.frame_ns - sb.on_ns) / 1e6, rb.frame.cols, rb.frame.rows,
			       rb.source.c_str())
			 : std::string(error_name(s.code())) + ": " + s.message());
	}
}

// ---- main ---------------------------------------------------------------

const std::map<std::string, std::function<void()>> groups = {
	{"camera", camera_checks},
	{"gpio", gpio_checks},
	{"projector", projector_checks},
	{"display", display_checks},
	{"session", session_checks},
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
