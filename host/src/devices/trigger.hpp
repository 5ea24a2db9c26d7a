// Trigger: the projector's trigger output on a GPIO line (libgpiod, the simulator).
#pragma once

#include <cstdint>
#include <string>

#include "core/status.hpp"

namespace fringe {

enum class Edge { Rising, Falling, Both };

struct TriggerConfig {
	std::string chip;        // "gpiochip0", a path, or a label
	int input_line = -1;     // the DLPC350's TRIG_OUT_2 (one edge per input frame) -> this input; -1 = none
	int strobe_line = -1;    // optional output to the camera's trigger input; -1 = none
	Edge edge = Edge::Rising;
	bool active_low = false;
};

class Trigger {
public:
	virtual ~Trigger() = default;
	virtual Status open(const TriggerConfig &cfg) = 0;
	// Discards edges that arrived before now (so a wait sees only new ones).
	virtual Status flush() = 0;
	// Waits up to timeout_ms for an edge; ts_ns gets its kernel timestamp
	// (CLOCK_MONOTONIC). Error::Timeout when none comes.
	virtual Status wait_edge(int timeout_ms, int64_t &ts_ns) = 0;
	// Pulses the strobe line (if configured) for pulse_us.
	virtual Status strobe(int pulse_us) = 0;
	virtual std::string name() const = 0;
};

} // namespace fringe
