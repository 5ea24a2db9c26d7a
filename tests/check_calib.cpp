// Calibration and compensation: fits on synthetic phase maps (exact ray
// geometry of the thesis rig) and on simulated captures, the compensation
// loop under several gammas and strong crosstalk, unusable captures, and the
// calibration file (round trip and each kind of damage).
// Runs from tests/ (the Makefile's `cd tests`): scenes are ../platform/sim/scenes.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <limits>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <sys/stat.h>

#include <opencv2/core.hpp>
#include <zlib.h>

#include "calib/calibrate.hpp"
#include "calib/calibration.hpp"
#include "calib/compensate.hpp"
#include "calib/fit.hpp"
#include "calib/procedure.hpp"
#include "io/plane_codec.hpp"
#include "platform/sim/render.hpp"
#include "platform/sim/scene.hpp"

// Last: check.h defines macros (fail) that clash with the standard library.
#include <check.h>

using namespace fringe;
using namespace fringe::calib;

static const std::string kScenes = "../platform/sim/scenes/";
static const double kNaN = std::numeric_limits<double>::quiet_NaN();

// The simulated camera at half resolution (640 x 480): the suite stays fast.
static void half_camera(sim::Scene &sc)
{
	const double f = 0.5;
	CameraModel &c = sc.camera;
	c.width = static_cast<uint32_t>(c.width * f);
	c.height = static_cast<uint32_t>(c.height * f);
	c.fx *= f;
	c.fy *= f;
	c.cx = (c.cx + 0.5) * f - 0.5;
	c.cy = (c.cy + 0.5) * f - 0.5;
	sc.radiometry.blur_sigma_px *= f;
}

static std::shared_ptr<sim::Scene> scene(const std::string &name)
{
	auto sc = std::make_shared<sim::Scene>();
	Status s = sim::load_scene(kScenes + name, *sc);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	half_camera(*sc);
	return sc;
}

static Capture sim_capture(std::shared_ptr<const sim::Scene> sc, uint64_t seed)
{
	auto n = std::make_shared<uint64_t>(seed);
	return [sc, n](const RgbImage &p, cv::Mat &f) { return sim::render(*sc, p, (*n)++, f, nullptr); };
}

static fringe_pattern default_pattern()
{
	fringe_pattern pat{};
	fringe_pattern_config cfg{};
	cfg.width = 1024;
	cfg.height = 768;
	ck_assert_int_eq(fringe_pattern_init(&pat, &cfg), 0);
	return pat;
}

// ---- synthetic phase maps ----------------------------------------------------

// Exact absolute phase (fringes) of a plane at height h seen by the rig's
// camera, through the rig's projector (fringe period P projector px), plus
// Gaussian noise of sigma fringes.
static cv::Mat synth_phase(const sim::Scene &sc, double h, double P, double sigma, uint32_t seed)
{
	std::mt19937 rng(seed);
	std::normal_distribution<double> N(0.0, sigma);
	cv::Mat ph(static_cast<int>(sc.camera.height), static_cast<int>(sc.camera.width), CV_64FC1, cv::Scalar(kNaN));
	for (int v = 0; v < ph.rows; v++)
		for (int u = 0; u < ph.cols; u++) {
			Eigen::Vector3d X;
			double pu, pv;
			if (!sc.camera.point_at_height(u, v, h, X) || !sc.projector.project(X, pu, pv))
				continue;
			if (pu < 0 || pu > sc.projector.width - 1 || pv < 0 || pv > sc.projector.height - 1)
				continue;
			ph.at<double>(v, u) = (pu + 0.5) / P + (sigma > 0 ? N(rng) : 0.0);
		}
	return ph;
}

START_TEST(test_projective_fit_and_metric)
{
	auto sc = scene("plane_0.yaml");
	cv::Mat ph = synth_phase(*sc, 0.0, 16.0, 0.0, 1);
	PixelFrame frame(sc->camera.width, sc->camera.height, &sc->camera);
	ProjectivePhase m;
	Status s = fit_projective(ph, frame, m, 1);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	PhaseError e = phase_error(ph, frame, m);
	// A plane's phase is exactly projective in undistorted coordinates.
	ck_assert_msg(e.mxape_percent < 1e-4, "exact plane: max residual %g %%", e.mxape_percent);
	// A known sinusoidal error of amplitude A: mean abs 2A/pi, std A/sqrt 2, max A.
	const double A = 0.01;
	cv::Mat pe = ph.clone();
	for (int v = 0; v < pe.rows; v++)
		for (int u = 0; u < pe.cols; u++) {
			double &p = pe.at<double>(v, u);
			if (std::isfinite(p))
				p += A * std::sin(2 * M_PI * 2 * p);
		}
	// Order errors (a whole fringe) are outliers, not phase error.
	for (int v = 100; v < 110; v++)
		pe.at<double>(v, 300) += 1.0;
	ck_assert(fit_projective(pe, frame, m, 1).is_ok());
	e = phase_error(pe, frame, m);
	ck_assert_msg(std::abs(e.mape_percent - 100 * 2 * A / M_PI) < 0.01, "MAPE %g", e.mape_percent);
	ck_assert_msg(std::abs(e.std_percent - 100 * A / std::sqrt(2.0)) < 0.01, "std %g", e.std_percent);
	ck_assert_msg(std::abs(e.mxape_percent - 100 * A) < 0.02, "MXAPE %g", e.mxape_percent);
	ck_assert_int_eq(e.outliers, 10);
	// Without usable pixels: NoFringes.
	cv::Mat empty(ph.size(), CV_64FC1, cv::Scalar(kNaN));
	s = fit_projective(empty, frame, m, 1);
	ck_assert(s.code() == Error::NoFringes);
}
END_TEST

