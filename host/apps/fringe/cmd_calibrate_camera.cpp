// fringe calibrate-camera: the camera's intrinsics and distortion from views
// of a chessboard, and its pose over the reference plane from one view of
// the board lying on it, into an OpenCV camera YAML file.
#include <cmath>
#include <memory>
#include <cstdio>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/camera_calib.hpp"
#include "boards.hpp"
#include "calib_common.hpp"
#include "cli.hpp"
#include "core/json.hpp"
#include "io/image_file.hpp"
#include "platform/sim/render.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"usage(usage: fringe calibrate-camera --views LIST --plane VIEW --out FILE [options]
       fringe calibrate-camera --board sim|rpi --out FILE [options]

Calibrates the camera from views of a printed chessboard: finds the inner
corners to sub-pixel precision in every view, fits the intrinsics and the
distortion (k1, k2, p1, p2, k3) with OpenCV's calibrateCamera, reports the
reprojection error per view and overall and which regions of the image still
lack corners, then solves the pose of the camera over the reference plane
from VIEW, the board lying flat on the plane. Writes an OpenCV calibration
YAML file (image_width, image_height, camera_matrix, distortion_coefficients)
with plane_R and plane_t (X_cam = plane_R X_plane + plane_t, mm) for
`fringe calibrate --camera FILE`.

A view is an image file (PNG, JPEG, TIFF, PPM, BMP: any camera), or on the
simulated head a scene file rendered with the projector dark
(platform/sim/scenes/camera/). A view without the board, blurred or
saturated, too few views, or views all parallel to the image: an error
naming the image, exit 6, and no file is written (--skip-bad leaves such
views out instead and names them).

With --board the head takes the views (guided capture): for each pose (the
centre, the four corners and edges of the view, tilted left, right, up and
down, turned, near; then the board flat on the plate) it prints what to do,
waits for Enter, takes a frame with the projector white, and says what it
found (corners, blur, the regions of the image still without corners). A
refused view says why and the pose is asked again, at most --attempts times;
then exit 6 and no file. When stdin is not a terminal it does not wait.

options:
  --views LIST          views of the board held at different tilts and places: FILE[,FILE...]
  --plane VIEW          the board lying flat on the reference plane
  --board-size CxR      inner corners per row and column (default 9x6)
  --square MM           side of one square, measured on the print (default 8)
  --thickness MM        the board's thickness: its face above the plane (default 3)
  --min-views N         fewest usable views (default 5)
  --distortion auto|full  auto (default): k1, k2, and p1, p2, k3 only where each lowers the
                        reprojection RMS by 5 %; full: all five
  --skip-bad            leave out views where the board is not found, instead of failing
  --report DIR          write corners.png (the corners found on the plane view) and
                        residuals.png (the reprojection error of every corner, magnified)
  --seed N              simulated camera noise seed (default 1)
  --out FILE            the camera file (YAML)

guided capture (--board):
  --board sim|rpi       the head: rpi the real head, sim the simulated head
  --config FILE         rpi: the board file (default $FRINGE_RPI_CONFIG or /etc/fringe/rpi.conf)
  --scene LIST          sim: the scene shown at each pose, one per pose, the plane last
                        (e.g. platform/sim/scenes/camera/board_NN.yaml, board_plane.yaml)
  --poses N             the first N poses (5..15, default 15)
  --attempts N          tries per pose before giving up (default 3)
  --wait SECONDS        wait at most this long for each Enter (default 600 on rpi, 0 on sim)
  --light LEVEL         the projector's level while the views are taken, 0..255
                        (default 255: white; 0: dark, the room light only)
  --save-views DIR      keep the accepted views (view_NN.png, plane.png) to rerun from files

example:
  fringe calibrate-camera --views "$(ls platform/sim/scenes/camera/board_[0-9]*.yaml | paste -sd,)" \
    --plane platform/sim/scenes/camera/board_plane.yaml --out out/camera.yaml
  fringe calibrate-camera --board rpi --square 7.98 --save-views camviews --out camera.yaml
)usage";

bool is_scene(const std::string &p)
{
	size_t d = p.rfind('.');
	std::string e = d == std::string::npos ? "" : p.substr(d + 1);
	return e == "yaml" || e == "yml";
}

