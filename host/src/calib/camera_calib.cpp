#include "calib/camera_calib.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/calibration.hpp"
#include "io/atomic_file.hpp"
#include "io/yaml_guard.hpp"

namespace fringe::calib {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTermGain = 0.05; // a distortion term is kept when it lowers the RMS by 5 %

Status fail(const std::string &m) { return {Error::Calibration, "calibrate-camera: " + m}; }

std::string num(double v, int prec)
{
	char b[64];
	std::snprintf(b, sizeof b, "%.*f", prec, v);
	return b;
}

// Board corners in OpenCV's board frame (z into the board), mm.
std::vector<cv::Point3f> board_points(const BoardSpec &b)
{
	std::vector<cv::Point3f> p;
	for (int j = 0; j < b.rows; j++)
		for (int i = 0; i < b.cols; i++)
			p.emplace_back(static_cast<float>(i * b.square_mm), static_cast<float>(j * b.square_mm), 0.f);
	return p;
}

// Edge blur at the corners: a step of contrast c blurred by a Gaussian of
// sigma s has a largest gradient of c / (s sqrt(2 pi)). Median over corners.
double edge_blur(const cv::Mat &grey, const std::vector<cv::Point2f> &corners, int half)
{
	cv::Mat gx, gy, mag;
	std::vector<double> sig;
	for (const auto &c : corners) {
		cv::Rect r(static_cast<int>(std::lround(c.x)) - half, static_cast<int>(std::lround(c.y)) - half, 2 * half + 1,
			   2 * half + 1);
		if ((r & cv::Rect(0, 0, grey.cols, grey.rows)) != r)
			continue;
		cv::Mat w;
		grey(r).convertTo(w, CV_32F);
		cv::Sobel(w, gx, CV_32F, 1, 0, 3, 1.0 / 8);
		cv::Sobel(w, gy, CV_32F, 0, 1, 3, 1.0 / 8);
		cv::magnitude(gx, gy, mag);
		double lo, hi, gmax;
		cv::minMaxLoc(w, &lo, &hi);
		cv::minMaxLoc(mag, nullptr, &gmax);
		if (gmax > 0 && hi - lo > 10)
			sig.push_back((hi - lo) / (gmax * std::sqrt(2 * kPi)));
	}
	if (sig.empty())
		return 0;
	std::nth_element(sig.begin(), sig.begin() + long(sig.size() / 2), sig.end());
	return sig[sig.size() / 2];
}

// The region names of an n x n split (3 x 3: "top left" .. "bottom right").
std::string region_name(int cx, int cy, int n)
{
	if (n != 3)
		return "cell (" + std::to_string(cx) + ", " + std::to_string(cy) + ")";
	static const char *rows[] = {"top", "middle", "bottom"}, *cols[] = {"left", "centre", "right"};
	if (cx == 1 && cy == 1)
		return "centre";
	if (cy == 1)
		return std::string(cols[cx]) + " edge";
	if (cx == 1)
		return std::string(rows[cy]) + " edge";
	return std::string(rows[cy]) + " " + cols[cx];
}

void residuals(const std::vector<cv::Point3f> &obj, const BoardView &v, const cv::Mat &rvec, const cv::Mat &tvec,
	       const cv::Mat &K, const cv::Mat &dist, BoardView &out, double &sum2)
{
	std::vector<cv::Point2f> proj;
	cv::projectPoints(obj, rvec, tvec, K, dist, proj);
	out.residual.resize(proj.size());
	double s2 = 0;
	for (size_t i = 0; i < proj.size(); i++) {
		out.residual[i] = v.corners[i] - proj[i];
		s2 += out.residual[i].dot(out.residual[i]);
	}
	sum2 += s2;
	out.rms_px = std::sqrt(s2 / static_cast<double>(proj.size()));
	cv::Mat R;
	cv::Rodrigues(rvec, R);
	out.tilt_deg = std::acos(std::min(1.0, std::abs(R.at<double>(2, 2)))) * 180 / kPi;
}

} // namespace

void board_pose(const cv::Mat &rvec, const cv::Mat &tvec, Eigen::Matrix3d &R, Eigen::Vector3d &t)
{
	cv::Mat r;
	cv::Rodrigues(rvec, r);
	for (int i = 0; i < 9; i++)
		R(i / 3, i % 3) = r.at<double>(i / 3, i % 3);
	for (int i = 0; i < 3; i++)
		t(i) = tvec.at<double>(i);
}