START_TEST(test_geometric_fit_synthetic)
{
	auto sc = scene("plane_0.yaml");
	const double P = 16.0, sigma = 0.001; // about 0.1 % of 2 pi of phase noise
	cv::Mat ref = synth_phase(*sc, 0.0, P, 0.0, 1);
	std::vector<HeightTarget> one = {{"h20", 20.0, synth_phase(*sc, 20.0, P, sigma, 2), cv::Mat()}};
	GeometricModel g;
	Status s = fit_geometric(ref, sc->camera, one, g);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	// The rig: projector centre (0, 0, 600), camera centre (200, 0, 600).
	ck_assert(!g.h_c_fitted);
	ck_assert_msg(std::abs(g.h_p - 600.0) < 1.0, "h_p %g", g.h_p);
	ck_assert_msg(std::abs(g.q - 200.0) < 0.5, "q %g", g.q);
	ck_assert_msg(std::abs(g.axis[0] - 1.0) < 1e-6, "coding axis %g %g", g.axis[0], g.axis[1]);
	// Projector: u = (col - cx) / fx with col = phi P - 0.5.
	ck_assert_msg(std::abs(g.u1 - P / 2800.0) < 2e-5, "u1 %g", g.u1);
	ck_assert_msg(std::abs(g.u0 - (-0.5 - 511.5) / 2800.0) < 2e-3, "u0 %g", g.u0);
	ck_assert_msg(g.target_rms_mm[0] < 0.05, "residual %g mm", g.target_rms_mm[0]);
	// Two heights: h_c is fitted too.
	std::vector<HeightTarget> two = one;
	two.push_back({"h40", 40.0, synth_phase(*sc, 40.0, P, sigma, 3), cv::Mat()});
	ck_assert(fit_geometric(ref, sc->camera, two, g).is_ok());
	ck_assert(g.h_c_fitted);
	ck_assert_msg(std::abs(g.h_c - 600.0) < 2.0 && std::abs(g.h_p - 600.0) < 2.0, "h_c %g h_p %g", g.h_c, g.h_p);
	// The per-pixel a, b it implies measure an unseen height (a gauge block's 25 mm).
	cv::Mat a, b;
	geometric_ab(g, sc->camera, ref, a, b);
	cv::Mat t = synth_phase(*sc, 25.0, P, 0.0, 4);
	double se = 0;
	long n = 0;
	for (int v = 0; v < t.rows; v += 3)
		for (int u = 0; u < t.cols; u += 3)
			if (std::isfinite(t.at<double>(v, u)) && std::isfinite(a.at<double>(v, u))) {
				double h = height_from_ab(a.at<double>(v, u), b.at<double>(v, u),
							  t.at<double>(v, u) - ref.at<double>(v, u));
				se += (h - 25.0) * (h - 25.0);
				n++;
			}
	ck_assert(n > 10000);
	ck_assert_msg(std::sqrt(se / n) < 0.05, "25 mm measured with RMS error %g mm", std::sqrt(se / n));
	// The known height sets the scale: a wrong one is not noticed by the fit
	// (K absorbs it) but moves q, which the report shows.
	std::vector<HeightTarget> wrong = {{"wrong", 22.0, one[0].phase, cv::Mat()}};
	ck_assert(fit_geometric(ref, sc->camera, wrong, g).is_ok());
	ck_assert_msg(std::abs(g.q - 200.0) > 5.0, "q %g with a 10 %% wrong height", g.q);
}
END_TEST

START_TEST(test_per_pixel_fit_synthetic)
{
	auto sc = scene("plane_0.yaml");
	const double P = 16.0;
	cv::Mat ref = synth_phase(*sc, 0.0, P, 0.0, 1);
	// Noise-free: 1/h = a + b/d is exact for pinhole devices.
	std::vector<HeightTarget> t;
	for (double h : {10.0, 20.0, 30.0, 40.0})
		t.push_back({"h", h, synth_phase(*sc, h, P, 0.0, 0), cv::Mat()});
	cv::Mat a, b;
	PerPixelReport rep;
	Status s = fit_per_pixel(ref, t, a, b, rep);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_msg(rep.rms_mm < 1e-6, "exact data: residual %g mm", rep.rms_mm);
	// a is 1 / h_p everywhere.
	ck_assert_msg(std::abs(a.at<double>(240, 320) - 1.0 / 600.0) < 1e-9, "a %g", a.at<double>(240, 320));
	// With noise (0.1 % of 2 pi) and one gross error (an order slip) per pixel
	// block: the robust fit drops it, the residual stays small.
	for (size_t i = 0; i < t.size(); i++)
		t[i].phase = synth_phase(*sc, t[i].height_mm, P, 0.001, 10 + uint32_t(i));
	for (int v = 0; v < 50; v++)
		for (int u = 0; u < 50; u++)
			t[2].phase.at<double>(200 + v, 300 + u) += 1.0;
	s = fit_per_pixel(ref, t, a, b, rep);
	ck_assert(s.is_ok());
	ck_assert_int_ge(rep.rejected, 2500);
	ck_assert_msg(rep.rms_mm < 0.05, "noisy residual %g mm", rep.rms_mm);
	for (double r : rep.plane_rms_mm)
		ck_assert_msg(r < 0.05, "plane residual %g mm", r);
	cv::Mat h25 = synth_phase(*sc, 25.0, P, 0.0, 4);
	double h = height_from_ab(a.at<double>(225, 325), b.at<double>(225, 325),
				  h25.at<double>(225, 325) - ref.at<double>(225, 325));
	ck_assert_msg(std::abs(h - 25.0) < 0.1, "25 mm where a plane slipped: %g", h);
	// One plane is not enough.
	t.resize(1);
	ck_assert(fit_per_pixel(ref, t, a, b, rep).code() == Error::Calibration);
}
END_TEST