// An image file, or a sim scene rendered with the projector dark.
Status load_view(const std::string &path, uint64_t seed, cv::Mat &bgr)
{
	if (!is_scene(path))
		return read_frame(path, bgr);
	sim::Scene sc;
	Status s = sim::load_scene(path, sc);
	if (!s)
		return s;
	RgbImage dark;
	dark.width = sc.projector.width;
	dark.height = sc.projector.height;
	dark.rgb.assign(size_t(dark.width) * dark.height * 3, 0);
	return sim::render(sc, dark, seed, bgr, nullptr);
}

std::vector<std::string> split(const std::string &s)
{
	std::vector<std::string> out;
	std::stringstream ss(s);
	std::string item;
	while (std::getline(ss, item, ','))
		if (!item.empty())
			out.push_back(item);
	return out;
}

// The corners on the view (OpenCV's drawing: rows in colours, first corner marked).
cv::Mat corners_picture(const cv::Mat &bgr, const calib::BoardView &v, const calib::BoardSpec &b)
{
	cv::Mat img = bgr.clone();
	cv::drawChessboardCorners(img, cv::Size(b.cols, b.rows), v.corners, true);
	return img;
}

// Every corner's reprojection error as a line from the corner, magnified,
// coloured by size (green 0 .. red >= 0.3 px), on a dark copy of the image.
cv::Mat residual_picture(const cv::Size &size, const calib::CameraCalibReport &rep, double gain)
{
	cv::Mat img(size, CV_8UC3, cv::Scalar(30, 30, 30));
	for (const auto &v : rep.views)
		for (size_t i = 0; i < v.corners.size() && i < v.residual.size(); i++) {
			const cv::Point2f &c = v.corners[i], &r = v.residual[i];
			double m = std::min(1.0, std::hypot(r.x, r.y) / 0.3);
			cv::Scalar col(0, 255 * (1 - m), 255 * m);
			cv::line(img, c, c + r * static_cast<float>(gain), col, 1, cv::LINE_AA);
			cv::circle(img, c, 1, cv::Scalar(200, 200, 200), -1);
		}
	char t[160];
	std::snprintf(t, sizeof t, "reprojection error x%.0f, %zu views, RMS %.3f px (green 0, red >= 0.3 px)", gain,
		      rep.views.size(), rep.rms_px);
	cv::putText(img, t, cv::Point(10, 30), cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(255, 255, 255), 2);
	return img;
}

// What the views of one run are: the views, the plane view and its image,
// the image size, the views refused (named).
struct Views {
	std::vector<calib::BoardView> views;
	std::vector<std::string> rejected;
	calib::BoardView plane;
	cv::Mat plane_img;
	cv::Size size;
};

Status check_size(const std::string &name, const cv::Mat &img, cv::Size &size)
{
	if (size.area() == 0)
		size = img.size();
	if (img.size() != size)
		return {Error::Calibration, "calibrate-camera: " + name + ": " + std::to_string(img.cols) + "x" +
						    std::to_string(img.rows) + ", the first view is " +
						    std::to_string(size.width) + "x" + std::to_string(size.height)};
	return Status::ok();
}

// --views LIST --plane VIEW: the views from files (or sim scenes).
Status views_from_files(const Args &a, const calib::CameraCalibOptions &opt, uint64_t seed, Views &out)
{
	for (const char *k : {"views", "plane"})
		if (!a.has(k) || a.str(k).empty())
			return {Error::Usage, std::string("--") + k + " is required (see fringe calibrate-camera --help)"};
	const std::vector<std::string> files = split(a.str("views"));
	if (files.empty())
		return {Error::Usage, "--views needs at least one file"};
	const bool skip = a.has("skip-bad");
	auto take = [&](const std::string &f, calib::BoardView &v, cv::Mat *keep) -> Status {
		cv::Mat img;
		Status r = load_view(f, seed++, img);
		if (!r || !(r = check_size(f, img, out.size)))
			return r;
		if (keep)
			*keep = img;
		return calib::find_board(img, f, opt, v);
	};
	for (size_t i = 0; i < files.size(); i++) {
		progress(a, "calibrate-camera: view " + std::to_string(i + 1) + " of " + std::to_string(files.size()));
		calib::BoardView v;
		Status r = take(files[i], v, nullptr);
		if (!r && !(skip && r.code() == Error::Calibration))
			return r;
		if (!r) {
			info(a, "  rejected: " + r.message());
			out.rejected.push_back(files[i]);
			continue;
		}
		out.views.push_back(v);
	}
	Status s = calib::enough_views(out.views.size(), opt);
	if (!s)
		return s;
	if (!(s = take(a.str("plane"), out.plane, &out.plane_img)))
		return s.context("the plane view");
	return Status::ok();
}

