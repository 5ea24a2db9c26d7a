// The simulated head: geometry and ground truth, radiometry conventions,
// determinism, scene files, the board's devices and fault injection, metrics.
// Runs from tests/ (the Makefile's `cd tests`), so scenes are ../platform/sim/scenes.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <time.h>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "core/metrics.hpp"
#include "platform/sim/board.hpp"
#include "platform/sim/render.hpp"

// Last: check.h defines macros (fail) that clash with the standard library.
#include <check.h>

using namespace fringe;

static const std::string kScenes = "../platform/sim/scenes/";

// A raised-cosine stripe pattern (docs/method.md §2): fringe i covers columns
// [iP, (i+1)P), t = (x + 0.5)/P - i, colour cycling R, G, B (or grey).
static RgbImage stripes(uint32_t w, uint32_t h, double P, bool grey)
{
	RgbImage p;
	p.width = w;
	p.height = h;
	p.rgb.resize(static_cast<size_t>(w) * h * 3);
	for (uint32_t x = 0; x < w; x++) {
		double t = (x + 0.5) / P;
		int i = static_cast<int>(std::floor(t));
		uint8_t v = static_cast<uint8_t>(std::lround(255 * (1 - std::cos(2 * M_PI * (t - i))) / 2));
		for (uint32_t y = 0; y < h; y++)
			for (int c = 0; c < 3; c++)
				p.rgb[(static_cast<size_t>(y) * w + x) * 3 + c] = (grey || c == i % 3) ? v : 0;
	}
	return p;
}

static RgbImage flat(uint32_t w, uint32_t h, uint8_t v)
{
	RgbImage p;
	p.width = w;
	p.height = h;
	p.rgb.assign(static_cast<size_t>(w) * h * 3, v);
	return p;
}

static sim::Scene load(const char *name)
{
	sim::Scene sc;
	Status s = sim::load_scene(kScenes + name, sc);
	ck_assert_msg(s.is_ok(), "%s: %s", name, s.message().c_str());
	return sc;
}

// A quarter-size camera (same view) for the fast device tests.
static void shrink(sim::Scene &sc, int f)
{
	sc.camera.width /= f;
	sc.camera.height /= f;
	sc.camera.fx /= f;
	sc.camera.fy /= f;
	sc.camera.cx = (sc.camera.cx + 0.5) / f - 0.5;
	sc.camera.cy = (sc.camera.cy + 0.5) / f - 0.5;
}

static void noiseless(sim::Scene &sc)
{
	sc.radiometry.electrons_per_dn = 0;
	sc.radiometry.read_noise_dn = 0;
}

// --- geometry -------------------------------------------------------------

START_TEST(test_scenes_load)
{
	const char *names[] = {"plane_0.yaml",     "plane_10.yaml", "plane_20.yaml", "plane_30.yaml",
			       "plane_40.yaml",    "gauge_block.yaml", "cuboid_beam.yaml", "fan_blade.yaml",
			       "sphere.yaml",      "coloured.yaml", "step.yaml",     "stairs.yaml"};
	for (const char *n : names) {
		sim::Scene sc = load(n);
		ck_assert_uint_eq(sc.camera.width, 1280);
		ck_assert_uint_eq(sc.projector.width, 1024);
		ck_assert_msg(!sc.objects.empty(), "%s has no objects", n);
		ck_assert_msg(std::abs(sc.radiometry.gamma[1] - 2.2) < 1e-12, "%s: rig not included", n);
	}
	sim::Scene sc;
	ck_assert_int_eq(static_cast<int>(sim::load_scene("/nonexistent.yaml", sc).code()),
			 static_cast<int>(Error::NotFound));
	char dir[] = "/tmp/check_sim_XXXXXX";
	ck_assert_ptr_nonnull(mkdtemp(dir));
	std::string bad = std::string(dir) + "/bad.yaml";
	std::ofstream(bad) << "%YAML:1.0\n---\nobjects:\n  - { type: cylinder }\n";
	Status s = sim::load_scene(bad, sc);
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::BadInput));
	ck_assert_msg(s.message().find("cylinder") != std::string::npos, "%s", s.message().c_str());
	std::ofstream(bad) << "%YAML:1.0\n---\nradiometry: { gamma: [1, 2] }\n";
	ck_assert(!sim::load_scene(bad, sc).is_ok());
	std::ofstream(bad) << "%YAML:1.0\n---\ninclude: bad.yaml\n"; // cycle
	ck_assert(!sim::load_scene(bad, sc).is_ok());
}
END_TEST

