// GpiodTrigger: the projector's trigger output on a GPIO input line (edge
// events with kernel timestamps) and an optional strobe output, through
// libgpiod. The libgpiod calls sit behind GpioLines: gpiod_v1.cpp implements
// it for libgpiod 1.x (Debian 12, Raspberry Pi OS bookworm); a v2 backend
// goes beside it in its own file.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "devices/trigger.hpp"

namespace fringe {

struct EdgeEvent {
	bool rising = true;
	int64_t ts_ns = 0; // CLOCK_MONOTONIC, taken in the kernel's interrupt handler
};

// The libgpiod seam: a requested input line (and strobe line).
class GpioLines {
public:
	virtual ~GpioLines() = default;
	// Requests cfg.input_line for cfg.edge events (if >= 0) and
	// cfg.strobe_line as an output at 0 (if >= 0), consumer name `consumer`.
	virtual Status open(const TriggerConfig &cfg, const std::string &consumer) = 0;
	// 1 = an event is ready, 0 = timed out, -1 = error (errno set).
	virtual int wait(int64_t timeout_ns) = 0;
	// Reads one event: 0, or -1 on error.
	virtual int read(EdgeEvent &e) = 0;
	virtual int set_strobe(bool on) = 0;
	virtual std::string name() const = 0;
};

// The libgpiod backend this build has (v1 on Debian 12).
std::unique_ptr<GpioLines> make_gpiod_lines();
// "1.6.3 (v1 API)"
std::string gpiod_version();

struct GpioChipInfo {
	std::string name;    // "gpiochip0"
	std::string label;   // "pinctrl-bcm2711"
	unsigned lines = 0;
	std::string problem; // empty if usable
};
Status list_gpio_chips(std::vector<GpioChipInfo> &out);

class GpiodTrigger : public Trigger {
public:
	// lines: the backend (make_gpiod_lines() when null).
	explicit GpiodTrigger(std::unique_ptr<GpioLines> lines = nullptr);
	Status open(const TriggerConfig &cfg) override;
	Status flush() override;
	Status wait_edge(int timeout_ms, int64_t &ts_ns) override;
	Status strobe(int pulse_us) override;
	std::string name() const override;
	unsigned flushed() const { return flushed_; } // events discarded by the last flush()

private:
	std::unique_ptr<GpioLines> lines_;
	TriggerConfig cfg_;
	bool open_ = false;
	unsigned flushed_ = 0;
};

} // namespace fringe