// ---- simulated captures --------------------------------------------------------

// Heights and points of one sim frame through cal.
static ScanResult heights_through(const Calibration &cal, const std::string &scene_name)
{
	auto sc = scene(scene_name);
	RgbImage img;
	ck_assert(render_pattern(cal.pattern, cal.profile, img).is_ok());
	ScanResult r;
	ck_assert(sim::render(*sc, img, 4242, r.frame, nullptr).is_ok());
	cv::Mat ph;
	ck_assert(decode_frame(cal, r.frame, r.decode, ph).is_ok());
	Status s = apply(cal, r);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	return r;
}

// Measured height of a plane scene with a calibration: mean error and RMS.
static void measure_plane(const Calibration &cal, const std::string &name, double h, double &mean, double &rms,
			  long &n)
{
	ScanResult r = heights_through(cal, name);
	double s1 = 0, s2 = 0;
	n = 0;
	for (int v = 0; v < r.height_mm.rows; v++)
		for (int u = 0; u < r.height_mm.cols; u++) {
			float m = r.height_mm.at<float>(v, u);
			if (!std::isfinite(m))
				continue;
			s1 += m - h;
			s2 += (m - h) * (m - h);
			n++;
			cv::Vec3f p = r.points.at<cv::Vec3f>(v, u);
			ck_assert(std::isfinite(p[0]) && std::abs(p[2] - m) < 1e-3);
		}
	mean = n ? s1 / n : kNaN;
	rms = n ? std::sqrt(s2 / n) : kNaN;
}

static Calibration *g_cal = nullptr; // made once by test_calibrate_sim, reused by the file tests

START_TEST(test_calibrate_sim)
{
	fringe_pattern pat = default_pattern();
	auto ref = scene("plane_0.yaml");
	CalibrateStep rs{{"plane_0", 0, true}, sim_capture(ref, 1)};
	std::vector<CalibrateStep> steps;
	uint64_t seed = 100;
	for (double h : {10.0, 30.0, 40.0}) {
		std::string n = "plane_" + std::to_string(int(h)) + ".yaml";
		steps.push_back({{n, h, true}, sim_capture(scene(n), seed += 100)});
	}
	CalibrateOptions opt;
	opt.compensate = true;
	opt.comp.max_iterations = 6;
	for (ModelType m : {ModelType::Geometric, ModelType::PerPixel}) {
		opt.model = m;
		auto cal = std::make_unique<Calibration>();
		CalibrateReport rep;
		Status s = calibrate(pat, ref->camera, ref->camera.width, ref->camera.height, rs, steps, opt, *cal, rep);
		ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
		ck_assert(cal->model == m);
		ck_assert(rep.fit.geometric_ok && rep.fit.per_pixel_ok);
		ck_assert_msg(std::abs(rep.fit.geometric.h_p - 600) < 3 && std::abs(rep.fit.geometric.q - 200) < 1.5,
			      "geometric h_p %g q %g", rep.fit.geometric.h_p, rep.fit.geometric.q);
		ck_assert_msg(rep.fit.per_pixel.rms_mm < 0.05, "per-pixel residual %g mm", rep.fit.per_pixel.rms_mm);
		ck_assert_msg(rep.reference_error.mape_percent < 0.4, "reference MAPE %g %%",
			      rep.reference_error.mape_percent);
		ck_assert(cal->reference.compact);
		// A height held out of the calibration (20 mm) is measured right.
		double mean, rms;
		long n;
		measure_plane(*cal, "plane_20.yaml", 20.0, mean, rms, n);
		std::printf("calibrate %s: held-out 20 mm plane mean error %.4f mm, RMS %.4f mm (%ld px); "
			    "per-pixel residual %.4f mm; reference MAPE %.3f %%\n",
			    model_name(m), mean, rms, n, rep.fit.per_pixel.rms_mm, rep.reference_error.mape_percent);
		ck_assert(n > 100000);
		ck_assert_msg(std::abs(mean) < 0.05 && rms < 0.1, "20 mm plane: mean %g RMS %g", mean, rms);
		if (m == ModelType::PerPixel && !g_cal)
			g_cal = cal.release();
	}
}
END_TEST

// ---- the compensation loop ------------------------------------------------------