START_TEST(test_plane_height)
{
	for (const char *n : {"plane_0.yaml", "plane_20.yaml", "plane_40.yaml"}) {
		sim::Scene sc = load(n);
		double h = n[6] == '0' ? 0 : n[6] == '2' ? 20 : 40;
		shrink(sc, 2);
		cv::Mat frame;
		sim::GroundTruth gt;
		ck_assert(sim::render(sc, stripes(1024, 768, 16, false), 1, frame, &gt).is_ok());
		long lit = 0;
		for (int y = 0; y < gt.height_mm.rows; y++)
			for (int x = 0; x < gt.height_mm.cols; x++) {
				float z = gt.height_mm.at<float>(y, x);
				ck_assert_msg(std::abs(z - h) < 1e-3, "%s (%d,%d): %f", n, x, y, z);
				if (gt.lit_seen.at<uint8_t>(y, x)) {
					lit++;
					ck_assert(std::isfinite(gt.proj_col.at<float>(y, x)));
				} else {
					ck_assert(std::isnan(gt.proj_col.at<float>(y, x)));
				}
			}
		// The camera looks inside the projector's image except at its left and bottom edges.
		ck_assert_msg(lit > 0.85 * 640 * 480, "%s: only %ld lit", n, lit);
	}
}
END_TEST

// The projector column of a plane point, written out for the thesis rig
// (projector at (0, 0, 600) looking straight down, image +x = world +x) and
// not through the renderer's code: u = fx x / (600 - z) + cx.
START_TEST(test_projector_column_analytic)
{
	sim::Scene sc = load("plane_30.yaml");
	const sim::Projector &p = sc.projector;
	cv::Mat frame;
	sim::GroundTruth gt;
	ck_assert(sim::render(sc, stripes(1024, 768, 16, false), 1, frame, &gt).is_ok());
	int checked = 0;
	for (int y = 7; y < 960; y += 97)
		for (int x = 5; x < 1280; x += 83) {
			// The camera ray, undistorted by a Newton iteration of our own.
			const CameraModel &c = sc.camera;
			double xd = (x - c.cx) / c.fx, yd = (y - c.cy) / c.fy, xu = xd, yu = yd;
			for (int i = 0; i < 50; i++) {
				double r2 = xu * xu + yu * yu, f = 1 + c.k1 * r2 + c.k2 * r2 * r2;
				xu = xd / f;
				yu = yd / f;
			}
			Eigen::Vector3d d = c.R.transpose() * Eigen::Vector3d(xu, yu, 1);
			double t = (30 - c.C.z()) / d.z();
			Eigen::Vector3d X = c.C + t * d;
			double u = p.fx * X.x() / (600 - 30) + p.cx;
			double v = p.fy * -X.y() / (600 - 30) + p.cy;
			if (u < -0.5 || u >= 1023.5 || v < -0.5 || v >= 767.5) {
				ck_assert_uint_eq(gt.lit_seen.at<uint8_t>(y, x), 0);
				continue;
			}
			ck_assert_uint_eq(gt.lit_seen.at<uint8_t>(y, x), 255);
			ck_assert_msg(std::abs(gt.proj_col.at<float>(y, x) - u) < 2e-3, "(%d,%d): col %f, expected %f", x, y,
				      gt.proj_col.at<float>(y, x), u);
			ck_assert_msg(std::abs(gt.proj_row.at<float>(y, x) - v) < 2e-3, "(%d,%d): row %f, expected %f", x, y,
				      gt.proj_row.at<float>(y, x), v);
			checked++;
		}
	ck_assert_int_gt(checked, 100);
}
END_TEST

