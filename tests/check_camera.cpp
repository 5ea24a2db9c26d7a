// Camera calibration: the camera model's distortion and checks, textured
// board scenes of the simulator, corner finding and its refusals, the
// calibration against the simulator's true camera, and the camera file.
// Runs from tests/, so scenes are ../platform/sim/scenes.
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/camera_calib.hpp"
#include "calib/projector_calib.hpp"
#include "platform/sim/render.hpp"

// Last: check.h defines macros (fail) that clash with the standard library.
#include <check.h>

using namespace fringe;

static const std::string kCam = "../platform/sim/scenes/camera/";

static sim::Scene scene(const std::string &file)
{
	sim::Scene sc;
	Status s = sim::load_scene(kCam + file, sc);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	return sc;
}

// The scene under a dark projector (room light only), as calibrate-camera renders it.
static cv::Mat render_dark(const sim::Scene &sc, uint64_t seed)
{
	RgbImage dark;
	dark.width = sc.projector.width;
	dark.height = sc.projector.height;
	dark.rgb.assign(size_t(dark.width) * dark.height * 3, 0);
	cv::Mat f;
	Status s = sim::render(sc, dark, seed, f, nullptr);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	return f;
}

static std::string board_file(int i)
{
	char b[32];
	std::snprintf(b, sizeof b, "board_%02d.yaml", i);
	return b;
}

// rays() (interleaved, stopping at an exact fixed point) gives the bits of
// the plain 20-step iteration the camera model always used, at every pixel
// of a distorted camera, in lanes of any width.
START_TEST(test_rays_equal_the_plain_iteration)
{
	CameraModel c;
	c.width = 320, c.height = 240, c.fx = 1000, c.fy = 1003, c.cx = 161.5, c.cy = 118.2;
	c.k1 = -0.1, c.k2 = 0.05, c.k3 = -0.02, c.p1 = 0.001, c.p2 = -0.0015;
	c.C = Eigen::Vector3d(10, 20, 600);
	c.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
	long early = 0;
	for (uint32_t v = 0; v < c.height; v++)
		for (uint32_t u0 = 0; u0 < c.width; u0 += CameraModel::kRayLanes) {
			double u[CameraModel::kRayLanes];
			Eigen::Vector3d got[CameraModel::kRayLanes];
			const int n = (u0 / CameraModel::kRayLanes) % CameraModel::kRayLanes + 1; // 1 .. 8 lanes
			for (int l = 0; l < n; l++)
				u[l] = u0 + l;
			c.rays(u, v, n, got);
			for (int l = 0; l < n; l++) {
				const double xd = (u[l] - c.cx) / c.fx, yd = (v - c.cy) / c.fy;
				double x = xd, y = yd;
				int fixed_at = 20;
				for (int i = 0; i < 20; i++) {
					double r2 = x * x + y * y;
					double f = 1.0 + c.k1 * r2 + c.k2 * r2 * r2 + c.k3 * r2 * r2 * r2;
					double tx = 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x);
					double ty = c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y;
					const double px = x, py = y;
					x = (xd - tx) / f;
					y = (yd - ty) / f;
					if (fixed_at == 20 && x == px && y == py)
						fixed_at = i;
				}
				early += fixed_at < 19;
				Eigen::Vector3d d = c.R.transpose() * Eigen::Vector3d(x, y, 1.0);
				d = d.normalized();
				ck_assert_msg(std::memcmp(d.data(), got[l].data(), sizeof(double) * 3) == 0 &&
						      std::memcmp(d.data(), c.ray(u[l], v).data(), sizeof(double) * 3) == 0,
					      "ray of pixel (%g, %u) differs", u[l], v);
			}
		}
	ck_assert(early > 1000); // the early stop is exercised
}
END_TEST