static void loop_case(double gamma, double xt, double max_final)
{
	auto sc = scene("plane_0.yaml");
	sc->radiometry.gamma = Eigen::Vector3d::Constant(gamma);
	if (xt > 0) {
		Eigen::Matrix3d X = Eigen::Matrix3d::Constant(xt);
		X.diagonal().setOnes();
		sc->radiometry.crosstalk = X;
	}
	Capture cap = sim_capture(sc, 7);
	Calibration cal;
	init_calibration(cal, default_pattern(), sc->camera.width, sc->camera.height, sc->camera);
	RgbImage img;
	cv::Mat f;
	ck_assert(render_pattern(cal.pattern, {}, img).is_ok() && cap(img, f).is_ok());
	DecodeSetupReport setup;
	Status s = measure_decode_setup(f, cal, setup);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	// the channel mixing fitted on the plane is the scene's crosstalk (largest diagonal 1)
	ck_assert(cal.colour_mix.measured);
	const Eigen::Matrix3d &X = sc->radiometry.crosstalk;
	double worst = 0;
	for (int c = 0; c < 3; c++)
		for (int q = 0; q < 3; q++)
			worst = std::max(worst, std::abs(cal.colour_mix.m[c][q] - X(c, q) / X.diagonal().maxCoeff()));
	std::printf("loop gamma %.1f crosstalk %.2f: colour mixing off the scene's by %.4f at most\n", gamma, xt, worst);
	ck_assert_msg(worst < 0.01, "colour mixing off by %g", worst); /* measured 0.003 */
	CompensateOptions opt;
	CompensateResult res;
	s = compensate(cap, cal, opt, res);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	const PhaseError &e0 = res.iterations.front().error, &e1 = res.iterations[res.best].error;
	std::printf("loop gamma %.1f crosstalk %.2f: MAPE %.3f -> %.3f %% (std %.3f, MXAPE %.3f) at iteration %d of %zu"
		    " (%s); with table %.3f %%\n",
		    gamma, xt, e0.mape_percent, e1.mape_percent, e1.std_percent, e1.mxape_percent, res.best,
		    res.iterations.size() - 1, res.stop_reason.c_str(), res.with_corr.mape_percent);
	ck_assert(res.iterations.size() <= 11);
	ck_assert_msg(e1.mape_percent < max_final, "final MAPE %g", e1.mape_percent);
	if (std::abs(gamma - 1.0) > 0.5)
		ck_assert_msg(e1.mape_percent < 0.3 * e0.mape_percent, "MAPE %g -> %g", e0.mape_percent, e1.mape_percent);
	ck_assert(res.with_corr.mape_percent <= e1.mape_percent);
	ck_assert(res.profile.size() == 3 * 1024);
	ck_assert(res.phase_corr.empty() || res.phase_corr.size() == FRINGE_PHASE_CORR_SIZE);
}

START_TEST(test_loop_gamma_18) { loop_case(1.8, 0, 0.4); }
END_TEST
START_TEST(test_loop_gamma_22) { loop_case(2.2, 0.12, 0.4); }
END_TEST
START_TEST(test_loop_gamma_26) { loop_case(2.6, 0, 0.4); }
END_TEST
START_TEST(test_loop_crosstalk) { loop_case(2.2, 0.3, 0.5); }
END_TEST

START_TEST(test_unusable_captures)
{
	auto sc = scene("plane_0.yaml");
	Calibration cal;
	init_calibration(cal, default_pattern(), sc->camera.width, sc->camera.height, sc->camera);
	DecodeSetupReport rep;
	// Black: the projector is off.
	auto dark = std::make_shared<sim::Scene>(*sc);
	dark->radiometry.gain = 0.01;
	RgbImage img;
	ck_assert(render_pattern(cal.pattern, {}, img).is_ok());
	cv::Mat f;
	ck_assert(sim_capture(dark, 1)(img, f).is_ok());
	Status s = measure_decode_setup(f, cal, rep);
	ck_assert(s.code() == Error::NoFringes);
	ck_assert_msg(s.message().find("black") != std::string::npos, "%s", s.message().c_str());
	// Saturated: far too much exposure.
	auto hot = std::make_shared<sim::Scene>(*sc);
	hot->radiometry.gain = 8;
	ck_assert(sim_capture(hot, 1)(img, f).is_ok());
	s = measure_decode_setup(f, cal, rep);
	ck_assert(s.code() == Error::NoFringes);
	ck_assert_msg(s.message().find("saturated") != std::string::npos, "%s", s.message().c_str());
	// No fringes: a flat grey frame.
	f = cv::Mat(static_cast<int>(cal.height), static_cast<int>(cal.width), CV_8UC3, cv::Scalar(120, 120, 120));
	s = measure_decode_setup(f, cal, rep);
	ck_assert(s.code() == Error::NoFringes);
	ck_assert_msg(s.message().find("no fringes") != std::string::npos, "%s", s.message().c_str());
	// The loop stops on the first unusable capture with the same message.
	ck_assert(sim_capture(sc, 1)(img, f).is_ok());
	ck_assert(measure_decode_setup(f, cal, rep).is_ok());
	Capture black = [](const RgbImage &, cv::Mat &fr) {
		fr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
		return Status::ok();
	};
	CompensateResult res;
	s = compensate(black, cal, CompensateOptions(), res);
	ck_assert(s.code() == Error::NoFringes);
	ck_assert_msg(s.message().find("iteration 0") != std::string::npos &&
			      s.message().find("black") != std::string::npos,
		      "%s", s.message().c_str());
}
END_TEST

// ---- the calibration file -------------------------------------------------------

static std::string tmpdir()
{
	char t[] = "/tmp/check_calib_XXXXXX";
	ck_assert(mkdtemp(t) != nullptr);
	return t;
}

static std::string slurp(const std::string &p)
{
	std::ifstream f(p, std::ios::binary);
	std::stringstream ss;
	ss << f.rdbuf();
	return ss.str();
}