// The column convention and the radiometry: with gamma 1, no crosstalk, no
// ambient, blur or noise, a grey pixel records 255 gain albedo cos(i) times the
// pattern at proj_col, where projector pixel x has its centre at column x.
START_TEST(test_column_convention_radiometry)
{
	sim::Scene sc = load("plane_0.yaml");
	sc.radiometry.gamma.setOnes();
	sc.radiometry.crosstalk.setIdentity();
	sc.radiometry.ambient.setZero();
	sc.radiometry.blur_sigma_px = 0;
	const double P = 32;
	RgbImage pat = stripes(1024, 768, P, true);
	cv::Mat rad;
	sim::GroundTruth gt;
	ck_assert(sim::render_radiance(sc, pat, rad, &gt).is_ok());
	double alb = sc.objects[0].albedo[1], worst = 0;
	for (int y = 100; y < 900; y += 50)
		for (int x = 100; x < 1200; x += 7) {
			if (!gt.lit_seen.at<uint8_t>(y, x))
				continue;
			double col = gt.proj_col.at<float>(y, x), row = gt.proj_row.at<float>(y, x);
			Eigen::Vector3d X;
			ck_assert(sc.camera.point_at_height(x, y, 0, X));
			double cosi = (sc.projector.C - X).normalized().z();
			// Pattern between the pixel centres (value of pixel j at column j).
			int j = static_cast<int>(std::floor(col));
			double a = col - j;
			auto val = [&](int k) { return pat.rgb[(static_cast<size_t>(std::lround(row)) * 1024 + k) * 3 + 1]; };
			double v = (1 - a) * val(j) + a * val(j + 1);
			double expect = sc.radiometry.gain * alb * cosi * v;
			double got = rad.at<cv::Vec3f>(y, x)[1];
			worst = std::max(worst, std::abs(got - expect));
			// Phase: (col + 0.5) / P fringes; the raised cosine's value there.
			double phi = (col + 0.5) / P;
			double ideal = 255 * (1 - std::cos(2 * M_PI * phi)) / 2 * sc.radiometry.gain * alb * cosi;
			ck_assert_msg(std::abs(got - ideal) < 2.5, "(%d,%d) %f vs ideal %f", x, y, got, ideal);
		}
	ck_assert_msg(worst < 1e-3, "radiance off by %g DN", worst);
}
END_TEST

// The step (x -10..70, y -9..141, 80 mm high): the plane beyond its +x face is
// in the projector's shadow for 70 < x < 70 * 600 / 520; its +x face is dark.
START_TEST(test_shadows)
{
	sim::Scene sc = load("step.yaml");
	cv::Mat frame;
	sim::GroundTruth gt;
	ck_assert(sim::render(sc, stripes(1024, 768, 16, false), 1, frame, &gt).is_ok());
	const double x_end = 70 * 600.0 / 520.0;
	long shadow = 0, lit_plane = 0;
	for (int y = 0; y < 960; y += 3)
		for (int x = 0; x < 1280; x++) {
			uint8_t obj = gt.object.at<uint8_t>(y, x);
			bool lit = gt.lit_seen.at<uint8_t>(y, x) != 0;
			if (obj == 1) { // the plane
				Eigen::Vector3d X;
				ck_assert(sc.camera.point_at_height(x, y, 0, X));
				double u, v;
				ck_assert(sc.projector.project(X, u, v));
				if (u < 2 || u > 1020 || v < 2 || v > 765 || std::abs(std::abs(X.y() - 66) - 75) < 0.5)
					continue;
				bool in_shadow = X.x() > 70 && X.x() < x_end && std::abs(X.y() - 66) < 75;
				if (std::abs(X.x() - 70) < 0.05 || std::abs(X.x() - x_end) < 0.05)
					continue;
				ck_assert_msg(lit == !in_shadow, "plane (%d,%d) at x=%.3f y=%.3f lit=%d", x, y, X.x(), X.y(),
					      lit);
				shadow += in_shadow;
				lit_plane += lit;
			} else if (obj == 2) {
				float z = gt.height_mm.at<float>(y, x);
				if (std::abs(z - 80) < 1e-3) {
					ck_assert(lit); // the top faces the projector
				} else {
					ck_assert_msg(!lit, "+x face (%d,%d) z=%f lit", x, y, z);
					ck_assert(z >= 0 && z <= 80);
				}
			}
		}
	ck_assert_int_gt(shadow, 1000);
	ck_assert_int_gt(lit_plane, 100000);
	// The frame is dark in the shadow: ambient only.
	long dark = 0, n = 0;
	for (int y = 0; y < 960; y += 3)
		for (int x = 2; x < 1278; x++)
			if (gt.object.at<uint8_t>(y, x) == 1 && !gt.lit_seen.at<uint8_t>(y, x - 2) &&
			    !gt.lit_seen.at<uint8_t>(y, x + 2)) {
				cv::Vec3b p = frame.at<cv::Vec3b>(y, x);
				n++;
				dark += p[0] < 20 && p[1] < 20 && p[2] < 20;
			}
	ck_assert_int_gt(n, 100);
	ck_assert_msg(dark > 0.99 * n, "%ld of %ld shadow pixels dark", dark, n);
}
END_TEST

