// The simulated scanner head: Camera, PatternDisplay, Trigger and
// ProjectorControl on one shared world, so the host's session code runs on a
// machine with no hardware.
//
// Timing model (all times CLOCK_MONOTONIC):
// - SimDisplay::show waits for the next display refresh (display_period_ms
//   after the head was made, in whole periods), then the pattern is on;
//   shown_ns is that refresh. The projector's trigger edge fires then.
// - The camera free-runs from start(): frame k exposes from t0 + k T for the
//   exposure time and is delivered readout_ms after. capture() returns the
//   first frame whose exposure starts at or after the call, so a pattern that
//   show() reported on is in it (settle_frames = 0). It is rendered with the
//   pattern that is on at the middle of its exposure (black before any show
//   or while the projector is in standby). The time the render itself takes
//   is not simulated: frames that would have started meanwhile are skipped,
//   as a real camera drops frames nobody collects.
// - Noise and every fault decision are drawn from the seed by counters (the
//   n-th capture call, the n-th show, the n-th projector call), so a run is
//   reproducible whatever the machine's speed.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "devices/head.hpp"
#include "platform/sim/render.hpp"
#include "platform/sim/scene.hpp"

namespace fringe::sim {

struct SimOptions {
	uint64_t seed = 1;
	std::optional<FaultConfig> faults; // replaces the scene's "faults" map when set
	double frame_period_ms = 33.333;   // camera frame period if CameraConfig.frame_duration_us is 0
	double display_period_ms = 16.667; // display refresh
	double readout_ms = 5.0;           // end of exposure to delivery
	unsigned threads = 0;              // render threads; 0 = the scene's render.threads (0 = every core)
};

class World;

// Fills out with the simulated head of a scene: devices, default configs
// (the camera's size, BGR888, the scene's nominal exposure; trigger on the
// simulated chip "sim", line 0), settle_frames = 0 and the camera geometry.
Status make_head(const std::string &scene_path, const SimOptions &opt, Head &out);
Status make_head(const Scene &scene, const SimOptions &opt, Head &out);

} // namespace fringe::sim