START_TEST(test_distortion_roundtrip)
{
	CameraModel c;
	c.width = 1280, c.height = 960, c.fx = 4000, c.fy = 4010, c.cx = 640, c.cy = 480;
	c.k1 = -0.1, c.k2 = 0.05, c.k3 = -0.02, c.p1 = 0.001, c.p2 = -0.0015;
	for (double x = -0.2; x <= 0.2; x += 0.05)
		for (double y = -0.15; y <= 0.15; y += 0.05) {
			double xd, yd, xu, yu;
			c.distort(x, y, xd, yd);
			c.undistort(xd, yd, xu, yu);
			ck_assert_msg(std::abs(xu - x) < 1e-12 && std::abs(yu - y) < 1e-12, "undistort(distort(%g, %g))", x, y);
		}
	// project and ray agree with OpenCV's projectPoints for the same model.
	c.C = Eigen::Vector3d(10, 20, 600);
	c.R = Eigen::Vector3d(1, -1, -1).asDiagonal(); // looking straight down
	std::vector<cv::Point3f> X{{30, 40, 0}, {-50, 70, 12}, {80, -20, 5}};
	cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
	cv::Mat d = (cv::Mat_<double>(1, 5) << c.k1, c.k2, c.p1, c.p2, c.k3);
	cv::Mat R = (cv::Mat_<double>(3, 3) << 1, 0, 0, 0, -1, 0, 0, 0, -1), rv;
	cv::Rodrigues(R, rv);
	Eigen::Vector3d t = -c.R * c.C;
	cv::Mat tv = (cv::Mat_<double>(3, 1) << t(0), t(1), t(2));
	std::vector<cv::Point2f> uv;
	cv::projectPoints(X, rv, tv, K, d, uv);
	for (size_t i = 0; i < X.size(); i++) {
		double u, v;
		ck_assert(c.project(Eigen::Vector3d(X[i].x, X[i].y, X[i].z), u, v));
		ck_assert_msg(std::abs(u - uv[i].x) < 1e-3 && std::abs(v - uv[i].y) < 1e-3, "project vs OpenCV: %g %g / %g %g",
			      u, v, uv[i].x, uv[i].y);
		Eigen::Vector3d P;
		ck_assert(c.point_at_height(u, v, X[i].z, P));
		ck_assert_msg((P - Eigen::Vector3d(X[i].x, X[i].y, X[i].z)).norm() < 1e-6, "ray back to the point");
	}
}
END_TEST

START_TEST(test_model_check)
{
	sim::Scene sc = scene("board_room.yaml");
	ck_assert(sc.camera.check("rig").is_ok());
	struct Case {
		const char *what;
		void (*spoil)(CameraModel &);
		const char *says;
	} cases[] = {
		{"fx = 0", [](CameraModel &m) { m.fx = 0; }, "focal length"},
		{"fy < 0", [](CameraModel &m) { m.fy = -5; }, "focal length"},
		{"R = 0", [](CameraModel &m) { m.R.setZero(); }, "not a rotation"},
		{"R mirrored", [](CameraModel &m) { m.R.row(0) *= -1; }, "not a rotation"},
		{"NaN k1", [](CameraModel &m) { m.k1 = NAN; }, "non-finite"},
		{"inf C", [](CameraModel &m) { m.C.x() = INFINITY; }, "non-finite"},
		{"below the plane", [](CameraModel &m) { m.C.z() = -600; }, "not above the plane"},
		{"looking up", [](CameraModel &m) { m.R = Eigen::Matrix3d::Identity(); }, "looks away"},
		{"no size", [](CameraModel &m) { m.width = 0; }, "image size"},
	};
	for (const auto &k : cases) {
		CameraModel m = sc.camera;
		k.spoil(m);
		Status s = m.check("cam");
		ck_assert_msg(!s && s.code() == Error::Calibration, "%s accepted", k.what);
		ck_assert_msg(s.message().find(k.says) != std::string::npos, "%s: '%s'", k.what, s.message().c_str());
	}
}
END_TEST

