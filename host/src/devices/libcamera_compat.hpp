// The one place that knows libcamera versions differ (docs/hardware.md §2.3).
// Debian bookworm ships 0.0.3; Raspberry Pi OS ships 0.5-0.7. Everything
// else the camera uses compiles unchanged across them.
#pragma once

#include <cstdint>

#include <libcamera/camera.h>
#include <libcamera/control_ids.h>
#include <libcamera/controls.h>
#include <libcamera/version.h>

#define FRINGE_LC_VER (LIBCAMERA_VERSION_MAJOR * 10000 + LIBCAMERA_VERSION_MINOR * 100 + LIBCAMERA_VERSION_PATCH)

namespace fringe::lc {

// 0.2.0 replaced CameraConfiguration::transform by ::orientation.
inline void set_identity_orientation(libcamera::CameraConfiguration &c)
{
#if FRINGE_LC_VER >= 200
	c.orientation = libcamera::Orientation::Rotate0;
#else
	c.transform = libcamera::Transform::Identity;
#endif
}

// Whether the camera offers manual exposure (and how it is switched).
inline bool has_manual_exposure(const libcamera::ControlInfoMap &ci)
{
#if FRINGE_LC_VER >= 500
	return ci.find(&libcamera::controls::ExposureTime) != ci.end() &&
	       ci.find(&libcamera::controls::ExposureTimeMode) != ci.end();
#else
	return ci.find(&libcamera::controls::ExposureTime) != ci.end() &&
	       ci.find(&libcamera::controls::AeEnable) != ci.end();
#endif
}

// 0.5.0 added ExposureTimeMode/AnalogueGainMode; AeEnable became input-only.
inline void set_manual_exposure(libcamera::ControlList &l, int32_t us)
{
#if FRINGE_LC_VER >= 500
	l.set(libcamera::controls::ExposureTimeMode, libcamera::controls::ExposureTimeModeManual);
#else
	l.set(libcamera::controls::AeEnable, false);
#endif
	l.set(libcamera::controls::ExposureTime, us);
}

inline void set_manual_gain(libcamera::ControlList &l, float gain)
{
#if FRINGE_LC_VER >= 500
	l.set(libcamera::controls::AnalogueGainMode, libcamera::controls::AnalogueGainModeManual);
#else
	l.set(libcamera::controls::AeEnable, false);
#endif
	l.set(libcamera::controls::AnalogueGain, gain);
}

} // namespace fringe::lc
