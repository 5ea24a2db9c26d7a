// Calibration procedures, written against a Capture callback so the same code
// runs on the simulated head, the real head or recorded frames.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/calibration.hpp"
#include "calib/fit.hpp"
#include "core/decoder.hpp"
#include "core/status.hpp"
#include "devices/display.hpp"
#include "devices/head.hpp"

namespace fringe::calib {

// Shows pattern and returns the camera frame (CV_8UC3, BGR) taken while it is on.
using Capture = std::function<Status(const RgbImage &pattern, cv::Mat &frame_bgr)>;

// A Capture on a board's Head: display.show(pattern), discard settle_frames,
// camera.capture (the camera must have been started). Every wait is bounded
// by timeout_ms.
Capture head_capture(Head &head, int timeout_ms = 2000);

// Acceptance test of one capture (saturation, contrast, coverage).
struct CaptureLimits {
	double max_saturated = 0.02;  // fraction of pixels with a channel at 255
	double min_bright = 40;       // DN: the brightest 1 % must reach this (else "black")
	double min_contrast = 24;     // DN: median modulation U - L of decoded pixels
	double min_coverage = 0.25;   // decoded pixels over all pixels
};
struct CaptureCheck {
	double saturated = 0;  // fraction
	double bright = 0;     // 99th percentile of max(R, G, B), DN
	double contrast = 0;   // median modulation, DN
	double coverage = 0;   // fraction of pixels decoded
};
// Checks the frame alone (black, saturated): Error::NoFringes with a message
// saying what is wrong and what to do.
Status check_frame(const cv::Mat &frame, const CaptureLimits &lim, CaptureCheck &out);
// Checks the decode of the frame (contrast, coverage).
Status check_decode(const DecodeResult &dec, const CaptureLimits &lim, CaptureCheck &out);

// Starts a calibration for a pattern and a camera: hue centres from the
// pattern's colours, no period yet.
void init_calibration(Calibration &cal, const fringe_pattern &pat, uint32_t cam_width, uint32_t cam_height,
		      const CameraModel &camera);

// Measures what the decoder needs from a frame of the bare reference plane:
// the camera-side period (fringe_estimate_period) and the hue centres of the
// k colours (circular mean of the hue of pixels whose decoded fringe colour
// is known, two rounds), and the channel mixing (fit_colour_mixing). Updates
// cal.period_q16, cal.hue_centre_turn16, cal.colour_mix. A plane too small or
// too sparse for the mixing is not an error: the colour stage stays off and
// rep.colour_mix_skipped says why.
struct DecodeSetupReport {
	double period_px = 0;
	fringe_period_info period_from{}; // what the period estimate rests on
	double hue_shift_deg[FRINGE_MAX_K] = {}; // measured centre minus the colour's nominal hue
	long hue_pixels[FRINGE_MAX_K] = {};
	std::string colour_mix_skipped; // why the channel mixing was not fitted (then the colour stage is off)
};
Status measure_decode_setup(const cv::Mat &frame, Calibration &cal, DecodeSetupReport &rep,
			    const CaptureLimits &lim = CaptureLimits());

// Decodes a frame with the calibration's decoder config; phase in fringes.
Status decode_frame(const Calibration &cal, const cv::Mat &frame, DecodeResult &dec, cv::Mat &phase,
		    bool stages = false);

// Stores the reference phase from a decoded reference-plane frame: the
// projective model is fitted; it is kept compact when its RMS residual is
// below compact_max_percent (% of one fringe), else the measured map is kept.
Status set_reference(Calibration &cal, const cv::Mat &phase, double compact_max_percent = 0.5);

// A calibration target: what to place, its known height, and whether it is
// a full plane (every decoded pixel is at height_mm) or an object on the
// reference plane (its pixels are those that moved).
struct Target {
	std::string name;
	double height_mm = 0;
	bool plane = true;
};

// Pixels of an object target that stand at its height: phase moved by more
// than half the typical shift of the moved pixels.
cv::Mat object_mask(const cv::Mat &phase, const cv::Mat &ref);

struct FitReport {
	ModelType model = ModelType::None;
	GeometricModel geometric;     // when fitted
	bool geometric_ok = false;
	std::string geometric_error;
	PerPixelReport per_pixel;     // when fitted
	bool per_pixel_ok = false;
	std::string per_pixel_error;
	long filled_from_geometric = 0; // per-pixel model: pixels without every plane, given the geometric a, b
	bool geometric_from_projector = false; // the geometric model is built from cal.projector, not fitted to heights
	// Both models fitted: RMS of geometric minus per-pixel height over the
	// plane targets' pixels, mm (NaN otherwise).
	double geometric_vs_per_pixel_mm = std::numeric_limits<double>::quiet_NaN();
};

// Fits the models from the targets' phase maps and stores `want` (None =
// per-pixel when there are >= 2 plane targets, else geometric) in cal
// (the geometric model from cal.projector when it is fitted, else fitted
// to the targets' heights)
// (a, b and the parameters) and the default measurement volume of the
// targets' heights (default_volume), then builds the height map.
Status fit_models(Calibration &cal, const std::vector<HeightTarget> &targets, ModelType want, FitReport &rep);

} // namespace fringe::calib
