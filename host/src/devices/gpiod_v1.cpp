// libgpiod 1.x (v1 API) backend of GpioLines. Every v1 call is in this file;
// a v2 backend (libgpiod >= 2.0, no GPIOD_LINE_BULK_MAX_LINES) would be
// gpiod_v2.cpp providing the same three functions under #ifndef.
#include <gpiod.h>

#ifdef GPIOD_LINE_BULK_MAX_LINES

#include <cerrno>
#include <cstring>
#include <glob.h>
#include <unistd.h>

#include "devices/gpiod_trigger.hpp"

namespace fringe {

namespace {

class GpiodV1Lines : public GpioLines {
public:
	~GpiodV1Lines() override { release(); }

	Status open(const TriggerConfig &cfg, const std::string &consumer) override
	{
		release();
		chip_ = gpiod_chip_open_lookup(cfg.chip.c_str()); // name, path, label or number
		if (!chip_) {
			int e = errno;
			if (e == EACCES || e == EPERM)
				return {Error::Permission, "trigger: no permission on GPIO chip " + cfg.chip +
								   ": join group gpio (sudo usermod -aG gpio $USER) "
								   "and log in again"};
			return {Error::NotFound, "trigger: no GPIO chip '" + cfg.chip + "' (fringe devices lists them)"};
		}
		name_ = std::string(gpiod_chip_name(chip_)) + " (" + gpiod_chip_label(chip_) + ")";
		const unsigned n = gpiod_chip_num_lines(chip_);
		for (int l : {cfg.input_line, cfg.strobe_line})
			if (l >= 0 && unsigned(l) >= n) {
				std::string c = cfg.chip;
				release();
				return {Error::Usage, "trigger: " + c + " has " + std::to_string(n) + " lines, no line " +
							      std::to_string(l)};
			}
		const int flags = cfg.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
		if (cfg.input_line >= 0) {
			in_ = gpiod_chip_get_line(chip_, unsigned(cfg.input_line));
			int r = !in_ ? -1
				: cfg.edge == Edge::Rising
					? gpiod_line_request_rising_edge_events_flags(in_, consumer.c_str(), flags)
				: cfg.edge == Edge::Falling
					? gpiod_line_request_falling_edge_events_flags(in_, consumer.c_str(), flags)
					: gpiod_line_request_both_edges_events_flags(in_, consumer.c_str(), flags);
			if (r < 0) {
				Status s = busy("input", cfg.input_line, in_);
				in_ = nullptr;
				release();
				return s;
			}
		}
		if (cfg.strobe_line >= 0) {
			out_ = gpiod_chip_get_line(chip_, unsigned(cfg.strobe_line));
			if (!out_ || gpiod_line_request_output_flags(out_, consumer.c_str(), 0, 0) < 0) {
				Status s = busy("strobe", cfg.strobe_line, out_);
				out_ = nullptr;
				release();
				return s;
			}
		}
		return Status::ok();
	}

	int wait(int64_t timeout_ns) override
	{
		if (!in_) {
			errno = EINVAL;
			return -1;
		}
		timespec ts{static_cast<time_t>(timeout_ns / 1000000000), static_cast<long>(timeout_ns % 1000000000)};
		return gpiod_line_event_wait(in_, &ts);
	}

	int read(EdgeEvent &e) override
	{
		gpiod_line_event ev{};
		if (gpiod_line_event_read(in_, &ev) < 0)
			return -1;
		e.rising = ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE;
		e.ts_ns = int64_t(ev.ts.tv_sec) * 1000000000 + ev.ts.tv_nsec;
		return 0;
	}

	int set_strobe(bool on) override
	{
		if (!out_) {
			errno = EINVAL;
			return -1;
		}
		return gpiod_line_set_value(out_, on ? 1 : 0);
	}

	std::string name() const override { return name_.empty() ? "gpio" : name_; }

private:
	Status busy(const char *what, int line, gpiod_line *l)
	{
		int e = errno;
		std::string who;
		if (l && gpiod_line_is_used(l) && gpiod_line_consumer(l))
			who = std::string(" by ") + gpiod_line_consumer(l);
		if (e == EBUSY)
			return {Error::Device, std::string("trigger: ") + what + " line " + std::to_string(line) +
						       " is in use" + who};
		if (e == EACCES || e == EPERM)
			return {Error::Permission, std::string("trigger: no permission to request ") + what + " line " +
							   std::to_string(line) + ": join group gpio"};
		return {Error::Device, std::string("trigger: cannot request ") + what + " line " + std::to_string(line) +
					       ": " + std::strerror(e)};
	}

	void release()
	{
		if (in_)
			gpiod_line_release(in_);
		if (out_)
			gpiod_line_release(out_);
		in_ = out_ = nullptr;
		if (chip_)
			gpiod_chip_close(chip_);
		chip_ = nullptr;
	}

	gpiod_chip *chip_ = nullptr;
	gpiod_line *in_ = nullptr, *out_ = nullptr;
	std::string name_;
};

} // namespace

std::unique_ptr<GpioLines> make_gpiod_lines()
{
	return std::make_unique<GpiodV1Lines>();
}

std::string gpiod_version()
{
	return std::string(gpiod_version_string()) + " (v1 API)";
}

Status list_gpio_chips(std::vector<GpioChipInfo> &out)
{
	out.clear();
	glob_t g{};
	if (glob("/dev/gpiochip*", 0, nullptr, &g) == 0) {
		for (size_t i = 0; i < g.gl_pathc; i++) {
			GpioChipInfo c;
			std::string path = g.gl_pathv[i];
			c.name = path.substr(path.rfind('/') + 1);
			gpiod_chip *chip = gpiod_chip_open(path.c_str());
			if (!chip) {
				c.problem = errno == EACCES || errno == EPERM
						    ? "no permission on " + path + ": join group gpio (sudo usermod -aG gpio "
										   "$USER) and log in again"
						    : std::string("cannot open: ") + std::strerror(errno);
			} else {
				c.label = gpiod_chip_label(chip);
				c.lines = gpiod_chip_num_lines(chip);
				gpiod_chip_close(chip);
			}
			out.push_back(c);
		}
	}
	globfree(&g);
	return Status::ok();
}

} // namespace fringe

#endif // GPIOD_LINE_BULK_MAX_LINES
