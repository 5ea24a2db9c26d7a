// fringe calibrate: the guided calibration (reference plane, optional
// compensation, targets of known height, model fit) into one calibration file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/calibrate.hpp"
#include "calib/camera_calib.hpp"
#include "calib_common.hpp"
#include "io/atomic_file.hpp"
#include "boards.hpp"
#include "cli.hpp"
#include "io/image_file.hpp"
#include "core/json.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"(usage: fringe calibrate --reference SCENE|IMAGE [--targets LIST] [--objects LIST] --out FILE
       fringe calibrate --convert OLD --out NEW

Calibrates the head: photographs the bare reference plane (camera-side period,
hue centres of the colours, reference phase), optionally runs the phase-error
compensation on it, then photographs each target of known height and fits the
phase-to-height model. Every capture is checked (saturation, brightness,
contrast, coverage) before it is accepted. Writes one calibration file.

On the simulated head each target is a scene file; from recorded frames each
target is an image file (PNG/PPM/JPG) taken with the pattern given by
--pattern (and --profile if compensated).

options:
  --reference SCENE|IMAGE   the bare plane (sim: platform/sim/scenes/plane_0.yaml)
  --targets LIST            planes at known heights: FILE=HEIGHT_MM[,FILE=HEIGHT_MM...]
  --objects LIST            objects of known height on the plane (e.g. a gauge block), same form
  --model auto|per-pixel|geometric   auto: per-pixel with >= 2 planes, else geometric
  --volume ZMIN,ZMAX        the measurement volume in mm above the reference plane: heights
                            outside are not valid (default: the targets' range widened on each
                            side by 1.5 times that range, at least 10 mm; 0..40 mm: -60,100)
  --compensate N            run the compensation loop first, at most N iterations (default 0: off;
                            on recorded frames only the camera-side table can be fitted, and it is
                            fitted without asking when the phase error is above 0.5 % of 2 pi)
  --strict                  fail (exit 6) when the reference plane's phase error stays above 0.3 %
  --profile FILE            use a compensated profile from `fringe compensate`
  --pattern FILE            pattern description (default: the default pattern at the projector size)
  --camera FILE             the camera file of `fringe calibrate-camera` (OpenCV YAML with the
                            plane pose): x, y of the points; without one the calibration gives
                            heights only
  --camera-scene SCENE      sim only: take the true camera model from this scene file
  --projector-views LIST    calibrate the projector from views of the chessboard held under it
                            (needs the camera: --camera, or --camera-scene): VIEW[,VIEW...], each a
                            sim scene (platform/sim/scenes/projector/), LIT+PATTERN (two images: the
                            board lit white by the projector, then under the pattern) or, on a real
                            head, a label; the geometric model is then built from the fitted
                            projector, and compared with the per-pixel model on the target planes
  --board-size CxR          the chessboard of --projector-views: inner corners (default 9x6)
  --square MM               and the side of one square (default 8)
  --report DIR              with --projector-views: write DIR/projector_residuals.png (each
                            corner's coding-position residual of the projector fit, in the image)
  --verify SCENE            sim: measure this scene afterwards and report the height error
  --wait SECONDS            interactive: before each capture wait for Enter (at most SECONDS;
                            default 600 on a real head)
  --board rpi [--config F]  calibrate the real head: each target in --targets/--objects is then a
                            label (NAME=HEIGHT_MM) and you place it when asked
  --seed N                  simulated camera noise seed (default 1)
  --camera-scale F          simulated camera resolution factor, 0.25..1 (default 1)
  --colour-stage on|off     the decoder's colour stage for coloured surfaces (default on; it
                            leaves white and grey surfaces as they decode without it)
  --out FILE                the calibration file: compact binary (name it *.fcal; 5 to 6 bytes
                            per pixel, loads about 8 times faster), or YAML text when FILE ends
                            in .yaml or .yml (about 20 bytes per pixel); the same heights
  --convert OLD             no calibration: load the calibration file OLD (either form) and write
                            it to --out (YAML to compact; a compact file holds no a, b for YAML)

example:
  fringe calibrate --reference platform/sim/scenes/plane_0.yaml \
    --targets platform/sim/scenes/plane_10.yaml=10,platform/sim/scenes/plane_20.yaml=20,platform/sim/scenes/plane_30.yaml=30 \
    --compensate 10 --verify platform/sim/scenes/gauge_block.yaml --out out/calib.fcal
  fringe calibrate --convert old/calib.yaml --out calib.fcal
)";