// The guided capture's poses: the board held at each (the corners, the edges,
// tilted four ways, turned, near), then lying on the plate.
struct Pose {
	const char *name, *say;
};
const Pose kPoses[] = {
	{"centre", "hold the board in the centre of the view, facing the camera, tilted about 15 deg"},
	{"top left", "hold the board in the top-left corner of the view, tilted about 30 deg towards the centre"},
	{"top right", "hold the board in the top-right corner of the view, tilted about 30 deg towards the centre"},
	{"bottom left", "hold the board in the bottom-left corner of the view, tilted about 30 deg towards the centre"},
	{"bottom right", "hold the board in the bottom-right corner of the view, tilted about 30 deg towards the centre"},
	{"top edge", "hold the board at the top edge of the view, its top edge tilted about 30 deg away"},
	{"bottom edge", "hold the board at the bottom edge of the view, its bottom edge tilted about 30 deg away"},
	{"left edge", "hold the board at the left edge of the view, its left edge tilted about 30 deg away"},
	{"right edge", "hold the board at the right edge of the view, its right edge tilted about 30 deg away"},
	{"tilted left", "hold the board in the centre, its left side about 35 deg further from the camera"},
	{"tilted right", "hold the board in the centre, its right side about 35 deg further from the camera"},
	{"tilted up", "hold the board in the centre, its top side about 35 deg further from the camera"},
	{"tilted down", "hold the board in the centre, its bottom side about 35 deg further from the camera"},
	{"turned", "hold the board in the centre, turned 45 deg in its own plane and tilted about 25 deg"},
	{"near", "hold the board in the centre, as close to the camera as stays sharp and whole in view, tilted 20 deg"},
};
const Pose kPlanePose = {"flat on the plate", "place the board flat on the plate, in the middle of the view, printed side up"};
constexpr int kNumPoses = int(sizeof kPoses / sizeof kPoses[0]);

// find_board's message without its command prefix.
std::string why(const Status &s)
{
	const std::string p = "calibrate-camera: ", m = s.message();
	return m.compare(0, p.size(), p) == 0 ? m.substr(p.size()) : m;
}

