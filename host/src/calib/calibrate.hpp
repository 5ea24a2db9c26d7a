// The guided calibration (docs/method.md §5): reference plane, optional
// compensation, optional board views for the projector, targets of known
// height, model fit, one calibration.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calib/calibration.hpp"
#include "calib/camera_calib.hpp"
#include "calib/compensate.hpp"
#include "calib/procedure.hpp"

namespace fringe::calib {

struct CalibrateStep {
	Target target;   // what to place (for the reference: name only, height 0)
	Capture capture; // how to photograph it
};

// A view of the chessboard held under the projector, for the projector's
// calibration (projector_calib.hpp): photographed lit white (the corners)
// and under the pattern (their phase).
struct ProjectorStep {
	std::string name;
	Capture capture;
};

struct CalibrateOptions {
	ModelType model = ModelType::None; // None: per-pixel with >= 2 planes, else geometric
	bool compensate = false;           // run the compensation loop on the reference first
	CompensateOptions comp;
	std::vector<uint8_t> profile;      // a profile made earlier (fringe compensate), empty = ideal
	std::vector<int16_t> phase_corr;
	CaptureLimits limits;
	double compact_max_percent = 0.5;  // keep the reference compact below this model residual
	int attempts = 1;                  // captures tried per target before giving up (>1: interactive)
	double volume_mm[2] = {0, 0};      // the measurement volume (mm) if lo < hi, else from the targets
	// Recorded frames: the capture cannot change with the projected pattern,
	// so only the camera-side table can be fitted; it is fitted without
	// being asked when the reference plane's phase error is above
	// kAutoCorrPercent and no table was given.
	bool recorded = false;
	bool strict = false;               // a phase error above kAdvicePercent after all is an error
	// Board views for the projector's calibration (empty: none); with them
	// the geometric model is built from the fitted projector. Needs the
	// camera model.
	std::vector<ProjectorStep> projector_views;
	CameraCalibOptions board;          // the board and the corner checks
	ProjectorCalibOptions projector;
	// Asks the user to place a target; returns an error to abort.
	std::function<Status(const std::string &prompt)> prompt;
	std::function<void(const std::string &)> log;
	std::function<void(const IterationReport &)> on_iteration;
};

// Reference-plane phase error (MAPE, % of 2 pi) above which calibration from
// recorded frames fits the camera-side table itself, and above which it
// advises compensating the projector (and --strict refuses).
constexpr double kAutoCorrPercent = 0.5;
constexpr double kAdvicePercent = 0.3;

struct CalibrateReport {
	DecodeSetupReport setup;
	bool compensated = false;
	CompensateResult comp;
	PhaseError reference_error; // reference plane with the final pattern, vs its projective fit
	bool auto_corr = false;     // the camera-side table was fitted without being asked (recorded frames)
	double error_before_corr = 0; // then: the MAPE before it
	std::string advice;         // non-empty when the phase error is above kAdvicePercent
	CaptureCheck reference_check;
	std::vector<CaptureCheck> target_checks;
	FitReport fit;
	std::vector<ProjectorView> projector_views; // the corners used per view
};

Status calibrate(const fringe_pattern &pat, const CameraModel &camera, uint32_t cam_width, uint32_t cam_height,
		 const CalibrateStep &reference, const std::vector<CalibrateStep> &targets, const CalibrateOptions &opt,
		 Calibration &out, CalibrateReport &rep);

} // namespace fringe::calib