bool is_image(const std::string &p)
{
	size_t d = p.rfind('.');
	std::string e = d == std::string::npos ? "" : p.substr(d + 1);
	for (auto &c : e)
		c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
	return e == "png" || e == "ppm" || e == "jpg" || e == "jpeg" || e == "bmp" || e == "tif" || e == "tiff";
}

Status parse_list(const std::string &text, const char *opt, std::vector<std::pair<std::string, double>> &out)
{
	std::stringstream ss(text);
	std::string item;
	while (std::getline(ss, item, ',')) {
		size_t eq = item.rfind('=');
		if (eq == std::string::npos || eq == 0)
			return {Error::Usage, std::string("--") + opt + ": '" + item + "' is not FILE=HEIGHT_MM"};
		char *end = nullptr;
		double h = std::strtod(item.c_str() + eq + 1, &end);
		if (*end != '\0' || !std::isfinite(h) || h == 0)
			return {Error::Usage, std::string("--") + opt + ": '" + item + "' needs a non-zero height in mm"};
		out.emplace_back(item.substr(0, eq), h);
	}
	return Status::ok();
}

// A recorded frame: the same image whatever is projected.
calib::Capture file_capture(const std::string &path)
{
	return [path](const RgbImage &, cv::Mat &frame) -> Status { return read_frame(path, frame); };
}

struct Sources {
	std::unique_ptr<cli::Board> real; // --board rpi: every target is captured on this head
	calib::Capture real_capture;
	bool sim = false;
	std::shared_ptr<sim::Scene> first; // the reference scene (camera, projector)
	double scale = 1;
	uint64_t seed = 1;
};

Status step_for(Sources &b, const std::string &file, calib::CalibrateStep &st)
{
	if (b.real) { // the user places the target named `file`; the prompt says which
		st.capture = b.real_capture;
		return Status::ok();
	}
	if (is_image(file)) {
		st.capture = file_capture(file);
		return Status::ok();
	}
	auto sc = std::make_shared<sim::Scene>();
	Status s = sim::load_scene(file, *sc);
	if (!s)
		return s;
	sim_scale_camera(*sc, b.scale);
	st.capture = sim_capture(sc, b.seed);
	b.seed += 1000;
	if (!b.first)
		b.first = sc;
	b.sim = true;
	return Status::ok();
}

// Height error of a calibrated scan of a sim scene against its ground truth.
struct Verify {
	long pixels = 0;
	double mean = 0, mae = 0, rms = 0;
	long top_pixels = 0;
	long top_gross = 0;               // of them, off by more than 1 mm (fringe order errors)
	double top_mean = 0, top_rms = 0; // the highest object's top face (e.g. a gauge block), without gross errors
	double lateral_rms = 0;           // x, y of the points vs the ground-truth surface point
};

// x, y of the points against the true surface points, RMS mm, after the
// best rotation about z and shift (the plane frame of a calibrated camera is
// where the board lay: its origin and direction are the user's choice).
double lateral_rms(const std::vector<Eigen::Vector2d> &p, const std::vector<Eigen::Vector2d> &q)
{
	if (p.empty())
		return 0;
	Eigen::Vector2d mp = Eigen::Vector2d::Zero(), mq = Eigen::Vector2d::Zero();
	for (size_t i = 0; i < p.size(); i++) {
		mp += p[i];
		mq += q[i];
	}
	mp /= double(p.size());
	mq /= double(q.size());
	double sc = 0, ss = 0; // q rotated by a onto p: maximise cos a sc + sin a ss
	for (size_t i = 0; i < p.size(); i++) {
		Eigen::Vector2d a = p[i] - mp, b = q[i] - mq;
		sc += a.x() * b.x() + a.y() * b.y();
		ss += a.y() * b.x() - a.x() * b.y();
	}
	const double ang = std::atan2(ss, sc), c = std::cos(ang), s = std::sin(ang);
	double e2 = 0;
	for (size_t i = 0; i < p.size(); i++) {
		Eigen::Vector2d b = q[i] - mq;
		Eigen::Vector2d d = p[i] - mp - Eigen::Vector2d(c * b.x() - s * b.y(), s * b.x() + c * b.y());
		e2 += d.squaredNorm();
	}
	return std::sqrt(e2 / double(p.size()));
}