// --board sim|rpi: the guided capture. Each pose: the instruction, Enter (or
// --wait's limit; none when stdin is not a terminal), a frame with the
// projector white, the board found or the reason it was refused and the pose
// asked again (at most --attempts times, then Error::Calibration).
Status views_from_head(const Args &a, const calib::CameraCalibOptions &opt, Views &out)
{
	long npose, attempts, light;
	double wait_s;
	Status s;
	if (!(s = a.integer("poses", kNumPoses, 5, kNumPoses, npose)) || !(s = a.integer("attempts", 3, 1, 100, attempts)) ||
	    !(s = a.num("wait", 0, 0, 3600, wait_s)) || !(s = a.integer("light", 255, 0, 255, light)))
		return s;
	const bool sim = a.str("board", "sim") == "sim";
	std::vector<std::string> scenes; // sim: the scene shown at each pose, the last the plane
	if (sim) {
		scenes = split(a.str("scene"));
		if (scenes.size() != size_t(npose) + 1)
			return {Error::Usage, "--board sim: --scene needs " + std::to_string(npose + 1) +
						      " scenes, one per pose and the plane last (got " +
						      std::to_string(scenes.size()) + ")"};
	}
	if (!isatty(STDIN_FILENO)) {
		if (a.has("wait"))
			info(a, "calibrate-camera: stdin is not a terminal: --wait ignored, each pose is captured at once");
		else
			info(a, "calibrate-camera: stdin is not a terminal: each pose is captured at once, without waiting");
		wait_s = 0;
	} else if (!a.has("wait")) {
		wait_s = sim ? 0 : 600;
	}
	const std::string save = a.str("save-views");
	if (!save.empty() && !(s = ensure_dir(save)))
		return s;
	std::string saved_views;

	std::unique_ptr<Board> board;
	for (int p = 0; p <= npose; p++) {
		const bool plane = p == npose;
		const Pose &pose = plane ? kPlanePose : kPoses[p];
		if (!board || sim) { // the sim shows each pose's scene on its own head
			if (board && board->head.camera)
				board->head.camera->stop();
			board = std::make_unique<Board>();
			if (!(s = open_board(a, *board, sim ? scenes[size_t(p)] : "", uint64_t(p) * 1000)))
				return s;
			Head &h = board->head;
			if (!h.display || !h.camera)
				return {Error::Device, "board " + board->name + ": no display or no camera"};
			if (!(s = h.camera->start(h.camera_config)))
				return s.context("board " + board->name + ": starting the camera");
		}
		Head &h = board->head;
		RgbImage white;
		white.width = h.display->width();
		white.height = h.display->height();
		white.rgb.assign(size_t(white.width) * white.height * 3, static_cast<uint8_t>(light));
		const calib::Capture capture = calib::head_capture(h);
		const std::string label = plane ? "the plane view" : "pose " + std::to_string(p + 1) + " of " +
									     std::to_string(npose) + " (" + pose.name + ")";
		const std::string file_name = plane ? "plane.png" : "view_" + std::string(p < 9 ? "0" : "") +
									     std::to_string(p + 1) + ".png";
		calib::BoardView v;
		cv::Mat img;
		Status found;
		for (long t = 1; t <= attempts; t++) {
			if (!(s = wait_enter(a, wait_s, label + ": " + pose.say)))
				return s.context(label);
			if (!(s = capture(white, img)))
				return s.context(label);
			if (!(s = check_size(label, img, out.size)))
				return s;
			if ((found = calib::find_board(img, label, opt, v)))
				break;
			info(a, "  refused: " + why(found) +
					(t < attempts ? " (attempt " + std::to_string(t) + " of " + std::to_string(attempts) +
								  "; again)"
						      : ""));
		}
		if (!found)
			return {Error::Calibration, label + ": the board was not found in " + std::to_string(attempts) +
							    " attempts (last: " + why(found) + ")"};
		if (!save.empty()) {
			if (!(s = write_png(save + "/" + file_name, img)))
				return s;
			if (!plane)
				saved_views += (saved_views.empty() ? "" : ",") + save + "/" + file_name;
		}
		v.name = plane ? "the plane view" : std::string("pose ") + std::to_string(p + 1) + " (" + pose.name + ")";
		if (plane) {
			out.plane = v;
			out.plane_img = img;
			info(a, "  board found on the plate: " + std::to_string(v.corners.size()) + " corners, blur " +
					fmt(v.blur_px, 2) + " px");
			break;
		}
		out.views.push_back(v);
		std::string missing;
		for (const auto &u : calib::uncovered_regions(out.views, out.size, opt))
			missing += (missing.empty() ? "" : ", ") + u;
		info(a, "  board found: " + std::to_string(v.corners.size()) + " corners, blur " + fmt(v.blur_px, 2) +
				" px; coverage now: " + (missing.empty() ? "every region" : "no corners yet in the " + missing));
	}
	if (board && board->head.camera)
		board->head.camera->stop();
	if (!save.empty())
		info(a, "calibrate-camera: views saved; to run again from them: fringe calibrate-camera --views " +
				saved_views + " --plane " + save + "/plane.png ...");
	return Status::ok();
}

