// Phase-error compensation on the reference plane (docs/method.md §7): the
// thesis's modified Newton-Raphson pre-distortion of the projected profile,
//     I_0 = I_ideal,   I_(n+1) = I_n - lambda * dE / f'(I_n),   dE = R(Q(I_n)) - I_ideal,
// with Q = project, capture, decode (normalised intensity N per pixel) and R
// = back to projector coding positions. R uses the plane's smooth
// (projective) fit of the decoded absolute phase, not the raw decoded phase:
// the raw phase is arccos(1 - 2N) of the very N being binned, so binning by it
// would return the ideal profile whatever the distortion. f' is the slope of
// the measured transfer I -> N per colour (estimated each iteration from the
// pairs (I_n(x), R(x))); plain = true uses f' = 1 as the thesis does.
// Optionally followed by a camera-side correction table of the wrapped phase.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/calibration.hpp"
#include "calib/fit.hpp"
#include "calib/procedure.hpp"

namespace fringe::calib {

struct CompensateOptions {
	int max_iterations = 10;  // updates of the profile at most
	double damping = 1.0;     // lambda
	bool plain = false;       // thesis update (f' = 1)
	int patience = 2;         // stop after this many updates without a clear new best MAPE
	double min_gain = 0.03;   // "clear": at least this fraction below the previous best
	bool phase_corr = true;   // also fit the camera-side wrapped-phase table
	CaptureLimits limits;
};

struct IterationReport {
	int iteration = 0;    // 0 = the uncompensated pattern
	PhaseError error;
	double gain = 1;       // secant loop gain the next update was divided by (1 before it is measured)
};

struct CompensateResult {
	std::vector<IterationReport> iterations;
	int best = 0;                        // index into iterations
	std::vector<uint8_t> profile;        // the best iterate's RGB profile
	std::vector<double> profile_value;   // the same as normalised value I(x) in [0, 1]
	std::vector<int16_t> phase_corr;     // the correction table (empty if not wanted or not better)
	PhaseError with_corr;                // best profile + correction table
	std::string stop_reason;
	// Phase error (fringes, NaN where invalid) along the middle line, first and best iterate.
	std::vector<double> line_before, line_after;
};

// Runs the loop on the reference plane with cal's pattern and decode setup
// (period and hue centres measured; see measure_decode_setup). Stores nothing
// in cal; the caller copies result.profile / phase_corr in. on_iter is called
// after each iteration (for progress).
Status compensate(const Capture &capture, const Calibration &cal, const CompensateOptions &opt, CompensateResult &res,
		  const std::function<void(const IterationReport &)> &on_iter = {});

// The RGB profile of a normalised value profile I(x) for the pattern.
std::vector<uint8_t> profile_from_values(const fringe_pattern &pat, const std::vector<double> &I);
// The ideal normalised value profile, (1 - cos 2 pi t) / 2.
std::vector<double> ideal_values(const fringe_pattern &pat);

// Plot of the phase error along the middle line before and after (thesis
// figure 4.5), as a BGR image.
cv::Mat plot_phase_error(const CompensateResult &res, const std::string &title);

} // namespace fringe::calib

namespace fringe::calib {

// The compensated profile file (written by `fringe compensate`, read by
// `fringe calibrate --profile`): YAML with the pattern it belongs to (size,
// period, k, n, sequence), the RGB profile and the phase-correction table.
Status save_profile(const std::string &path, const fringe_pattern &pat, const std::vector<uint8_t> &profile,
		    const std::vector<int16_t> &phase_corr);
// Loads and checks it against the pattern in use (Error::Calibration on a
// mismatch or damage, Error::NotFound when missing).
Status load_profile(const std::string &path, const fringe_pattern &pat, std::vector<uint8_t> &profile,
		    std::vector<int16_t> &phase_corr);

} // namespace fringe::calib
