// fringe compensate: the phase-error compensation loop on the reference plane
// (docs/method.md §7): pre-distorts the projected profile against projector
// gamma and colour crosstalk, and fits the camera-side wrapped-phase table.
#include <cmath>
#include <cstdio>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/compensate.hpp"
#include "boards.hpp"
#include "calib_common.hpp"
#include "cli.hpp"
#include "core/json.hpp"
#include "io/atomic_file.hpp"
#include "io/pattern_file.hpp"
#include "platform/sim/render.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"(usage: fringe compensate --scene SCENE [options] --out DIR

Projects the pattern on the bare reference plane, measures the phase error
(measured absolute phase minus the plane's best-fit projective phase) and
pre-distorts the pattern profile until the error stops improving (the
thesis's modified Newton-Raphson loop), keeping the best iterate. Then fits
the camera-side correction table of the wrapped phase.

Writes DIR/profile.yaml (the compensated profile and the correction table,
for `fringe calibrate --profile`), DIR/pattern.png (the compensated pattern
image) and DIR/phase_error.png (the error along the middle line before and
after). --json prints {"iterations": [{"iteration", "mape_percent",
"std_percent", "mxape_percent"}, ...], "best", ...}.

options:
  --scene FILE       simulated head: the scene of the bare plane (platform/sim/scenes/plane_0.yaml)
  --board rpi [--config FILE]   the real head instead (the bare plate in front of it)
  --pattern FILE     pattern description (fringe pattern); default: the default pattern at the projector's size
  --iterations N     maximum profile updates (default 10)
  --damping F        update damping lambda, 0.05..1.5 (default 1)
  --update newton|plain   newton (default): steps divided by the measured transfer slope;
                     plain: the thesis's update (slope 1)
  --phase-corr on|off    fit the camera-side wrapped-phase correction table (default on)
  --seed N           noise seed of the simulated camera (default 1)
  --camera-scale F   simulated camera resolution factor, 0.25..1 (default 1)
  --out DIR          output folder

example:
  fringe compensate --scene platform/sim/scenes/plane_0.yaml --out out/comp --json
)";

Status run(const Args &a)
{
	Status s = a.only({"scene", "pattern", "iterations", "damping", "update", "phase-corr", "seed", "camera-scale",
			   "out", "board", "config"});
	if (!s)
		return s;
	long iters, seed;
	double damping, scale;
	if (!(s = a.integer("iterations", 10, 1, 100, iters)) || !(s = a.num("damping", 1.0, 0.05, 1.5, damping)) ||
	    !(s = a.integer("seed", 1, 0, 1L << 40, seed)) || !(s = a.num("camera-scale", 1.0, 0.25, 1.0, scale)))
		return s;
	if (!a.has("out"))
		return {Error::Usage, "--out DIR is required"};
	const std::string dir = a.str("out");
	// The capture: the simulated head renders --scene (the bare plane); a
	// real head (--board rpi) photographs whatever plate is in front of it.
	auto pat = std::make_unique<fringe_pattern>();
	calib::Capture capture;
	CameraModel camera;
	uint32_t cw = 0, chh = 0;
	std::unique_ptr<Board> real;
	if (a.str("board", "sim") != "sim") {
		real = std::make_unique<Board>();
		if (!(s = open_board(a, *real)))
			return s;
		Head &h = real->head;
		camera = h.camera_model;
		cw = h.camera_config.width;
		chh = h.camera_config.height;
		if (!cw || !chh)
			return {Error::Usage, "board " + real->name + ": set the camera size in the board file"};
		if (!(s = load_or_default_pattern(a, h.display->width(), h.display->height(), *pat)))
			return s;
		capture = calib::head_capture(h);
		info(a, "compensate: place the bare reference plate (flat, matt, filling the view)");
	} else {
		if (!a.has("scene"))
			return {Error::Usage, "--scene FILE is required on the simulated head (its bare reference plane)"};
		auto scene = std::make_shared<sim::Scene>();
		if (!(s = sim::load_scene(a.str("scene"), *scene)))
			return s;
		sim_scale_camera(*scene, scale);
		if (!(s = load_or_default_pattern(a, scene->projector.width, scene->projector.height, *pat)))
			return s;
		capture = sim_capture(scene, static_cast<uint64_t>(seed));
		camera = scene->camera;
		cw = scene->camera.width;
		chh = scene->camera.height;
	}

	calib::Calibration cal;
	calib::init_calibration(cal, *pat, cw, chh, camera);
	RgbImage img;
	cv::Mat frame;
	if (!(s = calib::render_pattern(*pat, {}, img)) || !(s = capture(img, frame)))
		return s;
	calib::DecodeSetupReport setup;
	if (!(s = calib::measure_decode_setup(frame, cal, setup)))
		return s;
	info(a, "compensate: camera period " + fmt(setup.period_px, 2) + " px");

	calib::CompensateOptions opt;
	opt.max_iterations = static_cast<int>(iters);
	opt.damping = damping;
	const std::string upd = a.str("update", "newton"), pc = a.str("phase-corr", "on");
	if ((upd != "newton" && upd != "plain") || (pc != "on" && pc != "off"))
		return {Error::Usage, "--update is newton or plain, --phase-corr is on or off"};
	opt.plain = upd == "plain";
	opt.phase_corr = pc == "on";
	calib::CompensateResult res;
	info(a, "iteration   MAPE %    std %    MXAPE %   (phase error, % of 2 pi)");
	s = calib::compensate(capture, cal, opt, res, [&](const calib::IterationReport &r) {
		info(a, "  " + fmt(r.iteration, 0, 7) + "  " + fmt(r.error.mape_percent, 3, 7) + "  " +
				fmt(r.error.std_percent, 3, 7) + "  " + fmt(r.error.mxape_percent, 3, 8));
	});
	if (!s)
		return s;
	info(a, "compensate: best iteration " + std::to_string(res.best) + " (" + res.stop_reason + ")");
	if (opt.phase_corr)
		info(a, "compensate: with the wrapped-phase table: MAPE " + fmt(res.with_corr.mape_percent, 3) +
				" %, std " + fmt(res.with_corr.std_percent, 3) + " %" +
				(res.phase_corr.empty() ? " (table not better: not kept)" : ""));

	if (!(s = ensure_dir(dir)))
		return s;
	const std::string prof = dir + "/profile.yaml", png = dir + "/pattern.png", plot = dir + "/phase_error.png";
	if (!(s = calib::save_profile(prof, *pat, res.profile, res.phase_corr)))
		return s;
	if (!(s = calib::render_pattern(*pat, res.profile, img)))
		return s;
	cv::Mat rgb(int(img.height), int(img.width), CV_8UC3, img.rgb.data()), bgr;
	cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
	if (!(s = write_png(png, bgr)) ||
	    !(s = write_png(plot, calib::plot_phase_error(res, "phase error before / after compensation"))))
		return s;
	if (a.json) {
		Json j;
		j.begin_object().begin_array("iterations");
		for (const auto &r : res.iterations)
			j.begin_object()
				.integer("iteration", r.iteration)
				.num("mape_percent", r.error.mape_percent)
				.num("std_percent", r.error.std_percent)
				.num("mxape_percent", r.error.mxape_percent)
				.num("rms_percent", r.error.rms_percent)
				.num("gain", r.gain)
				.integer("pixels", r.error.pixels)
				.integer("outliers", r.error.outliers)
				.end_object();
		j.end_array().integer("best", res.best).str("stop", res.stop_reason);
		j.begin_object("phase_corr").boolean("kept", !res.phase_corr.empty());
		j.num("mape_percent", res.with_corr.mape_percent).num("std_percent", res.with_corr.std_percent);
		j.num("mxape_percent", res.with_corr.mxape_percent).end_object();
		j.num("camera_period_px", setup.period_px);
		j.str("profile", prof).str("pattern_image", png).str("plot", plot).end_object();
		std::printf("%s\n", j.text().c_str());
	}
	info(a, "compensate: wrote " + prof + ", " + png + " and " + plot);
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("compensate", "pre-distort the pattern against gamma and crosstalk (phase-error loop)", kUsage, run);

} // namespace fringe::cli
