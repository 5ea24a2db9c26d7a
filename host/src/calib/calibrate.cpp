#include "calib/calibrate.hpp"

#include <cstdio>

namespace fringe::calib {

namespace {

std::string fixed3(double x)
{
	char b[32];
	std::snprintf(b, sizeof b, "%.3f", x);
	return b;
}

// Captures with the calibration's pattern until the frame and its decode
// pass the checks (or attempts run out).
Status accepted_capture(const CalibrateStep &step, const Calibration &cal, const CalibrateOptions &opt,
			const std::string &prompt, bool prompt_first, cv::Mat &frame, DecodeResult &dec, cv::Mat &phase,
			CaptureCheck &chk)
{
	RgbImage img;
	Status s = render_pattern(cal.pattern, cal.profile, img);
	if (!s)
		return s;
	for (int attempt = 1;; attempt++) {
		// prompt_first false: the target is already in place (asked for before).
		if (opt.prompt && (prompt_first || attempt > 1) && !(s = opt.prompt(prompt)))
			return s;
		s = step.capture(img, frame);
		if (!s)
			return s.context(step.target.name);
		s = check_frame(frame, opt.limits, chk);
		if (s && frame.cols == int(cal.width) && frame.rows == int(cal.height) &&
		    (s = decode_frame(cal, frame, dec, phase)))
			s = check_decode(dec, opt.limits, chk);
		else if (s)
			s = {Error::BadInput, "capture is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
						      ", expected " + std::to_string(cal.width) + "x" + std::to_string(cal.height)};
		if (s)
			return s;
		if (attempt >= opt.attempts)
			return s.context(step.target.name);
		if (opt.log)
			opt.log(step.target.name + ": capture rejected: " + s.message() + "; try again");
	}
}

} // namespace

Status calibrate(const fringe_pattern &pat, const CameraModel &camera, uint32_t w, uint32_t h,
		 const CalibrateStep &reference, const std::vector<CalibrateStep> &targets, const CalibrateOptions &opt,
		 Calibration &cal, CalibrateReport &rep)
{
	rep = CalibrateReport();
	init_calibration(cal, pat, w, h, camera);
	cal.profile = opt.profile;
	cal.phase_corr = opt.phase_corr;
	auto log = [&](const std::string &m) {
		if (opt.log)
			opt.log(m);
	};
	// 1. The bare plane: period and hue centres.
	const std::string ref_prompt = "place the bare reference plane (flat, matt, filling the view): " +
				       reference.target.name;
	RgbImage img;
	cv::Mat frame;
	Status s = render_pattern(cal.pattern, cal.profile, img);
	if (!s)
		return s;
	if (opt.prompt && !(s = opt.prompt(ref_prompt)))
		return s;
	if (!(s = reference.capture(img, frame)))
		return s.context("reference plane");
	if (!(s = measure_decode_setup(frame, cal, rep.setup, opt.limits)))
		return s.context("reference plane");
	log("reference plane: camera period " + show(rep.setup.period_px) + " px (from " +
	    std::to_string(rep.setup.period_from.lines) + " of " + std::to_string(rep.setup.period_from.lines_seen) +
	    " lines, " + std::to_string(rep.setup.period_from.troughs) + " troughs)");
	// 2. Compensation on the same plane.
	if (opt.compensate) {
		s = compensate(reference.capture, cal, opt.comp, rep.comp, opt.on_iteration);
		if (!s)
			return s;
		rep.compensated = true;
		cal.profile = rep.comp.profile;
		cal.phase_corr = rep.comp.phase_corr;
		log("compensation: best iteration " + std::to_string(rep.comp.best) + ", " + rep.comp.stop_reason);
	}
	// 3. The reference phase with the final pattern.
	DecodeResult dec;
	cv::Mat phase;
	CalibrateStep ref_again = reference;
	if (!(s = accepted_capture(ref_again, cal, opt, ref_prompt, false, frame, dec, phase,
				   rep.reference_check)))
		return s.context("reference plane");
	if (!(s = set_reference(cal, phase, opt.compact_max_percent)))
		return s;
	PixelFrame pf(w, h, &cal.camera);
	rep.reference_error = phase_error(phase, pf, cal.reference.model);
	// 3b. Gamma the user forgot: recorded frames with a large phase error and
	// no table get the camera-side table fitted from the same frame.
	if (opt.recorded && !opt.compensate && cal.phase_corr.empty() &&
	    rep.reference_error.mape_percent > kAutoCorrPercent) {
		CompensateOptions co = opt.comp;
		co.max_iterations = 0; // the frame cannot change: the table only
		co.phase_corr = true;
		CompensateResult cr;
		if (!(s = compensate(reference.capture, cal, co, cr)))
			return s.context("camera-side correction table");
		if (!cr.phase_corr.empty()) {
			rep.auto_corr = true;
			rep.error_before_corr = rep.reference_error.mape_percent;
			cal.phase_corr = cr.phase_corr;
			if (!(s = accepted_capture(ref_again, cal, opt, ref_prompt, false, frame, dec, phase, rep.reference_check)) ||
			    !(s = set_reference(cal, phase, opt.compact_max_percent)))
				return s.context("reference plane");
			rep.reference_error = phase_error(phase, pf, cal.reference.model);
			log("reference plane: phase error " + fixed3(rep.error_before_corr) + " % of 2 pi is above " +
			    fixed3(kAutoCorrPercent) + " % (uncompensated projector gamma?): fitted the camera-side "
			    "correction table from the recorded frame, now " + fixed3(rep.reference_error.mape_percent) +
			    " %");
		}
	}
	cal.phase_error_percent = rep.reference_error.mape_percent;
	if (rep.reference_error.mape_percent > kAdvicePercent) {
		rep.advice = "the reference plane's phase error is " + fixed3(rep.reference_error.mape_percent) +
			     " % of 2 pi (above " + fixed3(kAdvicePercent) +
			     " %): heights will carry gamma ripple and fringe-order errors; compensate the projector on the "
			     "head (fringe compensate --board ... --out comp) and calibrate with --profile comp/profile.yaml";
		if (opt.strict)
			return {Error::Calibration, rep.advice};
		log("advice: " + rep.advice);
	}
	// 3c. The projector, from board views (white: corners; pattern: phase).
	if (!opt.projector_views.empty()) {
		if (!cal.camera.valid())
			return {Error::Calibration, "projector calibration: needs the camera model (fringe calibrate-camera, "
						    "then --camera FILE)"};
		RgbImage white;
		white.width = cal.pattern.width;
		white.height = cal.pattern.height;
		white.rgb.assign(size_t(white.width) * white.height * 3, 255);
		if (!(s = render_pattern(cal.pattern, cal.profile, img))) // the final profile
			return s;
		const double period = cal.pattern.period_q16 / 65536.0;
		const size_t nv = opt.projector_views.size();
		for (size_t i = 0; i < nv; i++) {
			const ProjectorStep &v = opt.projector_views[i];
			if (opt.prompt && !(s = opt.prompt("hold the board under the projector, tilted 20-40 deg in a new "
							   "direction and place (view " + std::to_string(i + 1) + " of " +
							   std::to_string(nv) + "): " + v.name)))
				return s;
			BoardView bv;
			cv::Mat lit;
			if (!(s = v.capture(white, lit)))
				return s.context(v.name);
			if (!(s = find_board(lit, v.name, opt.board, bv)))
				return s;
			if (!(s = v.capture(img, frame)))
				return s.context(v.name);
			if (frame.cols != int(cal.width) || frame.rows != int(cal.height))
				return {Error::Calibration, v.name + ": capture is " + std::to_string(frame.cols) + "x" +
								    std::to_string(frame.rows)};
			if (!(s = decode_frame(cal, frame, dec, phase)))
				return s.context(v.name);
			ProjectorView pv;
			if (!(s = projector_view(phase, cal.camera, bv, opt.board.board, period, opt.projector, pv)))
				return s;
			log("  " + v.name + ": " + std::to_string(pv.X.size()) + " corners with phase");
			rep.projector_views.push_back(pv);
		}
		const int axis = cal.pattern.orientation == FRINGE_HORIZONTAL ? 1 : 0;
		if (!(s = fit_projector(rep.projector_views, axis, cal.camera, opt.projector, cal.projector)))
			return s;
	}
	// 4. The targets.
	std::vector<HeightTarget> ht;
	cv::Mat ref = cal.reference_fringes();
	for (const CalibrateStep &t : targets) {
		std::string prompt = t.target.plane ? "place the plane at " : "place the object of height ";
		prompt += show(t.target.height_mm) + " mm: " + t.target.name;
		CaptureCheck chk;
		if (!(s = accepted_capture(t, cal, opt, prompt, true, frame, dec, phase, chk)))
			return s;
		rep.target_checks.push_back(chk);
		HeightTarget h_t;
		h_t.name = t.target.name;
		h_t.height_mm = t.target.height_mm;
		h_t.phase = phase;
		if (!t.target.plane) {
			h_t.mask = object_mask(phase, ref);
			if (cv::countNonZero(h_t.mask) < 100)
				return {Error::Calibration, t.target.name + ": the object is not found (no pixels moved)"};
		}
		ht.push_back(h_t);
	}
	// 5. The model.
	s = fit_models(cal, ht, opt.model, rep.fit);
	if (!s)
		return s;
	if (opt.volume_mm[0] < opt.volume_mm[1]) {
		cal.volume_mm[0] = opt.volume_mm[0];
		cal.volume_mm[1] = opt.volume_mm[1];
	}
	cal.note = std::string("model ") + model_name(cal.model) + (rep.compensated ? ", compensated" : "");
	return Status::ok();
}

} // namespace fringe::calib
