// Head: the devices of one scanner head, as a board hands them to the host.
// Only platform/ builds one (platform/sim, platform/rpi); the host uses it.
#pragma once

#include <memory>

#include "core/camera_model.hpp"
#include "devices/camera.hpp"
#include "devices/display.hpp"
#include "devices/projector.hpp"
#include "devices/trigger.hpp"

namespace fringe {

struct Head {
	std::unique_ptr<Camera> camera;
	std::unique_ptr<PatternDisplay> display;
	std::unique_ptr<ProjectorControl> projector; // may be null: no controllable projector
	std::unique_ptr<Trigger> trigger;            // may be null: sync on the display alone
	CameraConfig camera_config;
	TriggerConfig trigger_config;
	ProjectorSetup projector_setup;
	int settle_frames = 0;   // frames to discard after the pattern is on (exposure after it)
	CameraModel camera_model; // the camera's geometry if the board knows it (the simulator does;
				  // a real head loads it from a camera calibration); else invalid
};

} // namespace fringe