Status verify(const calib::Calibration &cal, const std::string &file, double scale, Verify &v)
{
	sim::Scene sc;
	Status s = sim::load_scene(file, sc);
	if (!s)
		return s;
	sim_scale_camera(sc, scale);
	RgbImage img;
	if (!(s = calib::render_pattern(cal.pattern, cal.profile, img)))
		return s;
	ScanResult r;
	sim::GroundTruth gt;
	if (!(s = sim::render(sc, img, 777, r.frame, &gt)))
		return s;
	cv::Mat phase;
	if (!(s = calib::decode_frame(cal, r.frame, r.decode, phase)) || !(s = calib::apply(cal, r)))
		return s;
	// The top face: pixels of the highest object at its median upper height.
	float top = -1e9f;
	uint8_t top_obj = 0;
	for (int y = 0; y < gt.height_mm.rows; y++)
		for (int x = 0; x < gt.height_mm.cols; x++) {
			float g = gt.height_mm.at<float>(y, x);
			if (std::isfinite(g) && g > top) {
				top = g;
				top_obj = gt.object.at<uint8_t>(y, x);
			}
		}
	std::vector<float> up;
	for (int y = 0; y < gt.height_mm.rows; y++)
		for (int x = 0; x < gt.height_mm.cols; x++) {
			float g = gt.height_mm.at<float>(y, x);
			if (gt.object.at<uint8_t>(y, x) == top_obj && g >= 0.5f * top)
				up.push_back(g);
		}
	if (!up.empty()) {
		std::nth_element(up.begin(), up.begin() + long(up.size() / 2), up.end());
		top = up[up.size() / 2];
	}
	double s1 = 0, sa = 0, s2 = 0, t1 = 0, t2 = 0;
	std::vector<Eigen::Vector2d> pts, truth;
	for (int y = 0; y < gt.height_mm.rows; y++)
		for (int x = 0; x < gt.height_mm.cols; x++) {
			float g = gt.height_mm.at<float>(y, x), m = r.height_mm.at<float>(y, x);
			if (!std::isfinite(g) || !std::isfinite(m) || !gt.lit_seen.at<uint8_t>(y, x))
				continue;
			double e = m - g;
			v.pixels++;
			s1 += e;
			sa += std::abs(e);
			s2 += e * e;
			if (top > 1 && std::abs(g - top) < 0.01 && gt.object.at<uint8_t>(y, x) == top_obj) {
				v.top_pixels++;
				if (std::abs(e) > 1.0) {
					v.top_gross++;
				} else {
					t1 += e;
					t2 += e * e;
				}
			}
			Eigen::Vector3d X; // the true surface point, through the scene's own camera
			cv::Vec3f p = r.points.at<cv::Vec3f>(y, x);
			if (std::isfinite(p[0]) && sc.camera.point_at_height(x, y, g, X)) {
				pts.emplace_back(p[0], p[1]);
				truth.emplace_back(X.x(), X.y());
			}
		}
	if (v.pixels) {
		v.mean = s1 / v.pixels;
		v.mae = sa / v.pixels;
		v.rms = std::sqrt(s2 / v.pixels);
	}
	v.lateral_rms = lateral_rms(pts, truth);
	if (v.top_pixels > v.top_gross) {
		v.top_mean = t1 / (v.top_pixels - v.top_gross);
		v.top_rms = std::sqrt(t2 / (v.top_pixels - v.top_gross));
	}
	return Status::ok();
}

// The fitted projector against the simulator's: the true projector is
// carried into the calibration's plane frame through the cameras (true
// camera in the sim world, calibrated camera in the plane frame), so the
// comparison is of the projector relative to the camera. The centre's
// error is its distance from the fitted line of centres (its position along
// that line is not observable from coding positions).
struct ProjectorTruth {
	bool known = false;
	double f_px = 0, c_px = 0, f_error_percent = 0, c_error_px = 0;
	double centre_error_mm = 0, rotation_error_deg = 0, true_tilt_deg = 0;
};