Status find_board(const cv::Mat &image, const std::string &name, const CameraCalibOptions &opt, BoardView &out)
{
	const BoardSpec &b = opt.board;
	if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
		return fail(name + ": not an 8-bit grey or colour image");
	cv::Mat grey;
	if (image.channels() == 3)
		cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
	else
		grey = image;
	out = BoardView();
	out.name = name;
	const double sat = static_cast<double>(cv::countNonZero(grey >= 255)) / static_cast<double>(grey.total());
	std::vector<cv::Point2f> c;
	bool found = cv::findChessboardCorners(grey, cv::Size(b.cols, b.rows), c,
					       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
	if (!found) {
		if (sat > opt.max_saturated)
			return fail(name + ": no board found, and " + num(100 * sat, 1) +
				    " % of the image is saturated (255): lower the exposure or the light");
		return fail(name + ": no " + std::to_string(b.cols) + " x " + std::to_string(b.rows) +
			    " chessboard found (inner corners; check --board-size and that the whole board with its "
			    "white margin is in view and lit)");
	}
	// Saturation inside the board's outline.
	std::vector<cv::Point2f> hull;
	cv::convexHull(c, hull);
	cv::Mat mask = cv::Mat::zeros(grey.size(), CV_8UC1);
	std::vector<cv::Point> poly(hull.begin(), hull.end());
	cv::fillConvexPoly(mask, poly, cv::Scalar(255));
	const double inside = cv::countNonZero(mask);
	cv::Mat hot = (grey >= 255) & mask;
	const double bsat = inside > 0 ? cv::countNonZero(hot) / inside : 0;
	if (bsat > opt.max_saturated)
		return fail(name + ": " + num(100 * bsat, 1) +
			    " % of the board is saturated (255): lower the exposure or the light");
	// Window for the sub-pixel search: under half the square's size in the image.
	double side = 1e9;
	for (int j = 0; j < b.rows; j++)
		for (int i = 0; i + 1 < b.cols; i++)
			side = std::min(side, static_cast<double>(cv::norm(c[j * b.cols + i + 1] - c[j * b.cols + i])));
	const int win = std::clamp(static_cast<int>(side * 0.4), 2, 15);
	cv::cornerSubPix(grey, c, cv::Size(win, win), cv::Size(-1, -1),
			 cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
	out.corners = c;
	out.blur_px = edge_blur(grey, c, std::max(3, win));
	if (out.blur_px > opt.max_blur_px)
		return fail(name + ": blurred (edges spread over a Gaussian of " + num(out.blur_px, 1) +
			    " px, at most " + num(opt.max_blur_px, 1) + " px): focus the camera or hold the board still");
	return Status::ok();
}

Status enough_views(size_t n, const CameraCalibOptions &opt)
{
	if (n >= static_cast<size_t>(opt.min_views))
		return Status::ok();
	return fail(std::to_string(n) + " views with the board, at least " + std::to_string(opt.min_views) +
		    " are needed (tilted in different directions)");
}

std::vector<std::string> uncovered_regions(const std::vector<BoardView> &views, cv::Size size,
					   const CameraCalibOptions &opt)
{
	const int nc = opt.coverage_cells;
	std::vector<int> cells(static_cast<size_t>(nc * nc), 0);
	for (const auto &v : views)
		for (const auto &c : v.corners) {
			int cx = std::clamp(static_cast<int>(c.x * nc / size.width), 0, nc - 1);
			int cy = std::clamp(static_cast<int>(c.y * nc / size.height), 0, nc - 1);
			cells[static_cast<size_t>(cy * nc + cx)]++;
		}
	std::vector<std::string> out;
	for (int cy = 0; cy < nc; cy++)
		for (int cx = 0; cx < nc; cx++)
			if (cells[static_cast<size_t>(cy * nc + cx)] < opt.coverage_min_corners)
				out.push_back(region_name(cx, cy, nc));
	return out;
}

Status calibrate_camera(const std::vector<BoardView> &views, const BoardView &plane_view, cv::Size size,
			const CameraCalibOptions &opt, CameraModel &cam, CameraCalibReport &rep)
{
	const BoardSpec &b = opt.board;
	const size_t n = static_cast<size_t>(b.cols) * b.rows;
	Status s = enough_views(views.size(), opt);
	if (!s)
		return s;
	for (const auto &v : views)
		if (v.corners.size() != n)
			return fail(v.name + ": " + std::to_string(v.corners.size()) + " corners, expected " + std::to_string(n));
	if (plane_view.corners.size() != n)
		return fail(plane_view.name + ": the plane view has no board corners");
	const std::vector<cv::Point3f> obj = board_points(b);
	std::vector<std::vector<cv::Point3f>> objs(views.size(), obj);
	std::vector<std::vector<cv::Point2f>> imgs;
	for (const auto &v : views)
		imgs.push_back(v.corners);
	// The distortion terms: k1, k2 always; p1, p2 and then k3 only where
	// they lower the RMS by kTermGain (a narrow lens cannot tell a decentring
	// from a principal point shift, docs/camera-calibration.md), all five
	// with full_distortion.
	cv::Mat K, dist;
	std::vector<cv::Mat> rvecs, tvecs;
	const cv::TermCriteria term(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);
	int flags = opt.full_distortion ? 0 : cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K3;
	try {
		double rms = cv::calibrateCamera(objs, imgs, size, K, dist, rvecs, tvecs, flags, term);
		for (int freed : {static_cast<int>(cv::CALIB_ZERO_TANGENT_DIST), static_cast<int>(cv::CALIB_FIX_K3)}) {
			if (!(flags & freed))
				continue;
			cv::Mat K2, d2;
			std::vector<cv::Mat> r2, t2;
			double rms2 = cv::calibrateCamera(objs, imgs, size, K2, d2, r2, t2, flags & ~freed, term);
			if (rms2 < (1 - kTermGain) * rms) {
				flags &= ~freed;
				rms = rms2, K = K2, dist = d2, rvecs = r2, tvecs = t2;
			}
		}
	} catch (const cv::Exception &e) {
		return fail("the fit failed (" + e.msg + ")");
	}
	rep = CameraCalibReport();
	rep.distortion_terms = std::string("k1 k2") + (flags & cv::CALIB_ZERO_TANGENT_DIST ? "" : " p1 p2") +
			       (flags & cv::CALIB_FIX_K3 ? "" : " k3");
	double sum2 = 0, max_tilt = 0;
	for (size_t i = 0; i < views.size(); i++) {
		BoardView r = views[i];
		residuals(obj, views[i], rvecs[i], tvecs[i], K, dist, r, sum2);
		max_tilt = std::max(max_tilt, r.tilt_deg);
		rep.views.push_back(r);
	}
	rep.rms_px = std::sqrt(sum2 / static_cast<double>(views.size() * n));
	if (max_tilt < opt.min_tilt_deg)
		return fail("degenerate poses: every view is within " + num(max_tilt, 1) +
			    " deg of parallel to the image (" + views.front().name + " ... " + views.back().name +
			    "); tilt the board by 20-45 deg in different directions");
	const double *k = K.ptr<double>(), *d = dist.ptr<double>();
	if (!std::isfinite(rep.rms_px) || !(k[0] > 0 && k[4] > 0) || dist.total() < 5)
		return fail("the fit failed (RMS " + num(rep.rms_px, 3) + " px)");
	rep.uncovered = uncovered_regions(views, size, opt);

	// The plane pose from the board lying on the plane.
	cv::Mat rvec, tvec;
	if (!cv::solvePnP(obj, plane_view.corners, K, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE))
		return fail(plane_view.name + ": the board's pose could not be solved");
	rep.plane = plane_view;
	double p2 = 0;
	residuals(obj, plane_view, rvec, tvec, K, dist, rep.plane, p2);
	rep.plane_rms_px = rep.plane.rms_px;
	Eigen::Matrix3d RB;
	Eigen::Vector3d tb;
	board_pose(rvec, tvec, RB, tb);
	// X_board = D (X_plane - (0, 0, th)), D = diag(1, -1, -1), so
	// X_cam = RB D X_plane + tb + RB (0, 0, th).
	const Eigen::Matrix3d D = Eigen::Vector3d(1, -1, -1).asDiagonal();
	cam = CameraModel();
	cam.width = static_cast<uint32_t>(size.width);
	cam.height = static_cast<uint32_t>(size.height);
	cam.fx = k[0], cam.fy = k[4], cam.cx = k[2], cam.cy = k[5];
	cam.k1 = d[0], cam.k2 = d[1], cam.p1 = d[2], cam.p2 = d[3], cam.k3 = d[4];
	cam.R = RB * D;
	const Eigen::Vector3d t = tb + RB * Eigen::Vector3d(0, 0, b.thickness_mm);
	cam.C = -cam.R.transpose() * t;
	rep.camera_height_mm = cam.C.z();
	return cam.check("calibrate-camera: " + plane_view.name);
}

Status save_camera_file(const std::string &path, const CameraModel &cam, const CameraCalibReport *rep)
{
	std::string text;
	try {
		cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
		fs << "calibration_time" << utc_now_iso8601();
		fs << "image_width" << static_cast<int>(cam.width) << "image_height" << static_cast<int>(cam.height);
		cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
		cv::Mat dist = (cv::Mat_<double>(1, 5) << cam.k1, cam.k2, cam.p1, cam.p2, cam.k3);
		fs << "camera_matrix" << K << "distortion_model" << "plumb_bob" << "distortion_coefficients" << dist;
		cv::Mat R(3, 3, CV_64FC1), t(3, 1, CV_64FC1);
		const Eigen::Vector3d tt = -cam.R * cam.C;
		for (int i = 0; i < 9; i++)
			R.at<double>(i / 3, i % 3) = cam.R(i / 3, i % 3);
		for (int i = 0; i < 3; i++)
			t.at<double>(i) = tt(i);
		fs.writeComment("X_cam = plane_R X_plane + plane_t (mm); the plane is z = 0, z up");
		fs << "plane_R" << R << "plane_t" << t;
		if (rep) {
			fs << "nr_of_frames" << static_cast<int>(rep->views.size());
			fs << "avg_reprojection_error" << rep->rms_px;
			fs << "plane_reprojection_error" << rep->plane_rms_px;
		}
		text = fs.releaseAndGetString();
	} catch (const cv::Exception &e) {
		return {Error::Internal, "camera file: " + e.msg};
	}
	return write_atomic_bytes(path, text);
}

namespace {

// A matrix node of the expected shape, read as CV_64F.
Status read_matrix(const cv::FileNode &n, const std::string &path, const char *key, int rows, int cols, cv::Mat &out)
{
	const cv::FileNode m = n[key];
	if (m.empty())
		return {Error::BadInput, path + ": " + key + " is missing"};
	if (!m.isMap() || static_cast<int>(m["rows"]) * static_cast<int>(m["cols"]) != rows * cols ||
	    m["data"].size() != static_cast<size_t>(rows * cols))
		return {Error::BadInput, path + ": " + key + " must be a " + std::to_string(rows) + " x " +
						 std::to_string(cols) + " matrix"};
	cv::Mat x;
	m >> x;
	x.convertTo(out, CV_64F);
	out = out.reshape(1, rows);
	return Status::ok();
}

} // namespace

Status load_camera_file(const std::string &path, CameraModel &cam)
{
	cv::FileStorage fs;
	Status s = open_yaml(path, "camera file", size_t(1) << 20, "not a readable YAML camera file", fs);
	if (!s)
		return s;
	CameraModel c;
	try {
		const cv::FileNode r = fs.root();
		if (!r["image_width"].isInt() || !r["image_height"].isInt())
			return {Error::BadInput, path + ": image_width and image_height (integers) are required"};
		const int w = static_cast<int>(r["image_width"]), h = static_cast<int>(r["image_height"]);
		if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
			return {Error::Calibration, path + ": image size " + std::to_string(w) + "x" + std::to_string(h) +
							    " out of range (1..16384)"};
		c.width = static_cast<uint32_t>(w);
		c.height = static_cast<uint32_t>(h);
		cv::Mat K, d, R, t;
		if (!(s = read_matrix(r, path, "camera_matrix", 3, 3, K)) || !(s = read_matrix(r, path, "plane_R", 3, 3, R)) ||
		    !(s = read_matrix(r, path, "plane_t", 3, 1, t)))
			return s;
		const cv::FileNode dn = r["distortion_coefficients"];
		const int nd = dn.isMap() ? static_cast<int>(dn["data"].size()) : 0;
		if (!(s = read_matrix(r, path, "distortion_coefficients", 1, nd == 4 ? 4 : 5, d))) // k1 k2 p1 p2 [k3]
			return s;
		c.fx = K.at<double>(0, 0), c.fy = K.at<double>(1, 1), c.cx = K.at<double>(0, 2), c.cy = K.at<double>(1, 2);
		if (K.at<double>(0, 1) != 0 || K.at<double>(1, 0) != 0 || K.at<double>(2, 0) != 0 ||
		    K.at<double>(2, 1) != 0 || K.at<double>(2, 2) != 1)
			return {Error::Calibration, path + ": camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1]"};
		const double *dd = d.ptr<double>();
		c.k1 = dd[0], c.k2 = dd[1], c.p1 = dd[2], c.p2 = dd[3], c.k3 = nd == 5 ? dd[4] : 0;
		Eigen::Vector3d tt;
		for (int i = 0; i < 9; i++)
			c.R(i / 3, i % 3) = R.at<double>(i / 3, i % 3);
		for (int i = 0; i < 3; i++)
			tt(i) = t.at<double>(i);
		c.C = -c.R.transpose() * tt;
		if (!tt.allFinite())
			return {Error::Calibration, path + ": non-finite plane_t (NaN or inf)"};
	} catch (const std::exception &e) {
		return {Error::BadInput, path + ": malformed camera file (" + std::string(e.what()) + ")"};
	}
	if (!(s = c.check(path)))
		return s;
	cam = c;
	return Status::ok();
}

} // namespace fringe::calib