Status run(const Args &a)
{
	std::vector<std::string> keys = {"views", "plane", "board-size", "square", "thickness", "min-views", "skip-bad",
					 "report", "seed", "out", "distortion", "wait", "attempts", "poses", "save-views", "light"};
	for (const auto &k : board_option_keys())
		if (k != "seed")
			keys.push_back(k);
	Status s = a.only(keys);
	if (!s)
		return s;
	if (!a.has("out") || a.str("out").empty())
		return {Error::Usage, "--out is required (see fringe calibrate-camera --help)"};
	const bool guided = a.has("board");
	if (guided && (a.has("views") || a.has("plane") || a.has("skip-bad")))
		return {Error::Usage, "--views, --plane and --skip-bad are for views from files; --board captures them"};
	if (!guided)
		for (const char *k : {"wait", "attempts", "poses", "save-views", "light", "scene", "faults", "config"})
			if (a.has(k))
				return {Error::Usage, std::string("--") + k + " is for the guided capture (--board sim|rpi)"};
	calib::CameraCalibOptions opt;
	long minv, seed;
	if (!(s = parse_board_spec(a, opt.board)) || !(s = a.num("thickness", 3, 0, 100, opt.board.thickness_mm)) ||
	    !(s = a.integer("min-views", 5, 3, 1000, minv)) || !(s = a.integer("seed", 1, 0, 1L << 40, seed)))
		return s;
	opt.min_views = static_cast<int>(minv);
	const std::string dm = a.str("distortion", "auto");
	if (dm != "auto" && dm != "full")
		return {Error::Usage, "--distortion is auto or full"};
	opt.full_distortion = dm == "full";

	Views in;
	if (!(s = guided ? views_from_head(a, opt, in) : views_from_files(a, opt, uint64_t(seed), in)))
		return s;
	const std::vector<calib::BoardView> &views = in.views;
	const std::vector<std::string> &rejected = in.rejected;
	const calib::BoardView &pv = in.plane;
	const cv::Mat &plane_img = in.plane_img;
	const cv::Size size = in.size;
	CameraModel cam;
	calib::CameraCalibReport rep;
	if (!(s = calib::calibrate_camera(views, pv, size, opt, cam, rep)))
		return s;
	if (a.has("report")) {
		const std::string d = a.str("report");
		if (!(s = ensure_dir(d)) || !(s = write_png(d + "/corners.png", corners_picture(plane_img, pv, opt.board))) ||
		    !(s = write_png(d + "/residuals.png", residual_picture(size, rep, 200))))
			return s;
	}
	if (!(s = calib::save_camera_file(a.str("out"), cam, &rep)))
		return s;

	info(a, "calibrate-camera: " + std::to_string(views.size()) + " views, reprojection RMS " + fmt(rep.rms_px, 3) +
			" px");
	for (const auto &v : rep.views)
		verbose(a, "  " + v.name + ": RMS " + fmt(v.rms_px, 3) + " px, tilt " + fmt(v.tilt_deg, 1) + " deg, blur " +
				   fmt(v.blur_px, 2) + " px");
	info(a, "  fx " + fmt(cam.fx, 2) + ", fy " + fmt(cam.fy, 2) + ", cx " + fmt(cam.cx, 2) + ", cy " + fmt(cam.cy, 2) +
			" px; k1 " + fmt(cam.k1, 4) + ", k2 " + fmt(cam.k2, 4) + ", p1 " + fmt(cam.p1, 5) + ", p2 " +
			fmt(cam.p2, 5) + ", k3 " + fmt(cam.k3, 4) + " (fitted: " + rep.distortion_terms + ")");
	info(a, "  plane: camera " + fmt(rep.camera_height_mm, 2) + " mm above it, plane view RMS " +
			fmt(rep.plane_rms_px, 3) + " px");
	if (!rep.uncovered.empty()) {
		std::string r;
		for (const auto &u : rep.uncovered)
			r += (r.empty() ? "" : ", ") + u;
		info(a, "  coverage: no corners yet in the " + r + " of the image: add views with the board there");
	}
	info(a, "calibrate-camera: wrote " + a.str("out"));
	if (a.json) {
		Json j;
		j.begin_object().str("file", a.str("out")).integer("views", long(views.size()));
		j.num("rms_px", rep.rms_px).num("plane_rms_px", rep.plane_rms_px);
		j.integer("width", cam.width).integer("height", cam.height);
		j.num("fx", cam.fx).num("fy", cam.fy).num("cx", cam.cx).num("cy", cam.cy);
		j.str("distortion_terms", rep.distortion_terms).num("k1", cam.k1).num("k2", cam.k2).num("p1", cam.p1).num("p2", cam.p2).num("k3", cam.k3);
		j.num("camera_height_mm", rep.camera_height_mm);
		j.begin_array("per_view");
		for (const auto &v : rep.views)
			j.begin_object().str("view", v.name).num("rms_px", v.rms_px).num("tilt_deg", v.tilt_deg).end_object();
		j.end_array().begin_array("rejected");
		for (const auto &r : rejected)
			j.str(nullptr, r);
		j.end_array().begin_array("uncovered");
		for (const auto &u : rep.uncovered)
			j.str(nullptr, u);
		j.end_array();
		sim::Scene truth; // the simulator's own camera, when the plane view is a scene
		const std::string ts = guided ? (a.str("board") == "sim" ? split(a.str("scene")).back() : "") : a.str("plane");
		if (is_scene(ts) && sim::load_scene(ts, truth).is_ok()) {
			const CameraModel &t = truth.camera;
			j.begin_object("sim_truth").num("fx", t.fx).num("fy", t.fy).num("cx", t.cx).num("cy", t.cy);
			j.num("focal_error_percent", 100 * std::max(std::abs(cam.fx / t.fx - 1), std::abs(cam.fy / t.fy - 1)));
			j.num("principal_point_error_px", std::hypot(cam.cx - t.cx, cam.cy - t.cy));
			j.num("camera_height_error_mm", cam.C.z() - t.C.z()).end_object();
		}
		j.end_object();
		std::printf("%s\n", j.text().c_str());
	}
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("calibrate-camera", "calibrate the camera from chessboard views: intrinsics, distortion, plane pose",
	       kUsage, run);

} // namespace fringe::cli