// The textured plate: the corners found lie where the true camera sees the
// board's corners (texture mapping, renderer and detector agree).
START_TEST(test_board_render_truth)
{
	sim::Scene sc = scene("board_plane.yaml");
	cv::Mat f = render_dark(sc, 3);
	calib::CameraCalibOptions opt;
	calib::BoardView v;
	Status s = calib::find_board(f, "board_plane", opt, v);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_int_eq(v.corners.size(), 54);
	// board_plane.yaml: top face centre (12, 64, 3), turned 4 deg; the 9 x 6
	// inner corners are 8 mm apart about that centre.
	const double a = 4 * M_PI / 180;
	const Eigen::Vector3d ex(std::cos(a), std::sin(a), 0), ey(-std::sin(a), std::cos(a), 0);
	double worst = 0, s2 = 0;
	for (const auto &c : v.corners) {
		double best = 1e9;
		for (int j = 0; j < 6; j++)
			for (int i = 0; i < 9; i++) {
				Eigen::Vector3d X = Eigen::Vector3d(12, 64, 3) + (i - 4) * 8.0 * ex + (j - 2.5) * 8.0 * ey;
				double u, w;
				ck_assert(sc.camera.project(X, u, w));
				best = std::min(best, std::hypot(u - c.x, w - c.y));
			}
		worst = std::max(worst, best);
		s2 += best * best;
	}
	std::printf("board truth: corners vs true projections RMS %.4f px, worst %.4f px, blur %.2f px\n",
		    std::sqrt(s2 / 54), worst, v.blur_px);
	ck_assert_msg(worst < 0.15, "a corner %.3f px from the truth", worst);
	ck_assert_msg(v.blur_px > 0.5 && v.blur_px < 2.0, "blur estimate %.2f px", v.blur_px);
}
END_TEST

START_TEST(test_find_board_refusals)
{
	calib::CameraCalibOptions opt;
	calib::BoardView v;
	// No board: the table alone.
	Status s = calib::find_board(render_dark(scene("board_room.yaml"), 1), "table.png", opt, v);
	ck_assert(!s && s.code() == Error::Calibration);
	ck_assert_msg(s.message().find("table.png") != std::string::npos && s.message().find("no 9 x 6") != std::string::npos,
		      "%s", s.message().c_str());
	// A board of another size than asked for.
	sim::Scene sc = scene("board_01.yaml");
	cv::Mat f = render_dark(sc, 1);
	calib::CameraCalibOptions wrong = opt;
	wrong.board.cols = 8;
	wrong.board.rows = 5;
	s = calib::find_board(f, "b01.png", wrong, v);
	ck_assert_msg(!s && s.message().find("no 8 x 5") != std::string::npos, "%s", s.message().c_str());
	// Blurred (a defocus of 4 px on top of the render's) and saturated (3 times the exposure).
	cv::Mat blurred, bright;
	cv::GaussianBlur(f, blurred, cv::Size(), 4.0);
	f.convertTo(bright, CV_8UC3, 3.0);
	s = calib::find_board(blurred, "blurred.png", opt, v);
	ck_assert_msg(!s && s.code() == Error::Calibration && s.message().find("blurred.png") != std::string::npos &&
			      (s.message().find("blurred (") != std::string::npos || s.message().find("no 9 x 6") != std::string::npos),
		      "%s", s.message().c_str());
	s = calib::find_board(bright, "bright.png", opt, v);
	ck_assert_msg(!s && s.message().find("bright.png") != std::string::npos && s.message().find("saturated") != std::string::npos,
		      "%s", s.message().c_str());
	// The sharp, well exposed view passes.
	s = calib::find_board(f, "b01.png", opt, v);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
}
END_TEST

// Exact corners of a known camera: a calibration of views all parallel to
// the image is refused, and too few views are.
START_TEST(test_degenerate_and_few)
{
	calib::CameraCalibOptions opt;
	cv::Mat K = (cv::Mat_<double>(3, 3) << 4000, 0, 640, 0, 4000, 480, 0, 0, 1), d = cv::Mat::zeros(1, 5, CV_64F);
	std::vector<cv::Point3f> obj;
	for (int j = 0; j < 6; j++)
		for (int i = 0; i < 9; i++)
			obj.emplace_back(i * 8.f, j * 8.f, 0.f);
	std::vector<calib::BoardView> views;
	for (int k = 0; k < 8; k++) {
		calib::BoardView v;
		v.name = "flat_" + std::to_string(k) + ".png";
		cv::Mat rv = (cv::Mat_<double>(3, 1) << 0, 0, 0.2 * k), tv = (cv::Mat_<double>(3, 1) << -40 + 5 * k, -25 + 3 * k, 550);
		cv::projectPoints(obj, rv, tv, K, d, v.corners);
		views.push_back(v);
	}
	CameraModel cam;
	calib::CameraCalibReport rep;
	Status s = calib::calibrate_camera(views, views[0], cv::Size(1280, 960), opt, cam, rep);
	ck_assert_msg(!s && s.code() == Error::Calibration && s.message().find("degenerate") != std::string::npos,
		      "%s", s.message().c_str());
	std::vector<calib::BoardView> few(views.begin(), views.begin() + 3);
	s = calib::calibrate_camera(few, views[0], cv::Size(1280, 960), opt, cam, rep);
	ck_assert_msg(!s && s.message().find("3 views") != std::string::npos, "%s", s.message().c_str());
}
END_TEST