START_TEST(test_objects_heights)
{
	// Cuboid 30 mm, beam 25 mm, sphere 80 mm, stairs 45 mm, pyramid (OBJ) 30 mm, blade below 70 mm.
	struct {
		const char *scene;
		double top;
	} cases[] = {{"cuboid_beam.yaml", 30}, {"sphere.yaml", 80}, {"stairs.yaml", 45}, {"gauge_block.yaml", 25}};
	for (auto &c : cases) {
		sim::Scene sc = load(c.scene);
		shrink(sc, 2);
		cv::Mat frame;
		sim::GroundTruth gt;
		ck_assert(sim::render(sc, flat(1024, 768, 255), 1, frame, &gt).is_ok());
		double mn, mx;
		cv::minMaxLoc(gt.height_mm, &mn, &mx);
		ck_assert_msg(mx <= c.top + 1e-3 && mx > c.top - 0.5, "%s: top %f", c.scene, mx);
		ck_assert_msg(std::abs(mn) < 1e-6, "%s: min %f", c.scene, mn);
	}
	// The OBJ pyramid in stairs.yaml: its pixels lie below its 30 mm apex.
	sim::Scene sc = load("stairs.yaml");
	shrink(sc, 2);
	cv::Mat frame;
	sim::GroundTruth gt;
	ck_assert(sim::render(sc, flat(1024, 768, 255), 1, frame, &gt).is_ok());
	int pyr = static_cast<int>(sc.objects.size()); // last object, index + 1
	double top = 0;
	long n = 0;
	for (int y = 0; y < gt.object.rows; y++)
		for (int x = 0; x < gt.object.cols; x++)
			if (gt.object.at<uint8_t>(y, x) == pyr) {
				n++;
				top = std::max(top, static_cast<double>(gt.height_mm.at<float>(y, x)));
			}
	ck_assert_int_gt(n, 1200);
	ck_assert_msg(top > 29 && top <= 30 + 1e-6, "pyramid top %f", top);
}
END_TEST