static void expect_fail(const std::string &text, const char *needle, uint32_t w = 0, uint32_t h = 0)
{
	Calibration c;
	Status s = load_from_string(text, c, w, h);
	ck_assert_msg(s.code() == Error::Calibration, "expected a calibration error containing '%s', got %d: %s",
		      needle, int(s.code()), s.message().c_str());
	ck_assert_msg(s.message().find(needle) != std::string::npos, "expected '%s' in: %s", needle,
		      s.message().c_str());
}

START_TEST(test_file_roundtrip_and_damage)
{
	ck_assert_msg(g_cal, "test_calibrate_sim must run first");
	const Calibration &cal = *g_cal;
	std::string dir = tmpdir(), path = dir + "/cal.yaml";
	Status s = save(cal, path);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	Calibration back;
	s = load(path, back, cal.width, cal.height);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert(content_hash(back) == content_hash(cal));
	ck_assert(back.height_px.size() == cal.height_px.size());
	ck_assert(std::memcmp(back.height_px.data(), cal.height_px.data(),
			      cal.height_px.size() * sizeof(fringe_height_px)) == 0);
	ck_assert(back.profile == cal.profile && back.phase_corr == cal.phase_corr);
	ck_assert(std::memcmp(&back.pattern, &cal.pattern, sizeof cal.pattern) == 0);
	const std::string text = slurp(path);
	// Missing file.
	ck_assert(load(dir + "/none.yaml", back).code() == Error::NotFound);
	// Truncated anywhere.
	expect_fail(text.substr(0, text.size() / 2), "truncated");
	expect_fail(text.substr(0, text.size() - 30), "truncated");
	expect_fail("", "truncated");
	// Wrong version.
	{
		std::string t = text;
		size_t p = t.find("\nversion: ");
		ck_assert(p != std::string::npos);
		t.replace(p, t.find('\n', p + 1) - p, "\nversion: 7");
		expect_fail(t, "version 7");
	}
	// Wrong size: for another camera, and an array that does not match.
	expect_fail(text, "wrong size", cal.width / 2, cal.height);
	{
		std::string t = text;
		size_t p = t.find("\ncamera_width: ");
		ck_assert(p != std::string::npos);
		size_t e = t.find('\n', p + 1);
		t.replace(p, e - p, "\ncamera_width: " + std::to_string(cal.width + 2));
		expect_fail(t, "wrong size");
	}
	// NaN written by a faulty fit (with a valid checksum) ...
	{
		Calibration bad = cal;
		bad.a = cal.a.clone();
		bad.a.at<float>(10, 10) = std::numeric_limits<float>::quiet_NaN();
		std::string t;
		ck_assert(to_text(bad, t).is_ok());
		expect_fail(t, "non-finite");
		Calibration bad2 = cal;
		bad2.reference.model.p[1] = kNaN;
		ck_assert(to_text(bad2, t).is_ok());
		expect_fail(t, "non-finite");
		// save() refuses them: nothing written.
		Status refused = save(bad, dir + "/nan.yaml");
		ck_assert_msg(refused.code() == Error::Calibration &&
				      refused.message().find("not written") != std::string::npos,
			      "%s", refused.message().c_str());
		ck_assert(save(bad2, dir + "/nan2.yaml").code() == Error::Calibration);
		// A NaN in a field the loader only checksums (the report).
		Calibration bad3 = cal;
		bad3.phase_error_percent = kNaN;
		ck_assert(save(bad3, dir + "/nan3.yaml").code() == Error::Calibration);
		struct stat st;
		ck_assert(stat((dir + "/nan.yaml").c_str(), &st) != 0 && stat((dir + "/nan2.yaml").c_str(), &st) != 0 &&
			  stat((dir + "/nan3.yaml").c_str(), &st) != 0);
	}
	// ... and a value out of range.
	{
		Calibration bad = cal;
		bad.period_q16 = 2 * 65536;
		std::string t;
		ck_assert(to_text(bad, t).is_ok());
		expect_fail(t, "out of range");
		ck_assert(save(bad, dir + "/range.yaml").code() == Error::Calibration);
	}
	// Bad checksum: one number altered, the file otherwise valid.
	{
		std::string t = text;
		size_t p = t.find("phase_error_percent: ");
		ck_assert(p != std::string::npos);
		size_t q = p + std::strlen("phase_error_percent: ");
		t[q] = t[q] == '1' ? '2' : '1';
		expect_fail(t, "checksum mismatch");
		// A stored checksum altered.
		std::string t2 = text;
		p = t2.find("checksum: ");
		ck_assert(p != std::string::npos);
		q = t2.find_first_of("0123456789abcdef", p + 10);
		t2[q] = t2[q] == 'a' ? 'b' : 'a';
		expect_fail(t2, "checksum mismatch");
	}
	// Not a calibration file at all (complete, but another format).
	expect_fail("%YAML:1.0\n---\nformat: other\nend: fringe-calibration-end\n", "not a fringe calibration");
	// The atomic write leaves nothing half-written beside the file.
	ck_assert(save(cal, path).is_ok());
	ck_assert(slurp(path) == text || slurp(path).size() > 1000);
	// A fitted projector: kept through the file, checksummed, checked.
	{
		Calibration wp = cal;
		ProjectorModel &p = wp.projector;
		p.fitted = true;
		p.f_px = 2801.5, p.c_px = 510.25, p.rms_px = 0.04, p.views = 9, p.corners = 486;
		p.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
		p.C = Eigen::Vector3d(1.5, -2, 601);
		std::string t;
		ck_assert(to_text(wp, t).is_ok());
		Calibration back2;
		Status ls = load_from_string(t, back2);
		ck_assert_msg(ls.is_ok(), "%s", ls.message().c_str());
		ck_assert(back2.projector.fitted && back2.projector.f_px == p.f_px && back2.projector.c_px == p.c_px &&
			  (back2.projector.R - p.R).norm() == 0 && (back2.projector.C - p.C).norm() == 0 &&
			  back2.projector.corners == 486);
		ck_assert(content_hash(back2) == content_hash(wp) && content_hash(wp) != content_hash(cal));
		wp.projector.f_px = 0;
		ck_assert(to_text(wp, t).is_ok());
		expect_fail(t, "projector focal length");
		wp.projector.f_px = 2800;
		wp.projector.R(0, 1) = 0.5;
		ck_assert(to_text(wp, t).is_ok());
		expect_fail(t, "projector's R is not a rotation");
	}
}
END_TEST