// The whole procedure on the simulated head against its true camera.
START_TEST(test_calibrate_against_truth)
{
	calib::CameraCalibOptions opt;
	std::vector<calib::BoardView> views;
	sim::Scene truth = scene("board_plane.yaml");
	for (int i = 1; i <= 15; i++) {
		calib::BoardView v;
		Status s = calib::find_board(render_dark(scene(board_file(i)), 100 + i), board_file(i), opt, v);
		ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
		views.push_back(v);
	}
	calib::BoardView pv;
	Status s = calib::find_board(render_dark(truth, 7), "board_plane.yaml", opt, pv);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	CameraModel cam;
	calib::CameraCalibReport rep;
	s = calib::calibrate_camera(views, pv, cv::Size(1280, 960), opt, cam, rep);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	const CameraModel &t = truth.camera;
	const double fe = 100 * std::max(std::abs(cam.fx / t.fx - 1), std::abs(cam.fy / t.fy - 1));
	const double pe = std::hypot(cam.cx - t.cx, cam.cy - t.cy);
	std::printf("camera calibration: %zu views, RMS %.4f px, fx %.2f fy %.2f (true %.2f): %.4f %%, "
		    "cx %.2f cy %.2f (true %.2f %.2f): %.3f px, k1 %.4f (%.4f) k2 %.4f (%.4f), height %.2f mm (true %.2f)\n",
		    views.size(), rep.rms_px, cam.fx, cam.fy, t.fx, fe, cam.cx, cam.cy, t.cx, t.cy, pe, cam.k1, t.k1, cam.k2,
		    t.k2, cam.C.z(), t.C.z());
	std::fflush(stdout);
	ck_assert_msg(rep.rms_px <= 0.15, "reprojection RMS %.3f px", rep.rms_px);
	ck_assert_msg(fe <= 0.1, "focal length off by %.3f %%", fe);
	// The target (these seeds: 0.39 px; 0.58 px before eight views
	// were moved out to the image's corners).
	ck_assert_msg(pe <= 0.5, "principal point off by %.3f px", pe);
	ck_assert_msg(std::abs(cam.C.z() - t.C.z()) < 1.0, "camera height %.2f mm, true %.2f", cam.C.z(), t.C.z());
	ck_assert_msg(rep.uncovered.empty(), "the shipped views leave %s uncovered", rep.uncovered.front().c_str());
	// The camera file round trip.
	char dir[] = "/tmp/check_camera_XXXXXX";
	ck_assert(mkdtemp(dir));
	const std::string path = std::string(dir) + "/camera.yaml";
	ck_assert(calib::save_camera_file(path, cam, &rep).is_ok());
	CameraModel back;
	s = calib::load_camera_file(path, back);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert(back.width == cam.width && back.height == cam.height);
	for (double e : {back.fx - cam.fx, back.cy - cam.cy, back.k1 - cam.k1, back.p2 - cam.p2, back.k3 - cam.k3,
			 (back.R - cam.R).norm(), (back.C - cam.C).norm()})
		ck_assert_msg(std::abs(e) < 1e-9, "round trip changed a value by %g", e);
	unlink(path.c_str());
	rmdir(dir);
}
END_TEST

