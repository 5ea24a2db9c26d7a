#include "platform/rpi/rpi_board.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "devices/dlpc350_protocol.hpp"
#include "devices/dlpc350_usb.hpp"
#include "devices/gpiod_trigger.hpp"
#include "devices/libcamera_camera.hpp"

namespace fringe::rpi {

namespace {

std::string trim(const std::string &s)
{
	size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
	return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

bool to_long(const std::string &v, long lo, long hi, long &out)
{
	if (v.empty())
		return false;
	char *end = nullptr;
	errno = 0;
	long x = std::strtol(v.c_str(), &end, 0); // 0x.. accepted for USB ids
	if (errno || *end || x < lo || x > hi)
		return false;
	out = x;
	return true;
}

bool to_double(const std::string &v, double lo, double hi, double &out)
{
	char *end = nullptr;
	errno = 0;
	double x = std::strtod(v.c_str(), &end);
	if (v.empty() || errno || *end || !(x >= lo && x <= hi))
		return false;
	out = x;
	return true;
}

bool to_bool(const std::string &v, bool &out)
{
	if (v == "yes" || v == "true" || v == "1" || v == "on")
		out = true;
	else if (v == "no" || v == "false" || v == "0" || v == "off")
		out = false;
	else
		return false;
	return true;
}

} // namespace

std::string default_config_path()
{
	const char *e = std::getenv("FRINGE_RPI_CONFIG");
	return e && *e ? e : "/etc/fringe/rpi.conf";
}

Status parse_config(const std::string &text, const std::string &origin, BoardConfig &c)
{
	c = BoardConfig{};
	c.trigger_config.chip = "gpiochip0";
	std::istringstream in(text);
	std::string line;
	for (int n = 1; std::getline(in, line); n++) {
		size_t hash = line.find('#');
		if (hash != std::string::npos)
			line.resize(hash);
		line = trim(line);
		if (line.empty())
			continue;
		const std::string where = origin + ":" + std::to_string(n) + ": ";
		size_t eq = line.find('=');
		if (eq == std::string::npos)
			return {Error::Usage, where + "expected key = value"};
		const std::string k = trim(line.substr(0, eq)), v = trim(line.substr(eq + 1));
		long l = 0;
		double d = 0;
		bool b = false, ok = true;
		auto bad = [&](const char *what) { return Status(Error::Usage, where + k + ": " + what); };
		if (k == "camera.id")
			c.camera.id = v;
		else if (k == "camera.width" && (ok = to_long(v, 0, 16384, l)))
			c.camera.width = uint32_t(l);
		else if (k == "camera.height" && (ok = to_long(v, 0, 16384, l)))
			c.camera.height = uint32_t(l);
		else if (k == "camera.format") {
			if (v == "BGR888")
				c.camera.format = PixelFormat::BGR888;
			else if (v == "RGB888")
				c.camera.format = PixelFormat::RGB888;
			else
				return bad("expected BGR888 or RGB888");
		} else if (k == "camera.exposure_us" && (ok = to_long(v, 0, 10000000, l)))
			c.camera.exposure_us = l;
		else if (k == "camera.gain" && (ok = to_double(v, 0, 64, d)))
			c.camera.analogue_gain = d;
		else if (k == "camera.frame_duration_us" && (ok = to_long(v, 0, 10000000, l)))
			c.camera.frame_duration_us = l;
		else if (k == "camera.buffers" && (ok = to_long(v, 2, 16, l)))
			c.camera.buffers = unsigned(l);
		else if (k == "display.card")
			c.display.card = v;
		else if (k == "display.connector")
			c.display.connector = v;
		else if (k == "display.width" && (ok = to_long(v, 0, 16384, l)))
			c.display.width = uint32_t(l);
		else if (k == "display.height" && (ok = to_long(v, 0, 16384, l)))
			c.display.height = uint32_t(l);
		else if (k == "display.refresh_hz" && (ok = to_long(v, 0, 480, l)))
			c.display.refresh_hz = uint32_t(l);
		else if (k == "projector.enabled" && (ok = to_bool(v, b)))
			c.projector = b;
		else if (k == "projector.usb_vid" && (ok = to_long(v, 0, 0xFFFF, l)))
			c.usb_vid = uint16_t(l);
		else if (k == "projector.usb_pid" && (ok = to_long(v, 0, 0xFFFF, l)))
			c.usb_pid = uint16_t(l);
		else if (k == "projector.pattern_mode" && (ok = to_bool(v, b)))
			c.projector_setup.pattern_mode = b;
		else if (k == "projector.frame_period_us" && (ok = to_long(v, 1000, 1000000, l)))
			c.projector_setup.frame_period_us = uint32_t(l);
		else if (k == "projector.trigger_active_high" && (ok = to_bool(v, b)))
			c.projector_setup.trigger_active_high = b;
		else if (k == "projector.trigger_delay_ns" && (ok = to_long(v, -20050, 2787, l)))
			c.projector_setup.trigger_delay_code = dlpc350::delay_code(int(l));
		else if (k == "projector.led_current") {
			std::istringstream cs(v);
			std::string part;
			int i = 0;
			while (std::getline(cs, part, ',') && i < 3) {
				if (!to_long(trim(part), 0, 255, l))
					return bad("expected three values 0..255, e.g. 100,100,100");
				c.projector_setup.led_current[i++] = uint8_t(l);
			}
			if (i != 3)
				return bad("expected three values 0..255, e.g. 100,100,100");
		} else if (k == "gpio.enabled" && (ok = to_bool(v, b)))
			c.trigger = b;
		else if (k == "gpio.chip")
			c.trigger_config.chip = v;
		else if (k == "gpio.trigger_line" && (ok = to_long(v, -1, 1023, l)))
			c.trigger_config.input_line = int(l);
		else if (k == "gpio.strobe_line" && (ok = to_long(v, -1, 1023, l)))
			c.trigger_config.strobe_line = int(l);
		else if (k == "gpio.edge") {
			if (v == "rising")
				c.trigger_config.edge = Edge::Rising;
			else if (v == "falling")
				c.trigger_config.edge = Edge::Falling;
			else if (v == "both")
				c.trigger_config.edge = Edge::Both;
			else
				return bad("expected rising, falling or both");
		} else if (k == "gpio.active_low" && (ok = to_bool(v, b)))
			c.trigger_config.active_low = b;
		else if (k == "session.settle_frames" && (ok = to_long(v, 0, 100, l)))
			c.settle_frames = int(l);
		else if (ok)
			return {Error::Usage, where + "unknown key '" + k + "'"};
		if (!ok)
			return bad(("bad value '" + v + "'").c_str());
	}
	if (c.trigger && c.trigger_config.input_line < 0 && c.trigger_config.strobe_line < 0)
		c.trigger = false; // no line given: sync on the display alone
	return Status::ok();
}

Status load_config(const std::string &path, BoardConfig &out)
{
	std::ifstream f(path);
	if (!f)
		return {errno == EACCES ? Error::Permission : Error::NotFound,
			"board: cannot read " + path + " (copy platform/rpi/fringe-rpi.conf there and edit it)"};
	std::stringstream ss;
	ss << f.rdbuf();
	return parse_config(ss.str(), path, out);
}

Status make_head(const BoardConfig &cfg, Head &out)
{
	out = Head{};
	auto display = std::make_unique<DrmDisplay>();
	Status s = display->open(cfg.display);
	if (!s)
		return s.context("board rpi");
	out.display = std::move(display);
	out.camera = std::make_unique<LibcameraCamera>();
	out.camera_config = cfg.camera;
	if (cfg.projector) {
		Dlpc350Options o;
		o.vid = cfg.usb_vid;
		o.pid = cfg.usb_pid;
		out.projector = std::make_unique<Dlpc350>(o);
	}
	out.projector_setup = cfg.projector_setup;
	if (cfg.trigger)
		out.trigger = std::make_unique<GpiodTrigger>();
	out.trigger_config = cfg.trigger_config;
	out.settle_frames = cfg.settle_frames;
	return Status::ok();
}

Status make_head(const std::string &config_path, Head &out)
{
	BoardConfig cfg;
	Status s = load_config(config_path.empty() ? default_config_path() : config_path, cfg);
	if (!s)
		return s;
	return make_head(cfg, out);
}

} // namespace fringe::rpi