START_TEST(test_mesh_ply)
{
	char dir[] = "/tmp/check_sim_XXXXXX";
	ck_assert_ptr_nonnull(mkdtemp(dir));
	std::string d = dir;
	// A 40 x 40 x 15 mm box as an ASCII PLY with quads, extra vertex properties and a comment.
	std::ofstream(d + "/box.ply") << "ply\nformat ascii 1.0\ncomment test\nelement vertex 8\nproperty float x\n"
					 "property float y\nproperty float z\nproperty uchar red\nelement face 6\n"
					 "property list uchar int vertex_indices\nend_header\n"
					 "-20 -20 0 1\n20 -20 0 1\n20 20 0 1\n-20 20 0 1\n"
					 "-20 -20 15 1\n20 -20 15 1\n20 20 15 1\n-20 20 15 1\n"
					 "4 0 1 2 3\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";
	char cwd[4096];
	ck_assert_ptr_nonnull(getcwd(cwd, sizeof cwd));
	std::ofstream(d + "/s.yaml") << "%YAML:1.0\n---\ninclude: " << cwd << "/" << kScenes << "rig.yaml\n"
				     << "objects:\n  - { type: plane }\n"
				     << "  - { type: mesh, file: box.ply, translate: [0, 66, 0], yaw: 30 }\n";
	sim::Scene sc;
	Status s = sim::load_scene(d + "/s.yaml", sc);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	cv::Mat frame;
	sim::GroundTruth gt;
	ck_assert(sim::render(sc, flat(1024, 768, 200), 1, frame, &gt).is_ok());
	// The camera pixel that sees the box top centre.
	double u, v;
	ck_assert(sc.camera.project(Eigen::Vector3d(0, 66, 15), u, v));
	ck_assert_float_eq_tol(gt.height_mm.at<float>(int(std::lround(v)), int(std::lround(u))), 15, 1e-4);
	ck_assert_uint_eq(gt.object.at<uint8_t>(int(std::lround(v)), int(std::lround(u))), 2);
	std::ofstream(d + "/bin.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 0\nend_header\n";
	sim::TriMesh m;
	ck_assert_int_eq(static_cast<int>(sim::load_mesh(d + "/bin.ply", m).code()), static_cast<int>(Error::BadInput));
}
END_TEST

// --- determinism ------------------------------------------------------------

START_TEST(test_determinism)
{
	sim::Scene sc = load("cuboid_beam.yaml");
	RgbImage pat = stripes(1024, 768, 16, false);
	cv::Mat a, b, c;
	sim::GroundTruth ga, gc;
	sc.render.threads = 2;
	ck_assert(sim::render(sc, pat, 7, a, &ga).is_ok());
	sc.render.threads = 1;
	ck_assert(sim::render(sc, pat, 7, b, nullptr).is_ok());
	ck_assert_int_eq(a.total() * 3, b.total() * 3);
	ck_assert_msg(std::memcmp(a.data, b.data, a.total() * 3) == 0, "same seed, different bytes");
	sc.render.threads = 2;
	ck_assert(sim::render(sc, pat, 8, c, &gc).is_ok());
	ck_assert_msg(std::memcmp(a.data, c.data, a.total() * 3) != 0, "a different seed changed nothing");
	// Only noise differs: zero-mean, about sqrt(2) times the per-frame noise, never an edge-sized jump.
	cv::Mat d;
	cv::Mat(a).convertTo(d, CV_32F);
	cv::Mat cf;
	c.convertTo(cf, CV_32F);
	d -= cf;
	cv::Scalar mean, sd;
	cv::meanStdDev(d.reshape(1), mean, sd);
	double mx;
	cv::minMaxLoc(cv::abs(d.reshape(1)), nullptr, &mx);
	std::printf("seed 7 vs 8: mean %.3f DN, sd %.3f DN, max %.0f DN\n", mean[0], sd[0], mx);
	ck_assert(std::abs(mean[0]) < 0.05);
	ck_assert(sd[0] > 2.0 && sd[0] < 5.0);
	ck_assert(mx < 30);
	for (cv::Mat *m : {&ga.height_mm, &ga.proj_col}) {
		cv::Mat other = m == &ga.height_mm ? gc.height_mm : gc.proj_col;
		ck_assert(std::memcmp(m->data, other.data, m->total() * 4) == 0);
	}
	// Without noise, the seed does not matter at all.
	noiseless(sc);
	ck_assert(sim::render(sc, pat, 7, a, nullptr).is_ok());
	ck_assert(sim::render(sc, pat, 8, c, nullptr).is_ok());
	ck_assert(std::memcmp(a.data, c.data, a.total() * 3) == 0);
}
END_TEST

// --- speed (reported; the target, 2 s at 1280x960, is checked by hand) ---------

START_TEST(test_speed)
{
	for (const char *n : {"cuboid_beam.yaml", "fan_blade.yaml"}) {
		sim::Scene sc = load(n);
		cv::Mat frame;
		sim::GroundTruth gt;
		sim::RenderStats st;
		ck_assert(sim::render(sc, stripes(1024, 768, 16, false), 1, frame, &gt, &st).is_ok());
		std::printf("render %s 1280x960: %.3f s on %u threads (%ld pixels supersampled 3x3)\n", n, st.seconds,
			    st.threads, st.supersampled);
		ck_assert_int_gt(st.supersampled, 0); // speed is reported, not asserted (a loaded or sanitized run is slow)
	}
}
END_TEST

// --- board and faults --------------------------------------------------------

static int64_t mono_ns()
{
	timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

static Head head_with(const sim::FaultConfig &f, uint64_t seed = 3)
{
	sim::Scene sc = load("plane_0.yaml");
	shrink(sc, 4);
	sim::SimOptions opt;
	opt.seed = seed;
	opt.faults = f;
	opt.frame_period_ms = 10;
	opt.display_period_ms = 4;
	opt.readout_ms = 1;
	Head h;
	ck_assert(sim::make_head(sc, opt, h).is_ok());
	CameraConfig cc = h.camera_config;
	cc.exposure_us = 3000; // short frames; the gain makes up the nominal 10 ms
	cc.analogue_gain = 10000.0 / 3000.0;
	ck_assert(h.camera->start(cc).is_ok());
	ck_assert(h.trigger->open(h.trigger_config).is_ok());
	return h;
}

static double frame_mean(const Frame &f)
{
	cv::Mat m(int(f.height), int(f.width), CV_8UC3, const_cast<uint8_t *>(f.data), f.stride);
	return cv::mean(m.reshape(1))[0];
}

START_TEST(test_board_basic)
{
	Head h = head_with({});
	ck_assert(h.camera_model.valid());
	ck_assert_uint_eq(h.camera_model.width, 320);
	ck_assert_int_eq(h.settle_frames, 0);
	ck_assert_uint_eq(h.display->width(), 1024);
	int64_t shown;
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	int64_t edge;
	ck_assert(h.trigger->wait_edge(100, edge).is_ok());
	ck_assert_int_eq(edge, shown);
	ck_assert_int_eq(static_cast<int>(h.trigger->wait_edge(20, edge).code()), static_cast<int>(Error::Timeout));
	Frame f1, f2;
	ck_assert(h.camera->capture(f1, 1000).is_ok());
	ck_assert_int_ge(f1.timestamp_ns, shown);
	ck_assert_uint_eq(f1.width, 320);
	ck_assert(frame_mean(f1) > 100);
	ck_assert(h.camera->capture(f2, 1000).is_ok());
	ck_assert_uint_gt(f2.sequence, f1.sequence);
	ck_assert_int_gt(f2.timestamp_ns, f1.timestamp_ns);
	// A wrong-size pattern is refused; standby makes the projector dark.
	ck_assert_int_eq(static_cast<int>(h.display->show(flat(800, 600, 0), 100, shown).code()),
			 static_cast<int>(Error::BadInput));
	ck_assert(h.projector->open().is_ok());
	ck_assert(h.projector->standby(true).is_ok());
	ck_assert(h.camera->capture(f1, 1000).is_ok());
	ck_assert(frame_mean(f1) < 10);
	ProjectorInfo pi;
	ck_assert(h.projector->info(pi).is_ok());
}
END_TEST

START_TEST(test_faults_frames)
{
	sim::FaultConfig f;
	int64_t shown;
	Frame fr, fr2;
	// Every frame dropped: the capture times out.
	f.drop_rate = 1;
	Head h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	ck_assert_int_eq(static_cast<int>(h.camera->capture(fr, 80).code()), static_cast<int>(Error::Timeout));
	// Half dropped: sequence numbers skip.
	f.drop_rate = 0.5;
	h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	uint64_t prev = 0, gaps = 0;
	for (int i = 0; i < 10; i++) {
		ck_assert(h.camera->capture(fr, 2000).is_ok());
		if (i > 0)
			gaps += fr.sequence - prev - 1;
		prev = fr.sequence;
	}
	ck_assert_uint_gt(gaps, 2);
	// Duplicated: the same frame again.
	f = sim::FaultConfig();
	f.duplicate_rate = 1;
	h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	ck_assert(h.camera->capture(fr, 1000).is_ok());
	ck_assert(h.camera->capture(fr2, 1000).is_ok());
	ck_assert_uint_eq(fr.sequence, fr2.sequence);
	ck_assert_ptr_eq(fr.data, fr2.data);
	// Late: beyond the wait a timeout, within it a delay.
	f = sim::FaultConfig();
	f.late_rate = 1;
	f.late_ms = 100;
	h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	ck_assert_int_eq(static_cast<int>(h.camera->capture(fr, 50).code()), static_cast<int>(Error::Timeout));
	int64_t t0 = mono_ns();
	ck_assert(h.camera->capture(fr, 1000).is_ok());
	ck_assert_int_ge(mono_ns() - t0, 100000000);
	// Stale: exposed before the last pattern went on, so it shows the previous one.
	f = sim::FaultConfig();
	f.stale_rate = 1;
	h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 0), 100, shown).is_ok());
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	ck_assert(h.camera->capture(fr, 1000).is_ok());
	ck_assert_int_lt(fr.timestamp_ns, shown);
	ck_assert(frame_mean(fr) < 20);
	// Exposure drift: +10 % per frame.
	f = sim::FaultConfig();
	f.exposure_drift = 0.1;
	h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 128), 100, shown).is_ok());
	double m[3];
	for (double &x : m) {
		ck_assert(h.camera->capture(fr, 1000).is_ok());
		x = frame_mean(fr);
	}
	ck_assert_msg(std::abs(m[1] / m[0] - 1.1) < 0.02 && std::abs(m[2] / m[0] - 1.2) < 0.03, "%f %f %f", m[0], m[1],
		      m[2]);
	// Saturation.
	f = sim::FaultConfig();
	f.saturate_rate = 1;
	h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	ck_assert(h.camera->capture(fr, 1000).is_ok());
	cv::Mat img(int(fr.height), int(fr.width), CV_8UC3, const_cast<uint8_t *>(fr.data), fr.stride);
	ck_assert(cv::countNonZero(img.reshape(1) == 255) > 0.5 * img.total() * 3);
}
END_TEST