// ---- the compact file -------------------------------------------------------------

static bool same_bytes(const cv::Mat &a, const cv::Mat &b)
{
	if (a.size() != b.size() || a.type() != b.type())
		return false;
	for (int r = 0; r < a.rows; r++)
		if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0)
			return false;
	return true;
}

static uint64_t le(const std::string &b, size_t at, int n)
{
	uint64_t v = 0;
	for (int i = n - 1; i >= 0; i--)
		v = v << 8 | uint8_t(b[at + i]);
	return v;
}

static void set_le(std::string &b, size_t at, int n, uint64_t v)
{
	for (int i = 0; i < n; i++)
		b[at + i] = char(v >> (8 * i));
}

// The compact file's layout (docs/FORMATS.md, "Calibration file"), as a damaging writer sees it.
static const size_t kPre = 17, kHead = 36; // magic 9, layout 4, header length 4; block head

static size_t block_at(const std::string &b, int k)
{
	size_t at = kPre + le(b, 13, 4);
	for (int i = 0; i < k; i++)
		at += kHead + le(b, at + 20, 8);
	return at;
}

static uint64_t crc(const std::string &s)
{
	return crc32(0L, reinterpret_cast<const Bytef *>(s.data()), static_cast<uInt>(s.size()));
}

// b with map k's data replaced by data, every checksum made to fit again
// (what a hostile writer, not a damaged disk, makes).
static std::string with_block(const std::string &b, int k, const std::string &data, const Calibration &cal,
			      uint32_t coding = 0)
{
	std::string out = b.substr(0, block_at(b, k));
	const size_t at = block_at(b, k);
	std::string head = b.substr(at, kHead);
	if (coding)
		set_le(head, 16, 4, coding);
	set_le(head, 20, 8, data.size());
	set_le(head, 28, 8, crc(head.substr(0, 28) + data));
	out += head + data + b.substr(block_at(b, k + 1));
	std::vector<uint64_t> dig;
	for (int i = 0; i < 3; i++)
		dig.push_back(le(out, block_at(out, i) + 28, 8));
	char hex[17];
	std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(content_hash(cal, &dig)));
	// The value quoted (OpenCV quotes it only when it starts like a number),
	// and the header's length to fit.
	size_t p = out.find("\nchecksum: ");
	ck_assert(p != std::string::npos && p < kPre + le(out, 13, 4));
	const size_t e = out.find('\n', p + 1);
	const std::string line = "\nchecksum: \"" + std::string(hex) + "\"";
	set_le(out, 13, 4, le(out, 13, 4) + line.size() - (e - p));
	out.replace(p, e - p, line);
	return out;
}

static std::string zlib_of(size_t n)
{
	std::string raw(n, '\0'), z(compressBound(n), '\0');
	uLongf len = z.size();
	ck_assert(compress2(reinterpret_cast<Bytef *>(&z[0]), &len, reinterpret_cast<const Bytef *>(raw.data()), n, 6) ==
		  Z_OK);
	z.resize(len);
	return z;
}