// Camera files that fail: each with its own message, Calibration or BadInput.
START_TEST(test_camera_file_refusals)
{
	char dir[] = "/tmp/check_camera_XXXXXX";
	ck_assert(mkdtemp(dir));
	const std::string path = std::string(dir) + "/cam.yaml";
	auto write = [&](const std::string &K, const std::string &R, const std::string &t, const std::string &d) {
		std::ofstream f(path);
		f << "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 960\n"
		  << "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [" << K << "]\n"
		  << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: " << (d.empty() ? 0 : 5)
		  << "\n   dt: d\n   data: [" << d << "]\n"
		  << "plane_R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [" << R << "]\n"
		  << "plane_t: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [" << t << "]\n";
	};
	const std::string K = "4000, 0, 640, 0, 4000, 480, 0, 0, 1", R = "1, 0, 0, 0, -1, 0, 0, 0, -1", t = "0, 0, 600",
			  d = "0.01, 0, 0, 0, 0";
	CameraModel c;
	write(K, R, t, d);
	Status s = calib::load_camera_file(path, c);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert(std::abs(c.C.z() - 600) < 1e-9 && c.k1 == 0.01);
	struct Case {
		std::string K, R, t, d;
		Error code;
		const char *says;
	} cases[] = {
		{"0, 0, 640, 0, 4000, 480, 0, 0, 1", R, t, d, Error::Calibration, "focal length"},
		{K, "0, 0, 0, 0, 0, 0, 0, 0, 0", t, d, Error::Calibration, "not a rotation"},
		{K, R, "0, 0, -600", d, Error::Calibration, "not above the plane"},
		{K, R, t, ".nan, 0, 0, 0, 0", Error::Calibration, "non-finite"},
		{K, R, t, "", Error::BadInput, "distortion_coefficients must be"},
		{"4000, 0, 640, 0, 4000, 480", R, t, d, Error::BadInput, "camera_matrix must be a 3 x 3"},
		{"4000, 1, 640, 0, 4000, 480, 0, 0, 1", R, t, d, Error::Calibration, "[fx 0 cx; 0 fy cy; 0 0 1]"},
	};
	for (const auto &k : cases) {
		write(k.K, k.R, k.t, k.d);
		s = calib::load_camera_file(path, c);
		ck_assert_msg(!s && s.code() == k.code && s.message().find(k.says) != std::string::npos, "'%s' for %s",
			      s.message().c_str(), k.says);
	}
	s = calib::load_camera_file(std::string(dir) + "/none.yaml", c);
	ck_assert(!s && s.code() == Error::NotFound);
	unlink(path.c_str());
	rmdir(dir);
}
END_TEST


// Board corners at a pose (plane frame = the sim world here): the 9 x 6
// grid of 8 mm about centre c, turned by R = Rz Ry Rx of (rx, ry, rz) deg.
static std::vector<Eigen::Vector3d> board_at(const Eigen::Vector3d &c, double rx, double ry, double rz)
{
	const double d = M_PI / 180;
	Eigen::Matrix3d R = (Eigen::AngleAxisd(rz * d, Eigen::Vector3d::UnitZ()) *
			     Eigen::AngleAxisd(ry * d, Eigen::Vector3d::UnitY()) *
			     Eigen::AngleAxisd(rx * d, Eigen::Vector3d::UnitX()))
				    .toRotationMatrix();
	std::vector<Eigen::Vector3d> X;
	for (int j = 0; j < 6; j++)
		for (int i = 0; i < 9; i++)
			X.push_back(c + R * Eigen::Vector3d((i - 4) * 8.0, (j - 2.5) * 8.0, 0));
	return X;
}