START_TEST(test_faults_trigger_usb)
{
	sim::FaultConfig f;
	int64_t shown, edge, edge2;
	f.trigger_miss_rate = 1;
	Head h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	ck_assert_int_eq(static_cast<int>(h.trigger->wait_edge(30, edge).code()), static_cast<int>(Error::Timeout));
	f = sim::FaultConfig();
	f.trigger_double_rate = 1;
	f.trigger_double_us = 500;
	h = head_with(f);
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	ck_assert(h.trigger->wait_edge(100, edge).is_ok());
	ck_assert(h.trigger->wait_edge(100, edge2).is_ok());
	ck_assert_int_eq(edge, shown);
	ck_assert_int_eq(edge2 - edge, 500000);
	// flush() discards edges already past.
	ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
	usleep(2000);
	ck_assert(h.trigger->flush().is_ok());
	ck_assert_int_eq(static_cast<int>(h.trigger->wait_edge(20, edge).code()), static_cast<int>(Error::Timeout));
	f = sim::FaultConfig();
	f.trigger_jitter_us = 50;
	h = head_with(f);
	double worst = 0;
	int moved = 0;
	for (int i = 0; i < 8; i++) {
		ck_assert(h.display->show(flat(1024, 768, 255), 100, shown).is_ok());
		ck_assert(h.trigger->wait_edge(100, edge).is_ok());
		worst = std::max(worst, std::abs(double(edge - shown)));
		moved += edge != shown;
	}
	ck_assert_int_ge(moved, 7);
	ck_assert(worst < 400000); // 8 sigma
	// USB: open fails; or half the calls fail, the same ones for the same seed.
	f = sim::FaultConfig();
	f.usb_open_fails = true;
	h = head_with(f);
	ck_assert_int_eq(static_cast<int>(h.projector->open().code()), static_cast<int>(Error::Device));
	f = sim::FaultConfig();
	f.usb_error_rate = 0.5;
	std::string pattern[2];
	for (int run = 0; run < 2; run++) {
		h = head_with(f, 11);
		while (!h.projector->open().is_ok())
			pattern[run] += 'o';
		ProjectorInfo pi;
		for (int i = 0; i < 20; i++)
			pattern[run] += h.projector->info(pi).is_ok() ? '1' : '0';
	}
	ck_assert_str_eq(pattern[0].c_str(), pattern[1].c_str());
	ck_assert(pattern[0].find('0') != std::string::npos && pattern[0].find('1') != std::string::npos);
}
END_TEST

