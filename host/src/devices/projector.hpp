// ProjectorControl: configures the projector for a scan (a DLPC350 over USB, or none).
#pragma once

#include <cstdint>
#include <string>

#include "core/status.hpp"

namespace fringe {

struct ProjectorSetup {
	bool pattern_mode = true;          // DLPC350 pattern mode fed from the video port
	uint32_t frame_period_us = 16667;  // 60 Hz input
	bool trigger_active_high = true;
	int trigger_delay_code = 0xBB;     // TRIG_OUT_1 rising delay code (0xBB = 0 us)
	uint8_t led_current[3] = {100, 100, 100};
};

struct ProjectorInfo {
	std::string name;
	std::string firmware;
	uint8_t hw_status = 0, sys_status = 0, main_status = 0;
};

class ProjectorControl {
public:
	virtual ~ProjectorControl() = default;
	virtual Status open() = 0;
	virtual Status info(ProjectorInfo &out) = 0;
	virtual Status configure(const ProjectorSetup &setup) = 0;   // ready to show the streamed pattern
	virtual Status standby(bool on) = 0;
	virtual std::string name() const = 0;
};

} // namespace fringe
