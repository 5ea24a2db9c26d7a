#include "devices/gpiod_trigger.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace fringe {

GpiodTrigger::GpiodTrigger(std::unique_ptr<GpioLines> lines) : lines_(std::move(lines))
{
	if (!lines_)
		lines_ = make_gpiod_lines();
}

std::string GpiodTrigger::name() const
{
	return lines_ ? lines_->name() : "gpio";
}

Status GpiodTrigger::open(const TriggerConfig &cfg)
{
	open_ = false;
	if (cfg.chip.empty())
		return {Error::Usage, "trigger: no GPIO chip configured"};
	if (cfg.input_line < 0 && cfg.strobe_line < 0)
		return {Error::Usage, "trigger: neither an input nor a strobe line is configured"};
	if (cfg.input_line >= 0 && cfg.input_line == cfg.strobe_line)
		return {Error::Usage, "trigger: the input and strobe lines are the same line"};
	Status s = lines_->open(cfg, "fringe");
	if (!s)
		return s;
	cfg_ = cfg;
	open_ = true;
	return Status::ok();
}

Status GpiodTrigger::flush()
{
	flushed_ = 0;
	if (!open_ || cfg_.input_line < 0)
		return Status::ok();
	// Bounded: a line toggling faster than we read must not keep us here.
	for (int i = 0; i < 4096; i++) {
		int r = lines_->wait(0);
		if (r == 0)
			return Status::ok();
		EdgeEvent e;
		if (r < 0 || lines_->read(e) < 0)
			return {Error::Device, std::string("trigger: cannot read GPIO events: ") + std::strerror(errno)};
		flushed_++;
	}
	return {Error::Device, "trigger: the trigger line does not stop toggling"};
}

Status GpiodTrigger::wait_edge(int timeout_ms, int64_t &ts_ns)
{
	if (!open_)
		return {Error::Device, "trigger: not open"};
	if (cfg_.input_line < 0)
		return {Error::Usage, "trigger: no input line configured"};
	auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
	for (;;) {
		int64_t left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline -
										     std::chrono::steady_clock::now())
				       .count();
		if (left < 0)
			left = 0;
		int r = lines_->wait(left);
		if (r < 0)
			return {Error::Device, std::string("trigger: waiting for an edge: ") + std::strerror(errno)};
		if (r == 0)
			return {Error::Timeout, "trigger: no edge on " + cfg_.chip + " line " + std::to_string(cfg_.input_line) +
							" within " + std::to_string(timeout_ms) +
							" ms (is the projector's TRIG_OUT wired to it and the sequence running?)"};
		EdgeEvent e;
		if (lines_->read(e) < 0)
			return {Error::Device, std::string("trigger: reading an edge: ") + std::strerror(errno)};
		// Only the configured edge counts (a backend may deliver both).
		if (cfg_.edge == Edge::Both || e.rising == (cfg_.edge == Edge::Rising)) {
			ts_ns = e.ts_ns;
			return Status::ok();
		}
		if (left == 0)
			return {Error::Timeout, "trigger: no matching edge within " + std::to_string(timeout_ms) + " ms"};
	}
}

Status GpiodTrigger::strobe(int pulse_us)
{
	if (!open_ || cfg_.strobe_line < 0)
		return Status::ok();
	if (lines_->set_strobe(true) < 0)
		return {Error::Device, std::string("trigger: cannot set the strobe line: ") + std::strerror(errno)};
	std::this_thread::sleep_for(std::chrono::microseconds(pulse_us > 0 ? pulse_us : 1));
	if (lines_->set_strobe(false) < 0)
		return {Error::Device, std::string("trigger: cannot clear the strobe line: ") + std::strerror(errno)};
	return Status::ok();
}

} // namespace fringe