START_TEST(test_faults_file)
{
	char dir[] = "/tmp/check_sim_XXXXXX";
	ck_assert_ptr_nonnull(mkdtemp(dir));
	std::string p = std::string(dir) + "/f.yaml";
	std::ofstream(p) << "%YAML:1.0\n---\ndrop_rate: 0.25\ntrigger_jitter_us: 20\nusb_open_fails: true\n";
	sim::FaultConfig f;
	ck_assert(sim::load_faults(p, f).is_ok());
	ck_assert(f.drop_rate == 0.25 && f.trigger_jitter_us == 20 && f.usb_open_fails && f.any());
	std::ofstream(p) << "%YAML:1.0\n---\ndrop_rate: 2\n";
	ck_assert_int_eq(static_cast<int>(sim::load_faults(p, f).code()), static_cast<int>(Error::BadInput));
}
END_TEST

// --- metrics -----------------------------------------------------------------

START_TEST(test_metrics)
{
	cv::Mat truth(2, 5, CV_32F, cv::Scalar(10)), h(2, 5, CV_32F), ls(2, 5, CV_8U, cv::Scalar(255));
	float e[10] = {0.1f, -0.1f, 0.2f, 2.0f, NAN, 0, 0, 0, 0, 0};
	for (int i = 0; i < 10; i++)
		h.at<float>(i / 5, i % 5) = 10 + e[i];
	ls.at<uint8_t>(1, 4) = 0;          // not lit: does not count...
	h.at<float>(1, 4) = 50;           // ...but a height there is "outside"
	HeightErrors r;
	ck_assert(height_errors(h, truth, ls, r).is_ok());
	ck_assert_int_eq(r.lit_seen, 9);
	ck_assert_int_eq(r.valid, 8);
	ck_assert_int_eq(r.outside, 1);
	ck_assert_double_eq_tol(r.mean_mm, 2.2 / 8, 1e-6);
	ck_assert_double_eq_tol(r.mean_abs_mm, 2.4 / 8, 1e-6);
	ck_assert_double_eq_tol(r.rms_mm, std::sqrt((0.01 + 0.01 + 0.04 + 4) / 8), 1e-6);
	ck_assert_double_eq_tol(r.max_mm, 2.0, 1e-6);
	ck_assert_double_eq_tol(r.p95_mm, 2.0, 1e-6);
	ck_assert_double_eq_tol(r.coverage, 8.0 / 9, 1e-12);
	ck_assert_double_eq_tol(r.gross_rate, 1.0 / 8, 1e-12);
	cv::Mat mask(2, 5, CV_8U, cv::Scalar(0));
	mask.at<uint8_t>(0, 0) = 1;
	ck_assert(height_errors(h, truth, ls, r, mask).is_ok());
	ck_assert_int_eq(r.valid, 1);
	ck_assert_double_eq_tol(r.mean_mm, 0.1, 1e-6);
	ck_assert(!height_errors(h(cv::Rect(0, 0, 4, 2)), truth, ls, r).is_ok());
}
END_TEST