START_TEST(test_compact_file)
{
	ck_assert_msg(g_cal, "test_calibrate_sim must run first");
	const Calibration &cal = *g_cal;
	const size_t px = size_t(cal.width) * cal.height;
	std::string dir = tmpdir(), yaml = dir + "/cal.yaml", fcal = dir + "/cal.fcal";
	ck_assert(save(cal, yaml).is_ok());
	Status s = save(cal, fcal);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	const std::string bytes = slurp(fcal);
	ck_assert(bytes.compare(0, 4, "\x89" "FCA") == 0 && slurp(yaml).compare(0, 5, "%YAML") == 0);
	std::printf("compact file: %zu bytes for %ux%u (%.2f bytes per pixel; YAML %zu bytes)\n", bytes.size(),
		    cal.width, cal.height, double(bytes.size()) / px, slurp(yaml).size());
	// The target is 4 bytes per pixel; the per-pixel model's s and m
	// carry 14 to 17 bits of fit noise each (after their prediction), which
	// the height stage uses and a lossless file keeps (measured 4.18 here).
	ck_assert_msg(bytes.size() <= 4.5 * px, "%zu bytes for %zu pixels", bytes.size(), px);
	// Both load; the library's maps, the rays and so every height and point are the same bytes.
	Calibration from_yaml, from_fcal;
	ck_assert(load(yaml, from_yaml, cal.width, cal.height).is_ok());
	s = load(fcal, from_fcal, cal.width, cal.height);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert(from_fcal.height_px.size() == px && from_fcal.height_valid == cal.height_valid);
	ck_assert(std::memcmp(from_fcal.height_px.data(), cal.height_px.data(), px * sizeof(fringe_height_px)) == 0);
	ck_assert(from_fcal.ray_xy.size() == cal.ray_xy.size() && !cal.ray_xy.empty() &&
		  std::memcmp(from_fcal.ray_xy.data(), cal.ray_xy.data(), cal.ray_xy.size() * sizeof(float)) == 0);
	for (const char *sc : {"fan_blade.yaml", "stairs.yaml"}) {
		ScanResult ry = heights_through(from_yaml, sc), rc = heights_through(from_fcal, sc);
		ck_assert_msg(same_bytes(ry.height_mm, rc.height_mm) && same_bytes(ry.points, rc.points) &&
				      same_bytes(ry.decode.flags, rc.decode.flags),
			      "%s: the compact file gives other heights", sc);
		ck_assert(cv::countNonZero(ry.height_mm == ry.height_mm) > 10000);
	}
	// The rays, interpolated within cells, against the exact ray of every
	// pixel: within kRayToleranceMm laterally over the volume (and the
	// rounding to float, below 0.1 um), missing the plane at the same pixels.
	{
		Calibration ex = cal;
		ex.build_rays(true);
		const double reach = std::max(std::abs(cal.volume_mm[0] - cal.camera.C.z()),
					      std::abs(cal.volume_mm[1] - cal.camera.C.z()));
		double worst = 0;
		size_t missed = 0;
		for (size_t i = 0; i < px; i++) {
			const float *a = &cal.ray_xy[2 * i], *b = &ex.ray_xy[2 * i];
			ck_assert(std::isfinite(a[0]) == std::isfinite(b[0]));
			if (!std::isfinite(b[0])) {
				missed++;
				continue;
			}
			worst = std::max(worst, std::hypot(double(a[0]) - b[0], double(a[1]) - b[1]) * reach);
		}
		std::printf("rays: interpolated within %.3g um of the exact ones (%zu pixels miss the plane)\n",
			    1000 * worst, missed);
		ck_assert_msg(worst <= Calibration::kRayToleranceMm + 1e-4, "%g mm", worst);
	}
	// The file of layout 1 (coding 1 for every map) loads to the same maps;
	// a coding this program does not know is refused.
	{
		std::vector<uint32_t> sq(px);
		for (size_t i = 0; i < px; i++)
			sq[i] = static_cast<uint32_t>(cal.height_px[i].s_q30);
		std::string data;
		ck_assert(encode_plane(sq.data(), cal.width, cal.height, data).is_ok());
		ck_assert(le(bytes, block_at(bytes, 1) + 16, 4) == 2);
		const std::string old = with_block(bytes, 1, data, cal, 1);
		Calibration from_old;
		s = load_from_string(old, from_old, cal.width, cal.height);
		ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
		ck_assert(std::memcmp(from_old.height_px.data(), cal.height_px.data(), px * sizeof(fringe_height_px)) == 0);
		std::printf("compact file: s_q30 in %zu bytes by coding 2, %zu by coding 1\n",
			    size_t(le(bytes, block_at(bytes, 1) + 20, 8)), data.size());
		expect_fail(with_block(bytes, 1, data, cal, 3), "map s_q30 has coding 3, this program reads 1 or 2");
		expect_fail(with_block(bytes, 2, data, cal, 2), "map m_um has coding 2, this program reads 1");
	}
	// The scalar fields are the YAML file's (one writer).
	ck_assert(std::memcmp(&from_fcal.pattern, &cal.pattern, sizeof cal.pattern) == 0);
	ck_assert(from_fcal.profile == cal.profile && from_fcal.phase_corr == cal.phase_corr &&
		  from_fcal.volume_mm[0] == cal.volume_mm[0] && from_fcal.volume_mm[1] == cal.volume_mm[1] &&
		  from_fcal.created == cal.created && from_fcal.model == cal.model);
	// Compact to compact again: the same bytes; compact to YAML: refused (no a, b).
	std::string again;
	ck_assert(to_compact(from_fcal, again).is_ok() && again == bytes);
	s = save(from_fcal, dir + "/back.yaml");
	ck_assert(s.code() == Error::Calibration && s.message().find("cannot be written as YAML") != std::string::npos);

	// Damage. Truncated anywhere: in the header, in a map, the last byte.
	for (size_t cut : {size_t(5), size_t(100), block_at(bytes, 1) + 50, bytes.size() - 1})
		expect_fail(bytes.substr(0, cut), "truncated");
	// A byte flipped in the header's text, in each map's data, in a map's head.
	{
		std::string t = bytes;
		size_t p = t.find("phase_error_percent: ");
		ck_assert(p != std::string::npos);
		p += std::strlen("phase_error_percent: ");
		t[p] = t[p] == '1' ? '2' : '1';
		expect_fail(t, "checksum mismatch (");
		for (int k = 0; k < 3; k++) {
			t = bytes;
			t[block_at(t, k) + kHead + 7] ^= 0x10;
			expect_fail(t, (std::string("checksum mismatch in map ") + (k == 0 ? "ref_q16" : k == 1 ? "s_q30" : "m_um")).c_str());
		}
		t = bytes;
		t[block_at(t, 1) + 2] ^= 1;
		expect_fail(t, "map 2 is not s_q30");
	}
	// Wrong dimension: another camera, a map of another size, a header for another camera.
	expect_fail(bytes, "wrong size: made for", cal.width / 2, cal.height);
	{
		std::string t = bytes;
		set_le(t, block_at(t, 2) + 8, 4, cal.width + 1);
		expect_fail(t, "wrong size: map m_um");
		t = bytes;
		size_t p = t.find("\ncamera_width: ");
		t.replace(p, t.find('\n', p + 1) - p, "\ncamera_width: " + std::to_string(cal.width + 2));
		set_le(t, 13, 4, le(bytes, 13, 4) + (t.size() - bytes.size()));
		expect_fail(t, "wrong size");
	}
	// Absurd size fields: the header's length, a map's length, the layout.
	{
		std::string t = bytes;
		set_le(t, 13, 4, 0xffffffffu);
		expect_fail(t, "its header claims 4294967295 bytes");
		t = bytes;
		set_le(t, block_at(t, 0) + 20, 8, ~uint64_t(0) - 7);
		expect_fail(t, "map ref_q16 claims");
		t = bytes;
		set_le(t, 9, 4, 9);
		expect_fail(t, "compact file layout 9");
		// Bytes between the maps and the end marker.
		t = bytes;
		t.insert(t.size() - 8, "xx");
		expect_fail(t, "2 bytes between its maps and its end");
	}
	// Decompression bomb: a map that inflates to far more than its camera
	// gives, with every checksum fitting; and one that inflates to less.
	expect_fail(with_block(bytes, 1, zlib_of(16 * 4 * px), cal), "map s_q30: the map inflates to more than");
	expect_fail(with_block(bytes, 2, zlib_of(4 * px - 4), cal),
		    ("map m_um: the map inflates to " + std::to_string(4 * px - 4) + " bytes").c_str());
	expect_fail(with_block(bytes, 0, zlib_of(4 * px).substr(0, 30), cal), "map ref_q16: the map's compressed data");
	// Not a regular file.
	ck_assert(mkfifo((dir + "/fifo.fcal").c_str(), 0600) == 0);
	s = load(dir + "/fifo.fcal", from_fcal);
	ck_assert_msg(s.code() == Error::Calibration && s.message().find("FIFO") != std::string::npos, "%s",
		      s.message().c_str());
	s = load(dir, from_fcal);
	ck_assert_msg(s.code() == Error::Calibration, "%s", s.message().c_str());
}
END_TEST