ProjectorTruth projector_truth(const sim::Scene &sc, const calib::Calibration &cal)
{
	ProjectorTruth t;
	const calib::ProjectorModel &p = cal.projector;
	const CameraModel &ct = sc.camera, &cf = cal.camera;
	if (!p.fitted || !cf.valid())
		return t;
	// X_world = M (X_plane - C_f) + C_t with M = R_t^T R_f.
	const Eigen::Matrix3d M = ct.R.transpose() * cf.R;
	const Eigen::Matrix3d Rp = sc.projector.R * M;
	const Eigen::Vector3d Cp = M.transpose() * (sc.projector.C - ct.C) + cf.C;
	const int ax = p.coding_axis, other = ax ? 0 : 1;
	t.f_px = ax ? sc.projector.fy : sc.projector.fx;
	t.c_px = ax ? sc.projector.cy : sc.projector.cx;
	t.f_error_percent = 100 * (p.f_px / t.f_px - 1);
	t.c_error_px = p.c_px - t.c_px;
	const Eigen::Vector3d dir = p.R.row(other).transpose(), d = Cp - p.C;
	t.centre_error_mm = (d - d.dot(dir) * dir).norm();
	Eigen::AngleAxisd e(p.R * Rp.transpose());
	t.rotation_error_deg = std::abs(e.angle()) * 180 / M_PI;
	t.true_tilt_deg = std::acos(std::clamp(-Rp(2, 2), -1.0, 1.0)) * 180 / M_PI;
	t.known = true;
	return t;
}

// The projector fit per corner, in the camera image: a disc at each corner
// of every view, coloured by its coding-position residual (blue negative,
// red positive, full at +-0.1 projector px), over a dark image.
cv::Mat projector_picture(const calib::Calibration &cal, const std::vector<calib::ProjectorView> &views)
{
	cv::Mat img(int(cal.camera.height), int(cal.camera.width), CV_8UC3, cv::Scalar(30, 30, 30));
	for (const auto &v : views)
		for (size_t i = 0; i < v.px.size() && i < v.code_residual.size(); i++) {
			const double e = std::clamp(v.code_residual[i] / 0.1, -1.0, 1.0);
			const cv::Scalar col = e < 0 ? cv::Scalar(255, 255 * (1 + e), 255 * (1 + e))
						     : cv::Scalar(255 * (1 - e), 255 * (1 - e), 255);
			cv::circle(img, v.px[i], 6, col, -1, cv::LINE_AA);
		}
	char t[200];
	std::snprintf(t, sizeof t, "projector %s residual per corner, %d views, RMS %.3f px (blue -0.1, white 0, red +0.1)",
		      cal.projector.coding_axis ? "row" : "column", cal.projector.views, cal.projector.rms_px);
	cv::putText(img, t, cv::Point(10, 30), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 2);
	return img;
}

// --convert OLD --out NEW: the same calibration in NEW's form.
Status convert(const Args &a)
{
	Status s = a.only({"convert", "out"});
	if (!s)
		return s;
	if (!a.has("out"))
		return {Error::Usage, "--convert needs --out NEW (see fringe calibrate --help)"};
	calib::Calibration cal;
	const std::string out = a.str("out"), out_dir = out.substr(0, out.rfind('/') + 1);
	if (!(s = calib::load(a.str("convert"), cal)) || (!out_dir.empty() && !(s = ensure_dir(out_dir))) ||
	    !(s = calib::save(cal, out)))
		return s;
	info(a, "calibrate: converted " + a.str("convert") + " to " + out + " (" +
			(calib::is_yaml_name(out) ? "YAML" : "compact") + ")");
	if (a.json) {
		Json j;
		j.begin_object().str("file", out).str("converted_from", a.str("convert"));
		j.str("form", calib::is_yaml_name(out) ? "yaml" : "compact").end_object();
		std::printf("%s\n", j.text().c_str());
	}
	return Status::ok();
}