// The projector's columns of board views from the rig's true projector
// with 0.05 px of noise, the camera's corners with 0.03 px, and each
// board's pose (X) off by up to 0.3 deg and 0.1 mm as a narrow camera's
// solvePnP gives it: the joint refinement recovers f, c, the rotation and
// the line of centres; without the image corners (X taken as exact) the
// rotation is off. Too few views and parallel boards are refused.
START_TEST(test_projector_fit)
{
	sim::Scene sc = scene("board_room.yaml");
	const sim::Projector &P = sc.projector;
	cv::RNG rng(5);
	struct Pose {
		double x, y, z, rx, ry, rz;
	} poses[] = {{-12, 84, 50, 30, 0, 10}, {56, 83, 50, 0, 30, -15}, {-10, 36, 50, 0, -30, 20},
		     {57, 37, 50, -30, 0, -10}, {27, 59, 60, 35, 20, 0},  {24, 60, 50, -25, -25, 5},
		     {12, 64, 3, 0, 0, 4}};
	auto make = [&](const Pose &p, double pose_error) {
		calib::ProjectorView v;
		v.name = "pose";
		const std::vector<Eigen::Vector3d> X = board_at(Eigen::Vector3d(p.x, p.y, p.z), p.rx, p.ry, p.rz);
		const Eigen::Vector3d axis(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1)),
			shift(rng.gaussian(0.06), rng.gaussian(0.06), rng.gaussian(0.06));
		const Eigen::Matrix3d E = Eigen::AngleAxisd(pose_error * M_PI / 180, axis.normalized()).toRotationMatrix();
		const Eigen::Vector3d c(p.x, p.y, p.z);
		for (const auto &x : X) {
			double u, w, cu, cv;
			ck_assert(P.project(x, u, w) && sc.camera.project(x, cu, cv));
			v.X.push_back(E * (x - c) + c + pose_error / 0.3 * shift);
			v.px.emplace_back(float(cu + rng.gaussian(0.03)), float(cv + rng.gaussian(0.03)));
			v.code_px.push_back(u + rng.gaussian(0.05));
		}
		return v;
	};
	auto error = [&](const calib::ProjectorModel &m, double &centre, double &rot) {
		Eigen::AngleAxisd e(m.R * P.R.transpose());
		const Eigen::Vector3d dir = m.R.row(1).transpose(), d = P.C - m.C;
		centre = (d - d.dot(dir) * dir).norm(), rot = std::abs(e.angle()) * 180 / M_PI;
	};
	std::vector<calib::ProjectorView> views, fixed;
	for (const auto &p : poses)
		views.push_back(make(p, 0.3));
	fixed = views;
	for (auto &v : fixed)
		v.px.clear();
	calib::ProjectorCalibOptions opt;
	calib::ProjectorModel m, mf;
	Status s = calib::fit_projector(fixed, 0, sc.camera, opt, mf);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	s = calib::fit_projector(views, 0, sc.camera, opt, m);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	double centre, rot, centre_f, rot_f;
	error(m, centre, rot);
	error(mf, centre_f, rot_f);
	std::printf("projector fit: f %.3f (true %.1f), c %.3f (true %.2f), centre %.4f mm off its line, rotation "
		    "%.5f deg (poses as given: %.5f deg, centre %.4f mm), tilt %.5f deg, RMS %.4f px\n",
		    m.f_px, P.fx, m.c_px, P.cx, centre, rot, rot_f, centre_f, m.tilt_deg(), m.rms_px);
	std::fflush(stdout);
	ck_assert_msg(std::abs(m.f_px / P.fx - 1) < 5e-4, "f %.3f", m.f_px);
	// c trades against a rotation about the projector's y axis (both shift
	// every column nearly alike over a narrow throw): loosely determined.
	ck_assert_msg(std::abs(m.c_px - P.cx) < 1.5, "c %.3f", m.c_px);
	ck_assert_msg(centre < 0.5 && rot < 0.05 && m.tilt_deg() < 0.05, "centre %.3f mm, rotation %.4f deg", centre, rot);
	ck_assert_msg(rot_f > 2 * rot, "the poses as given: rotation %.4f deg, refined %.4f deg", rot_f, rot);
	ck_assert_msg(m.rms_px < 0.07, "RMS %.3f px", m.rms_px);
	ck_assert(views[0].code_residual.size() == views[0].X.size());
	// Too few views; boards all parallel (one tilt, shifted).
	std::vector<calib::ProjectorView> few(views.begin(), views.begin() + 3);
	s = calib::fit_projector(few, 0, sc.camera, opt, m);
	ck_assert_msg(!s && s.code() == Error::Calibration && s.message().find("at least 4") != std::string::npos, "%s",
		      s.message().c_str());
	std::vector<calib::ProjectorView> flat;
	for (int k = 0; k < 6; k++)
		flat.push_back(make({-20.0 + 10 * k, 40.0 + 8 * k, 30.0 + 5 * k, 20, 0, 0}, 0));
	s = calib::fit_projector(flat, 0, sc.camera, opt, m);
	ck_assert_msg(!s && s.message().find("degenerate") != std::string::npos, "%s", s.message().c_str());
}
END_TEST