START_TEST(test_profile_file)
{
	fringe_pattern pat = default_pattern();
	std::vector<double> I = ideal_values(pat);
	for (double &v : I)
		v = std::pow(v, 1 / 2.2);
	std::vector<uint8_t> prof = profile_from_values(pat, I);
	std::vector<int16_t> corr(FRINGE_PHASE_CORR_SIZE, 5);
	std::string dir = tmpdir();
	ck_assert(save_profile(dir + "/p.yaml", pat, prof, corr).is_ok());
	std::vector<uint8_t> p2;
	std::vector<int16_t> c2;
	ck_assert(load_profile(dir + "/p.yaml", pat, p2, c2).is_ok());
	ck_assert(p2 == prof && c2 == corr);
	// The ideal values give libfringe's own profile (within rounding).
	std::vector<uint8_t> mine = profile_from_values(pat, ideal_values(pat)), lib(3 * 1024);
	ck_assert_int_eq(fringe_pattern_profile(&pat, lib.data(), 1024), 0);
	for (size_t i = 0; i < lib.size(); i++)
		ck_assert_msg(std::abs(int(mine[i]) - int(lib[i])) <= 1, "profile byte %zu: %d vs %d", i, mine[i], lib[i]);
	// Another pattern refuses it.
	fringe_pattern other = pat;
	other.seq[3] = static_cast<uint8_t>((other.seq[3] + 1) % other.k);
	ck_assert(load_profile(dir + "/p.yaml", other, p2, c2).code() == Error::Calibration);
}
END_TEST

static Suite *suite()
{
	Suite *s = suite_create("calib");
	TCase *fit = tcase_create("fit");
	tcase_set_timeout(fit, 60);
	tcase_add_test(fit, test_projective_fit_and_metric);
	tcase_add_test(fit, test_geometric_fit_synthetic);
	tcase_add_test(fit, test_per_pixel_fit_synthetic);
	suite_add_tcase(s, fit);
	TCase *sim = tcase_create("sim");
	tcase_set_timeout(sim, 120);
	tcase_add_test(sim, test_calibrate_sim);
	tcase_add_test(sim, test_file_roundtrip_and_damage);
	tcase_add_test(sim, test_compact_file);
	tcase_add_test(sim, test_profile_file);
	tcase_add_test(sim, test_unusable_captures);
	tcase_add_test(sim, test_loop_gamma_18);
	tcase_add_test(sim, test_loop_gamma_22);
	tcase_add_test(sim, test_loop_gamma_26);
	tcase_add_test(sim, test_loop_crosstalk);
	suite_add_tcase(s, sim);
	return s;
}

int main()
{
	SRunner *sr = srunner_create(suite());
	// One process: the file tests reuse the calibration made from the sim.
	srunner_set_fork_status(sr, CK_NOFORK);
	srunner_run_all(sr, CK_NORMAL);
	int failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	delete g_cal;
	return failed ? 1 : 0;
}