static Suite *sim_suite()
{
	Suite *s = suite_create("sim");
	TCase *g = tcase_create("geometry");
	tcase_set_timeout(g, 60);
	tcase_add_test(g, test_scenes_load);
	tcase_add_test(g, test_plane_height);
	tcase_add_test(g, test_projector_column_analytic);
	tcase_add_test(g, test_column_convention_radiometry);
	tcase_add_test(g, test_shadows);
	tcase_add_test(g, test_objects_heights);
	tcase_add_test(g, test_mesh_ply);
	suite_add_tcase(s, g);
	TCase *d = tcase_create("determinism");
	tcase_set_timeout(d, 60);
	tcase_add_test(d, test_determinism);
	tcase_add_test(d, test_speed);
	suite_add_tcase(s, d);
	TCase *b = tcase_create("board");
	tcase_set_timeout(b, 60);
	tcase_add_test(b, test_board_basic);
	tcase_add_test(b, test_faults_frames);
	tcase_add_test(b, test_faults_trigger_usb);
	tcase_add_test(b, test_faults_file);
	suite_add_tcase(s, b);
	TCase *m = tcase_create("metrics");
	tcase_add_test(m, test_metrics);
	suite_add_tcase(s, m);
	return s;
}

int main()
{
	SRunner *r = srunner_create(sim_suite());
	srunner_run_all(r, CK_NORMAL);
	int failed = srunner_ntests_failed(r);
	srunner_free(r);
	return failed == 0 ? 0 : 1;
}