// The geometric model built from the true projector and camera gives the
// true height of planes at 10 .. 40 mm (phases computed exactly), and a
// phase map without a decoded board is refused naming the view.
START_TEST(test_geometric_from_projector)
{
	sim::Scene sc = scene("board_room.yaml");
	CameraModel cam = sc.camera; // a quarter of the resolution: the test is of geometry
	cam.width /= 4, cam.height /= 4, cam.fx /= 4, cam.fy /= 4, cam.cx = (cam.cx + 0.5) / 4 - 0.5,
	cam.cy = (cam.cy + 0.5) / 4 - 0.5;
	calib::ProjectorModel p;
	p.fitted = true;
	p.f_px = sc.projector.fx;
	p.c_px = sc.projector.cx;
	p.R = sc.projector.R;
	p.C = sc.projector.C;
	const double period = 16;
	auto phase_at = [&](double h) {
		cv::Mat ph(int(cam.height), int(cam.width), CV_64FC1, cv::Scalar(NAN));
		for (int v = 0; v < ph.rows; v++)
			for (int u = 0; u < ph.cols; u++) {
				Eigen::Vector3d X;
				double c, r;
				if (cam.point_at_height(u, v, h, X) && sc.projector.project(X, c, r) && c >= 0 && c < 1024 &&
				    r >= 0 && r < 768)
					ph.at<double>(v, u) = (c + 0.5) / period;
			}
		return ph;
	};
	cv::Mat ref = phase_at(0), a, b;
	calib::GeometricModel g;
	Status s = calib::geometric_from_projector(p, cam, period, ref, g);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	calib::geometric_ab(g, cam, ref, a, b);
	for (double h : {10.0, 40.0}) {
		cv::Mat ph = phase_at(h);
		double s2 = 0;
		long n = 0;
		for (int v = 0; v < ph.rows; v++)
			for (int u = 0; u < ph.cols; u++) {
				double d = ph.at<double>(v, u) - ref.at<double>(v, u);
				if (std::isfinite(d) && std::isfinite(a.at<double>(v, u))) {
					double e = calib::height_from_ab(a.at<double>(v, u), b.at<double>(v, u), d) - h;
					s2 += e * e;
					n++;
				}
			}
		std::printf("geometric model from the true projector: plane %.0f mm, RMS %.5f mm over %ld px\n", h,
			    std::sqrt(s2 / n), n);
		ck_assert_msg(n > 10000 && std::sqrt(s2 / n) < 0.005, "plane %.0f: RMS %.4f mm", h, std::sqrt(s2 / n));
	}
	ck_assert_msg(g.ref_fit_rms_fringes < 1e-3, "reference vs the projector %.5f fringes", g.ref_fit_rms_fringes);
	// A view whose board has no decoded phase.
	calib::BoardView bv;
	bv.name = "dark_view.png";
	for (int j = 0; j < 6; j++)
		for (int i = 0; i < 9; i++)
			bv.corners.emplace_back(100.f + 8 * i, 80.f + 8 * j);
	calib::ProjectorView pv;
	cv::Mat none(int(cam.height), int(cam.width), CV_64FC1, cv::Scalar(NAN));
	s = calib::projector_view(none, cam, bv, calib::BoardSpec(), period, calib::ProjectorCalibOptions(), pv);
	ck_assert_msg(!s && s.code() == Error::Calibration && s.message().find("dark_view.png") != std::string::npos,
		      "%s", s.message().c_str());
}
END_TEST

static Suite *camera_suite()
{
	Suite *s = suite_create("camera");
	TCase *m = tcase_create("model");
	tcase_add_test(m, test_distortion_roundtrip);
	tcase_add_test(m, test_rays_equal_the_plain_iteration);
	tcase_add_test(m, test_model_check);
	tcase_add_test(m, test_camera_file_refusals);
	tcase_add_test(m, test_degenerate_and_few);
	tcase_add_test(m, test_projector_fit);
	tcase_add_test(m, test_geometric_from_projector);
	suite_add_tcase(s, m);
	// Full-size renders and OpenCV's board search: minutes natively on a
	// loaded 2-core machine, several times that under the sanitizers.
	TCase *b = tcase_create("board");
	tcase_set_timeout(b, 2400);
	tcase_add_test(b, test_board_render_truth);
	tcase_add_test(b, test_find_board_refusals);
	suite_add_tcase(s, b);
	TCase *c = tcase_create("calibration");
	tcase_set_timeout(c, 2400);
	tcase_add_test(c, test_calibrate_against_truth);
	suite_add_tcase(s, c);
	return s;
}

int main()
{
	SRunner *r = srunner_create(camera_suite());
	srunner_run_all(r, CK_NORMAL);
	int failed = srunner_ntests_failed(r);
	srunner_free(r);
	return failed == 0 ? 0 : 1;
}
