// fringe calibrate-camera: the camera's intrinsics and distortion from views
// of a chessboard, and its pose over the reference plane from one view of
// the board lying on it, into an OpenCV camera YAML file.
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/camera_calib.hpp"
#include "calib_common.hpp"
#include "cli.hpp"
#include "core/json.hpp"
#include "io/image_file.hpp"
#include "platform/sim/render.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"usage(usage: fringe calibrate-camera --views LIST --plane VIEW --out FILE [options]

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

example:
  fringe calibrate-camera --views "$(ls platform/sim/scenes/camera/board_[0-9]*.yaml | paste -sd,)" \
    --plane platform/sim/scenes/camera/board_plane.yaml --out out/camera.yaml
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

Status run(const Args &a)
{
	Status s = a.only({"views", "plane", "board-size", "square", "thickness", "min-views", "skip-bad", "report",
			   "seed", "out", "distortion"});
	if (!s)
		return s;
	for (const char *k : {"views", "plane", "out"})
		if (!a.has(k) || a.str(k).empty())
			return {Error::Usage, std::string("--") + k + " is required (see fringe calibrate-camera --help)"};
	calib::CameraCalibOptions opt;
	long minv, seed;
	if (!(s = parse_board_spec(a, opt.board)) || !(s = a.num("thickness", 3, 0, 100, opt.board.thickness_mm)) ||
	    !(s = a.integer("min-views", 5, 3, 1000, minv)) || !(s = a.integer("seed", 1, 0, 1L << 40, seed)))
		return s;
	opt.min_views = static_cast<int>(minv);
	const std::vector<std::string> files = split(a.str("views"));
	if (files.empty())
		return {Error::Usage, "--views needs at least one file"};
	const bool skip = a.has("skip-bad");
	const std::string dm = a.str("distortion", "auto");
	if (dm != "auto" && dm != "full")
		return {Error::Usage, "--distortion is auto or full"};
	opt.full_distortion = dm == "full";

	std::vector<calib::BoardView> views;
	std::vector<std::string> rejected;
	cv::Size size;
	uint64_t sd = static_cast<uint64_t>(seed);
	auto take = [&](const std::string &f, calib::BoardView &v, cv::Mat *keep) -> Status {
		cv::Mat img;
		Status r = load_view(f, sd++, img);
		if (!r)
			return r;
		if (size.area() == 0)
			size = img.size();
		if (img.size() != size)
			return {Error::Calibration, "calibrate-camera: " + f + ": " + std::to_string(img.cols) + "x" +
							    std::to_string(img.rows) + ", the first view is " +
							    std::to_string(size.width) + "x" + std::to_string(size.height)};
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
			rejected.push_back(files[i]);
			continue;
		}
		views.push_back(v);
	}
	if (!(s = calib::enough_views(views.size(), opt)))
		return s;
	calib::BoardView pv;
	cv::Mat plane_img;
	if (!(s = take(a.str("plane"), pv, &plane_img)))
		return s.context("the plane view");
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
		if (is_scene(a.str("plane")) && sim::load_scene(a.str("plane"), truth).is_ok()) {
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