Status run(const Args &a)
{
	if (a.has("convert"))
		return convert(a);
	Status s = a.only({"reference", "targets", "objects", "model", "compensate", "profile", "pattern", "camera-scene",
			   "camera", "verify", "wait", "seed", "camera-scale", "out", "board", "config", "volume", "strict",
			   "colour-stage", "projector-views", "board-size", "square", "report"});
	if (!s)
		return s;
	long iters, seed;
	double scale, wait_s;
	if (!(s = a.integer("compensate", 0, 0, 100, iters)) || !(s = a.integer("seed", 1, 0, 1L << 40, seed)) ||
	    !(s = a.num("camera-scale", 1.0, 0.25, 1.0, scale)) || !(s = a.num("wait", 0, 0, 3600, wait_s)))
		return s;
	if (!a.has("reference") || !a.has("out"))
		return {Error::Usage, "--reference and --out are required (see fringe calibrate --help)"};
	const std::string model = a.str("model", "auto");
	calib::CalibrateOptions opt;
	if (model == "per-pixel")
		opt.model = calib::ModelType::PerPixel;
	else if (model == "geometric")
		opt.model = calib::ModelType::Geometric;
	else if (model != "auto")
		return {Error::Usage, "--model is auto, per-pixel or geometric"};
	if (a.has("volume")) {
		const std::string v = a.str("volume");
		char *end = nullptr;
		double lo = std::strtod(v.c_str(), &end), hi = 0;
		bool ok = end && end != v.c_str() && *end == ',';
		if (ok) {
			const char *p2 = end + 1;
			hi = std::strtod(p2, &end);
			ok = end != p2 && *end == '\0';
		}
		if (!ok || !std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi) || lo < -10000 || hi > 10000)
			return {Error::Usage, "--volume: '" + v + "' is not ZMIN,ZMAX in mm with ZMIN < ZMAX"};
		opt.volume_mm[0] = lo;
		opt.volume_mm[1] = hi;
	}
	const std::string stage = a.str("colour-stage", "on");
	if (stage != "on" && stage != "off")
		return {Error::Usage, "--colour-stage is on or off"};
	std::vector<std::pair<std::string, double>> planes, objects;
	if (a.has("targets") && !(s = parse_list(a.str("targets"), "targets", planes)))
		return s;
	if (a.has("objects") && !(s = parse_list(a.str("objects"), "objects", objects)))
		return s;
	if (planes.empty() && objects.empty())
		return {Error::Usage, "give the targets of known height: --targets and/or --objects"};

	Sources board;
	board.scale = scale;
	board.seed = static_cast<uint64_t>(seed);
	if (a.str("board", "sim") != "sim") { // a real head: targets are labels, the user places each
		board.real = std::make_unique<cli::Board>();
		if (!(s = open_board(a, *board.real)))
			return s;
		board.real_capture = calib::head_capture(board.real->head);
		if (wait_s <= 0)
			wait_s = 600;
	}
	calib::CalibrateStep ref;
	ref.target.name = a.str("reference");
	if (!(s = step_for(board, ref.target.name, ref)))
		return s;
	std::vector<calib::CalibrateStep> steps;
	for (auto *list : {&planes, &objects})
		for (const auto &p : *list) {
			calib::CalibrateStep st;
			st.target.name = p.first;
			st.target.height_mm = p.second;
			st.target.plane = list == &planes;
			if (!(s = step_for(board, p.first, st)))
				return s;
			steps.push_back(st);
		}
	// Camera and projector.
	CameraModel camera;
	uint32_t pw = 1024, ph = 768, cw = 0, chh = 0;
	if (board.first) {
		camera = board.first->camera;
		pw = board.first->projector.width;
		ph = board.first->projector.height;
	}
	if (a.has("camera-scene")) {
		sim::Scene sc;
		if (!(s = sim::load_scene(a.str("camera-scene"), sc)))
			return s;
		sim_scale_camera(sc, scale);
		camera = sc.camera;
		pw = sc.projector.width;
		ph = sc.projector.height;
	}
	if (a.has("camera")) {
		if (a.has("camera-scene"))
			return {Error::Usage, "--camera and --camera-scene exclude each other"};
		if (!(s = calib::load_camera_file(a.str("camera"), camera)))
			return s;
	}
	if (board.real) {
		Head &h = board.real->head;
		if (!a.has("camera"))
			camera = h.camera_model;
		pw = h.display->width();
		ph = h.display->height();
		cw = h.camera_config.width;
		chh = h.camera_config.height;
		if (!cw || !chh)
			return {Error::Usage, "board " + board.real->name + ": set the camera size in the board file "
					      "(the calibration is made for one frame size)"};
	} else if (board.sim) {
		cw = board.first->camera.width;
		chh = board.first->camera.height;
	} else {
		cv::Mat f0;
		RgbImage none;
		if (!(s = ref.capture(none, f0)))
			return s;
		cw = static_cast<uint32_t>(f0.cols);
		chh = static_cast<uint32_t>(f0.rows);
	}
	if (camera.present() && (camera.width != cw || camera.height != chh))
		return {Error::Calibration, "the camera model is for " + std::to_string(camera.width) + "x" +
						    std::to_string(camera.height) + " frames, these are " +
						    std::to_string(cw) + "x" + std::to_string(chh)};
	// The projector's board views.
	if (a.has("projector-views")) {
		if (!(s = parse_board_spec(a, opt.board.board)))
			return s;
		std::stringstream ss(a.str("projector-views"));
		std::string item;
		while (std::getline(ss, item, ',')) {
			if (item.empty())
				continue;
			calib::ProjectorStep st;
			st.name = item;
			size_t plus = item.find('+');
			if (board.real) {
				st.capture = board.real_capture;
			} else if (plus != std::string::npos) {
				const std::string lit = item.substr(0, plus), fr = item.substr(plus + 1);
				if (!is_image(lit) || !is_image(fr))
					return {Error::Usage, "--projector-views: '" + item + "' is not LIT+PATTERN (two image files)"};
				st.capture = [lit, fr](const RgbImage &p, cv::Mat &frame) -> Status {
					bool white = !p.rgb.empty() &&
						     std::all_of(p.rgb.begin(), p.rgb.end(), [](uint8_t x) { return x == 255; });
					return read_frame(white ? lit : fr, frame);
				};
			} else {
				auto sc = std::make_shared<sim::Scene>();
				if (!(s = sim::load_scene(item, *sc)))
					return s;
				sim_scale_camera(*sc, scale);
				st.capture = sim_capture(sc, board.seed);
				board.seed += 1000;
			}
			opt.projector_views.push_back(st);
		}
		if (opt.projector_views.empty())
			return {Error::Usage, "--projector-views needs at least one view"};
	}
	auto pat = std::make_unique<fringe_pattern>();
	if (!(s = load_or_default_pattern(a, pw, ph, *pat)))
		return s;
	if (a.has("profile") && !(s = calib::load_profile(a.str("profile"), *pat, opt.profile, opt.phase_corr)))
		return s;
	opt.compensate = iters > 0;
	opt.comp.max_iterations = static_cast<int>(iters);
	opt.recorded = !board.real && !board.sim;
	opt.strict = a.has("strict");
	if (opt.recorded && iters > 0) {
		info(a, "--compensate on recorded frames: a recorded frame does not change with the projected pattern, "
			"so only the camera-side correction table is fitted (to pre-distort the pattern, run "
			"`fringe compensate` on the head)");
		opt.comp.max_iterations = 0;
	}
	opt.attempts = wait_s > 0 ? 3 : 1;
	opt.prompt = [&](const std::string &m) { return wait_enter(a, wait_s, m); };
	opt.log = [&](const std::string &m) { info(a, m); };
	if (iters > 0)
		info(a, "compensation: iteration   MAPE %    std %    MXAPE %");
	opt.on_iteration = [&](const calib::IterationReport &r) {
		info(a, "              " + fmt(r.iteration, 0, 9) + "  " + fmt(r.error.mape_percent, 3, 7) + "  " +
				fmt(r.error.std_percent, 3, 7) + "  " + fmt(r.error.mxape_percent, 3, 8));
	};

	calib::Calibration cal;
	calib::CalibrateReport rep;
	if (!(s = calib::calibrate(*pat, camera, cw, chh, ref, steps, opt, cal, rep)))
		return s;
	cal.colour_stage = stage == "on";
	if (cal.projector.fitted && a.has("report")) {
		const std::string d = a.str("report");
		if (!(s = ensure_dir(d)) ||
		    !(s = write_png(d + "/projector_residuals.png", projector_picture(cal, rep.projector_views))))
			return s;
	}
	// The file's folder is created if missing, as every command's --out is.
	const std::string out = a.str("out"), out_dir = out.substr(0, out.rfind('/') + 1);
	if ((!out_dir.empty() && !(s = ensure_dir(out_dir))) || !(s = calib::save(cal, out)))
		return s;

	// Report.
	info(a, "reference plane: " + std::string(cal.reference.compact ? "compact projective model" : "per-pixel map") +
			" (model residual " + fmt(cal.reference.model_rms_percent, 3) + " % of 2 pi RMS); phase error " +
			fmt(rep.reference_error.mape_percent, 3) + " % (std " + fmt(rep.reference_error.std_percent, 3) +
			" %)");
	std::string hues;
	for (int i = 0; i < cal.k; i++)
		hues += (i ? ", " : "") + fmt(rep.setup.hue_shift_deg[i], 1);
	info(a, "hue centres moved by " + hues + " deg from the nominal colours");
	const auto &mx = cal.colour_mix.m;
	if (!cal.colour_mix.measured)
		info(a, "colour stage off: " + rep.setup.colour_mix_skipped);
	else
		info(a, "colour mixing (camera R, G, B rows): " + fmt(mx[0][0], 3) + " " + fmt(mx[0][1], 3) + " " + fmt(mx[0][2], 3) +
			" / " + fmt(mx[1][0], 3) + " " + fmt(mx[1][1], 3) + " " + fmt(mx[1][2], 3) + " / " + fmt(mx[2][0], 3) +
			" " + fmt(mx[2][1], 3) + " " + fmt(mx[2][2], 3) + "; colour stage " + stage);
	const calib::FitReport &f = rep.fit;
	if (f.geometric_ok)
		info(a, "geometric: h_p " + fmt(f.geometric.h_p, 2) + " mm, h_c " + fmt(f.geometric.h_c, 2) + " mm" +
				(f.geometric.h_c_fitted ? "" : " (from the camera model)") + ", q " +
				fmt(f.geometric.q, 2) + " mm, u = " + fmt(f.geometric.u0, 5) + " + " +
				fmt(f.geometric.u1, 6) + " phi; reference vs linear projector " +
				fmt(100 * f.geometric.ref_fit_rms_fringes, 3) + " % RMS");
	else
		info(a, "geometric: not fitted (" + f.geometric_error + ")");
	if (f.per_pixel_ok) {
		std::string r;
		for (size_t i = 0; i < f.per_pixel.plane_rms_mm.size(); i++)
			r += (i ? ", " : "") + fmt(f.per_pixel.plane_rms_mm[i], 4);
		info(a, "per-pixel: residual per plane " + r + " mm RMS (all " + fmt(f.per_pixel.rms_mm, 4) + " mm, " +
				std::to_string(f.per_pixel.pixels) + " pixels, " + std::to_string(f.per_pixel.rejected) +
				" samples rejected)" +
				(f.filled_from_geometric ? "; " + std::to_string(f.filled_from_geometric) +
								   " pixels not seen on every plane use the geometric model"
							 : std::string()));
	} else {
		info(a, "per-pixel: not fitted (" + f.per_pixel_error + ")");
	}
	const calib::ProjectorModel &pm = cal.projector;
	ProjectorTruth pt;
	if (pm.fitted) {
		const char *ax = pm.coding_axis ? "row" : "column";
		info(a, "projector: " + std::to_string(pm.views) + " board views, " + std::to_string(pm.corners) +
				" corners, " + ax + " residual " + fmt(pm.rms_px, 3) + " px RMS; f " + fmt(pm.f_px, 2) +
				" px, c " + fmt(pm.c_px, 2) + " px; centre (" + fmt(pm.C.x(), 2) + ", " + fmt(pm.C.y(), 2) +
				", " + fmt(pm.C.z(), 2) + ") mm; axis tilted " + fmt(pm.tilt_deg(), 3) +
				" deg from the plane normal");
		if (board.first)
			pt = projector_truth(*board.first, cal);
		if (pt.known)
			info(a, "projector vs the simulator: f " + fmt(pt.f_error_percent, 4) + " %, c " + fmt(pt.c_error_px, 3) +
					" px, centre " + fmt(pt.centre_error_mm, 3) + " mm off its line, rotation " +
					fmt(pt.rotation_error_deg, 4) + " deg, tilt " + fmt(pm.tilt_deg(), 4) + " deg (true " +
					fmt(pt.true_tilt_deg, 4) + ")");
	}
	if (f.geometric_ok && f.per_pixel_ok)
		info(a, "geometric" + std::string(f.geometric_from_projector ? " (from the projector)" : "") +
				" vs per-pixel on the target planes: " + fmt(f.geometric_vs_per_pixel_mm, 4) + " mm RMS");
	info(a, "measurement volume " + fmt(cal.volume_mm[0], 1) + " .. " + fmt(cal.volume_mm[1], 1) +
			" mm above the reference plane" + (a.has("volume") ? " (--volume)" : " (from the targets)") +
			": heights outside are not valid");
	info(a, "calibrate: model " + std::string(calib::model_name(cal.model)) + ", " +
			std::to_string(cal.height_valid) + " pixels, wrote " + a.str("out"));
	Verify v;
	bool verified = false;
	if (a.has("verify")) {
		if (!(s = verify(cal, a.str("verify"), scale, v)))
			return s.context("verify");
		verified = true;
		info(a, "verify " + a.str("verify") + ": mean " + fmt(v.mean, 4) + " mm, mean abs " + fmt(v.mae, 4) +
				" mm, RMS " + fmt(v.rms, 4) + " mm over " + std::to_string(v.pixels) +
				" pixels; " +
				(v.top_pixels > v.top_gross
					 ? "top face (" + std::to_string(v.top_pixels) + " px, " + std::to_string(v.top_gross) +
						   " off by > 1 mm) mean " + fmt(v.top_mean, 4) + " mm, RMS " + fmt(v.top_rms, 4) + " mm"
					 : "top face: NO valid pixel (" + std::to_string(v.top_gross) + " off by > 1 mm)") +
				"; lateral RMS " + fmt(v.lateral_rms, 4) + " mm");
	}
	if (a.json) {
		Json j;
		j.begin_object().str("file", a.str("out")).str("model", calib::model_name(cal.model));
		j.num("camera_period_px", rep.setup.period_px);
		j.boolean("reference_compact", cal.reference.compact).num("reference_model_rms_percent",
									cal.reference.model_rms_percent);
		j.num("reference_mape_percent", rep.reference_error.mape_percent);
		j.num("reference_std_percent", rep.reference_error.std_percent);
		j.num("reference_mxape_percent", rep.reference_error.mxape_percent);
		j.boolean("auto_phase_corr", rep.auto_corr);
		if (rep.auto_corr)
			j.num("mape_before_phase_corr_percent", rep.error_before_corr);
		if (!rep.advice.empty())
			j.str("advice", rep.advice);
		j.begin_array("volume_mm").num(nullptr, cal.volume_mm[0]).num(nullptr, cal.volume_mm[1]).end_array();
		if (rep.compensated) {
			j.begin_array("iterations");
			for (const auto &r : rep.comp.iterations)
				j.begin_object()
					.integer("iteration", r.iteration)
					.num("mape_percent", r.error.mape_percent)
					.num("std_percent", r.error.std_percent)
					.num("mxape_percent", r.error.mxape_percent)
					.end_object();
			j.end_array();
		}
		if (f.geometric_ok) {
			j.begin_object("geometric").num("h_p_mm", f.geometric.h_p).num("h_c_mm", f.geometric.h_c);
			j.num("q_mm", f.geometric.q).boolean("h_c_fitted", f.geometric.h_c_fitted);
			j.begin_array("target_rms_mm");
			for (double x : f.geometric.target_rms_mm)
				j.num(nullptr, x);
			j.end_array().end_object();
		}
		if (f.geometric_ok && f.per_pixel_ok)
			j.num("geometric_vs_per_pixel_mm", f.geometric_vs_per_pixel_mm);
		if (pm.fitted) {
			j.begin_object("projector").integer("views", pm.views).integer("corners", pm.corners);
			j.num("rms_px", pm.rms_px).num("f_px", pm.f_px).num("c_px", pm.c_px);
			j.begin_array("centre_mm").num(nullptr, pm.C.x()).num(nullptr, pm.C.y()).num(nullptr, pm.C.z()).end_array();
			j.num("tilt_deg", pm.tilt_deg());
			if (pt.known)
				j.begin_object("sim_truth")
					.num("f_px", pt.f_px)
					.num("c_px", pt.c_px)
					.num("f_error_percent", pt.f_error_percent)
					.num("c_error_px", pt.c_error_px)
					.num("centre_error_mm", pt.centre_error_mm)
					.num("rotation_error_deg", pt.rotation_error_deg)
					.num("tilt_deg", pt.true_tilt_deg)
					.end_object();
			j.end_object();
		}
		if (f.per_pixel_ok) {
			j.begin_object("per_pixel").num("rms_mm", f.per_pixel.rms_mm).begin_array("plane_rms_mm");
			for (double x : f.per_pixel.plane_rms_mm)
				j.num(nullptr, x);
			j.end_array().end_object();
		}
		if (verified)
			j.begin_object("verify")
				.num("mean_mm", v.mean)
				.num("mae_mm", v.mae)
				.num("rms_mm", v.rms)
				.num("top_mean_mm", v.top_mean)
				.num("top_rms_mm", v.top_rms)
				.num("lateral_rms_mm", v.lateral_rms)
				.integer("pixels", v.pixels)
				.integer("top_pixels", v.top_pixels)
				.integer("top_gross", v.top_gross)
				.end_object();
		j.end_object();
		std::printf("%s\n", j.text().c_str());
	}
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("calibrate", "calibrate the head: reference plane, targets of known height, height model", kUsage, run);

} // namespace fringe::cli
