// The guided calibration (docs/method.md §5): reference plane, optional
// compensation, targets of known height, model fit, one calibration.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calib/calibration.hpp"
#include "calib/compensate.hpp"
#include "calib/procedure.hpp"

namespace fringe::calib {

struct CalibrateStep {
	Target target;   // what to place (for the reference: name only, height 0)
	Capture capture; // how to photograph it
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
	// Asks the user to place a target; returns an error to abort.
	std::function<Status(const std::string &prompt)> prompt;
	std::function<void(const std::string &)> log;
	std::function<void(const IterationReport &)> on_iteration;
};

struct CalibrateReport {
	DecodeSetupReport setup;
	bool compensated = false;
	CompensateResult comp;
	PhaseError reference_error; // reference plane with the final pattern, vs its projective fit
	CaptureCheck reference_check;
	std::vector<CaptureCheck> target_checks;
	FitReport fit;
};

Status calibrate(const fringe_pattern &pat, const CameraModel &camera, uint32_t cam_width, uint32_t cam_height,
		 const CalibrateStep &reference, const std::vector<CalibrateStep> &targets, const CalibrateOptions &opt,
		 Calibration &out, CalibrateReport &rep);

} // namespace fringe::calib
