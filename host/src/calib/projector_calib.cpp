#include "calib/projector_calib.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace fringe::calib {

namespace {

constexpr double kPi = 3.14159265358979323846;

Status fail(const std::string &m) { return {Error::Calibration, "projector calibration: " + m}; }

std::string num(double v, int prec)
{
	char b[64];
	std::snprintf(b, sizeof b, "%.*f", prec, v);
	return b;
}

// The seven observable parameters: a small rotation w applied to R0, f, c
// and the translation's coding and depth parts (t = R (0 - C)).
struct Params {
	Eigen::Matrix3d R0;
	int axis = 0;
	double p[7] = {0, 0, 0, 0, 0, 0, 0}; // w (3), f, c, t_code, t_depth
	Eigen::Matrix3d R() const
	{
		Eigen::Vector3d w(p[0], p[1], p[2]);
		double a = w.norm();
		if (a < 1e-300)
			return R0;
		return Eigen::AngleAxisd(a, w / a).toRotationMatrix() * R0;
	}
};

// Coding position of X under q (its depth d along the throw; d <= 0: behind).
double code_of(const Params &q, const Eigen::Matrix3d &R, const Eigen::Vector3d &X, double &d)
{
	d = R.row(2).dot(X) + q.p[6];
	return q.p[3] * (R.row(q.axis).dot(X) + q.p[5]) / d + q.p[4];
}

// Residuals (predicted - observed coding position, px) of every corner.
void residuals(const Params &q, const std::vector<const Eigen::Vector3d *> &X, const std::vector<double> &u,
	       Eigen::VectorXd &r)
{
	const Eigen::Matrix3d R = q.R();
	r.resize(static_cast<Eigen::Index>(X.size()));
	double d;
	for (size_t i = 0; i < X.size(); i++)
		r(static_cast<Eigen::Index>(i)) = code_of(q, R, *X[i], d) - u[i];
}

Eigen::Matrix3d small_rotation(const Eigen::Vector3d &w)
{
	const double a = w.norm();
	return a < 1e-300 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// Levenberg-Marquardt on p with a central-difference Jacobian (steps h):
// minimises |res(p)|^2. Returns the final cost.
template <class Res> double levenberg(Res res, Eigen::VectorXd &p, const Eigen::VectorXd &h, int iterations)
{
	const Eigen::Index n = p.size();
	Eigen::VectorXd r, r1, r2;
	res(p, r);
	double cost = r.squaredNorm(), mu = 1e-3;
	for (int it = 0; it < iterations; it++) {
		Eigen::MatrixXd J(r.size(), n);
		for (Eigen::Index k = 0; k < n; k++) {
			Eigen::VectorXd a = p, b = p;
			a(k) += h(k);
			b(k) -= h(k);
			res(a, r1);
			res(b, r2);
			J.col(k) = (r1 - r2) / (2 * h(k));
		}
		const Eigen::MatrixXd H = J.transpose() * J;
		const Eigen::VectorXd g = J.transpose() * r;
		bool better = false, done = false;
		for (int tries = 0; tries < 10 && !better; tries++) {
			Eigen::MatrixXd Hd = H;
			Hd.diagonal() *= 1 + mu;
			const Eigen::VectorXd t = p + Hd.ldlt().solve(-g);
			res(t, r1);
			const double c1 = r1.squaredNorm();
			if (std::isfinite(c1) && c1 < cost) {
				better = true;
				done = cost - c1 < 1e-12 * cost;
				p = t, r = r1, cost = c1;
				mu = std::max(mu / 10, 1e-12);
			} else {
				mu *= 10;
			}
		}
		if (!better || done)
			break;
	}
	return cost;
}

// RMS of the camera's corners against X projected (per coordinate), px.
double corner_rms(const std::vector<ProjectorView> &views, const CameraModel &cam)
{
	double s2 = 0;
	long n = 0;
	for (const auto &v : views)
		for (size_t k = 0; k < v.X.size(); k++) {
			double u, w;
			if (!cam.project(v.X[k], u, w))
				continue;
			s2 += (u - v.px[k].x) * (u - v.px[k].x) + (w - v.px[k].y) * (w - v.px[k].y);
			n += 2;
		}
	return n ? std::sqrt(s2 / double(n)) : 0;
}

// The joint refinement (see fit_projector): q's seven parameters and, per
// view, a small rotation about its corners' centroid and a shift, against
// the camera corners (2 per corner, / sc) and coding positions (/ sp).
void refine_jointly(Params &q, std::vector<ProjectorView> &views, const CameraModel &cam, double sc, double sp)
{
	const Eigen::Index nv = static_cast<Eigen::Index>(views.size());
	std::vector<Eigen::Vector3d> centre;
	long m = 0;
	for (const auto &v : views) {
		Eigen::Vector3d c = Eigen::Vector3d::Zero();
		for (const auto &x : v.X)
			c += x;
		centre.push_back(c / double(v.X.size()));
		m += static_cast<long>(v.X.size());
	}
	auto moved = [&](const Eigen::VectorXd &p, size_t i, const Eigen::Matrix3d &Rv, size_t k) {
		const Eigen::Index o = 7 + 6 * static_cast<Eigen::Index>(i);
		return Eigen::Vector3d(Rv * (views[i].X[k] - centre[i]) + centre[i] + p.segment<3>(o + 3));
	};
	auto res = [&](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
		Params t = q;
		for (int k = 0; k < 7; k++)
			t.p[k] = p(k);
		const Eigen::Matrix3d R = t.R();
		r.resize(3 * m);
		Eigen::Index j = 0;
		for (size_t i = 0; i < views.size(); i++) {
			const Eigen::Matrix3d Rv = small_rotation(p.segment<3>(7 + 6 * static_cast<Eigen::Index>(i)));
			for (size_t k = 0; k < views[i].X.size(); k++) {
				const Eigen::Vector3d Y = moved(p, i, Rv, k);
				double u = 0, w = 0, d;
				if (!cam.project(Y, u, w))
					u = w = std::numeric_limits<double>::quiet_NaN();
				r(j++) = (u - views[i].px[k].x) / sc;
				r(j++) = (w - views[i].px[k].y) / sc;
				r(j++) = (code_of(t, R, Y, d) - views[i].code_px[k]) / sp;
			}
		}
	};
	Eigen::VectorXd p = Eigen::VectorXd::Zero(7 + 6 * nv), h(7 + 6 * nv);
	for (int k = 0; k < 7; k++)
		p(k) = q.p[k];
	h << 1e-7, 1e-7, 1e-7, 1e-4 * q.p[3], 1e-3, 1e-4, 1e-4 * std::abs(q.p[6]) + 1e-6,
		Eigen::VectorXd::Constant(6 * nv, 1e-6);
	levenberg(res, p, h, 30);
	for (int k = 0; k < 7; k++)
		q.p[k] = p(k);
	for (size_t i = 0; i < views.size(); i++) {
		const Eigen::Matrix3d Rv = small_rotation(p.segment<3>(7 + 6 * static_cast<Eigen::Index>(i)));
		std::vector<Eigen::Vector3d> X;
		for (size_t k = 0; k < views[i].X.size(); k++)
			X.push_back(moved(p, i, Rv, k));
		views[i].X = X;
	}
}

// Rotation from the coding row a and the axis row z (world -> device).
Eigen::Matrix3d rotation_from(const Eigen::Vector3d &a_in, const Eigen::Vector3d &z_in, int axis)
{
	Eigen::Vector3d z = z_in.normalized(), a = (a_in - a_in.dot(z) * z).normalized();
	Eigen::Matrix3d R;
	R.row(2) = z.transpose();
	R.row(axis) = a.transpose();
	if (axis == 0)
		R.row(1) = z.cross(a).transpose(); // y = z x x
	else
		R.row(0) = a.cross(z).transpose(); // x = y x z
	return R;
}

// Unit normal of a view's corners (least-squares plane).
Eigen::Vector3d view_normal(const ProjectorView &v)
{
	Eigen::Vector3d m = Eigen::Vector3d::Zero();
	for (const auto &x : v.X)
		m += x;
	m /= double(v.X.size());
	cv::Mat S = cv::Mat::zeros(3, 3, CV_64FC1), evals, evecs;
	for (const auto &x : v.X)
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++)
				S.at<double>(i, j) += (x(i) - m(i)) * (x(j) - m(j));
	cv::eigen(S, evals, evecs); // rows: eigenvectors, largest eigenvalue first
	Eigen::Vector3d n(evecs.at<double>(2, 0), evecs.at<double>(2, 1), evecs.at<double>(2, 2));
	return n.z() < 0 ? Eigen::Vector3d(-n) : n;
}

} // namespace

double ProjectorModel::tilt_deg() const
{
	return std::acos(std::clamp(-R(2, 2), -1.0, 1.0)) * 180 / kPi;
}

bool ProjectorModel::code(const Eigen::Vector3d &X, double &px) const
{
	Eigen::Vector3d Y = R * (X - C);
	if (!(Y.z() > 0))
		return false;
	px = f_px * Y(coding_axis) / Y.z() + c_px;
	return true;
}

Status projector_view(const cv::Mat &phase, const CameraModel &cam, const BoardView &bv, const BoardSpec &board,
		      double period_px, const ProjectorCalibOptions &opt, ProjectorView &out)
{
	const size_t n = static_cast<size_t>(board.cols) * board.rows;
	if (bv.corners.size() != n)
		return fail(bv.name + ": " + std::to_string(bv.corners.size()) + " corners, expected " + std::to_string(n));
	if (phase.type() != CV_64FC1 || phase.cols != int(cam.width) || phase.rows != int(cam.height))
		return fail(bv.name + ": the phase map is not of the camera's size");
	// The board's pose with the calibrated camera.
	std::vector<cv::Point3f> obj;
	for (int j = 0; j < board.rows; j++)
		for (int i = 0; i < board.cols; i++)
			obj.emplace_back(static_cast<float>(i * board.square_mm), static_cast<float>(j * board.square_mm), 0.f);
	cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
	cv::Mat dist = (cv::Mat_<double>(1, 5) << cam.k1, cam.k2, cam.p1, cam.p2, cam.k3);
	cv::Mat rvec, tvec;
	if (!cv::solvePnP(obj, bv.corners, K, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE))
		return fail(bv.name + ": the board's pose could not be solved");
	Eigen::Matrix3d RB;
	Eigen::Vector3d tb;
	board_pose(rvec, tvec, RB, tb);
	// The board's area, half a square beyond the outer corners (still the
	// printed squares), as a polygon in the image.
	const double s = board.square_mm, h = 0.5 * s;
	std::vector<cv::Point3f> rim{{float(-h), float(-h), 0.f},
				     {float((board.cols - 1) * s + h), float(-h), 0.f},
				     {float((board.cols - 1) * s + h), float((board.rows - 1) * s + h), 0.f},
				     {float(-h), float((board.rows - 1) * s + h), 0.f}};
	std::vector<cv::Point2f> rim_px;
	cv::projectPoints(rim, rvec, tvec, K, dist, rim_px);
	std::vector<cv::Point> poly;
	for (const auto &p : rim_px)
		poly.emplace_back(cvRound(p.x), cvRound(p.y));
	cv::Mat mask = cv::Mat::zeros(phase.size(), CV_8UC1);
	cv::fillConvexPoly(mask, poly, cv::Scalar(255));
	cv::Mat board_phase(phase.size(), CV_64FC1, cv::Scalar(std::numeric_limits<double>::quiet_NaN()));
	phase.copyTo(board_phase, mask);
	// Its phase: one projective model over the whole board (robust: order
	// errors and the squares' edges are outliers).
	const PixelFrame frame(cam.width, cam.height, &cam);
	ProjectivePhase model;
	Status st = fit_projective(board_phase, frame, model, 1);
	if (!st)
		return fail(bv.name + ": no decoded phase on the board (" + st.message() + ")");
	cv::Mat resid;
	phase_error(board_phase, frame, model, &resid);
	// A corner counts when a quarter of the pixels within half a square of it
	// are decoded inliers of the model.
	const double pitch = cv::norm(bv.corners[1] - bv.corners[0]);
	const int rad = std::max(2, static_cast<int>(0.5 * pitch));
	out = ProjectorView();
	out.name = bv.name;
	for (size_t k = 0; k < n; k++) {
		const cv::Point2f &c = bv.corners[k];
		int good = 0, all = 0;
		for (int y = int(c.y) - rad; y <= int(c.y) + rad; y++)
			for (int x = int(c.x) - rad; x <= int(c.x) + rad; x++) {
				if (x < 0 || y < 0 || x >= resid.cols || y >= resid.rows)
					continue;
				all++;
				good += std::isfinite(resid.at<double>(y, x));
			}
		if (all == 0 || good < all / 4)
			continue;
		Eigen::Vector3d r = cam.R * cam.ray(c.x, c.y); // undistorted normalised coordinates
		double code = model.eval(r.x() / r.z(), r.y() / r.z()) * period_px - 0.5;
		Eigen::Vector3d b(obj[k].x, obj[k].y, 0.0);
		Eigen::Vector3d Xc = RB * b + tb;
		out.X.push_back(cam.R.transpose() * Xc + cam.C);
		out.px.push_back(c);
		out.code_px.push_back(code);
	}
	if (out.X.size() < opt.min_valid * n)
		return fail(bv.name + ": only " + std::to_string(out.X.size()) + " of " + std::to_string(n) +
			    " corners have a decoded phase around them (the board outside the projector's light, "
			    "shadowed, or too dark under the pattern)");
	return Status::ok();
}

Status fit_projector(std::vector<ProjectorView> &views, int axis, const CameraModel &cam,
		     const ProjectorCalibOptions &opt, ProjectorModel &out)
{
	if (static_cast<int>(views.size()) < opt.min_views)
		return fail(std::to_string(views.size()) + " board views under the pattern, at least " +
			    std::to_string(opt.min_views) + " are needed (tilted in different directions)");
	if (axis != 0 && axis != 1)
		return fail("the coding axis must be 0 (columns) or 1 (rows)");
	// Degenerate: boards all parallel give points on parallel planes, which
	// cannot separate the focal length from the distance.
	double spread = 0;
	std::vector<Eigen::Vector3d> normals;
	for (const auto &v : views) {
		if (v.X.size() < 6 || v.X.size() != v.code_px.size())
			return fail(v.name + ": too few corners");
		normals.push_back(view_normal(v));
	}
	for (size_t i = 0; i < normals.size(); i++)
		for (size_t j = i + 1; j < normals.size(); j++)
			spread = std::max(spread, std::acos(std::clamp(normals[i].dot(normals[j]), -1.0, 1.0)) * 180 / kPi);
	if (spread < opt.min_normal_spread_deg)
		return fail("degenerate poses: the board normals of " + views.front().name + " ... " + views.back().name +
			    " differ by at most " + num(spread, 1) + " deg; tilt the board by 20-40 deg in different "
			    "directions");
	std::vector<const Eigen::Vector3d *> X;
	std::vector<double> u;
	for (const auto &v : views)
		for (size_t i = 0; i < v.X.size(); i++) {
			X.push_back(&v.X[i]);
			u.push_back(v.code_px[i]);
		}
	// 1. Linear start: u (P3 . X~) - P1 . X~ = 0 for the rows P1, P3 of the
	// projection matrix, in normalised coordinates, smallest eigenvector.
	Eigen::Vector3d m = Eigen::Vector3d::Zero();
	double um = 0;
	for (size_t i = 0; i < X.size(); i++) {
		m += *X[i];
		um += u[i];
	}
	m /= double(X.size());
	um /= double(X.size());
	double d2 = 0, u2 = 0;
	for (size_t i = 0; i < X.size(); i++) {
		d2 += (*X[i] - m).squaredNorm();
		u2 += (u[i] - um) * (u[i] - um);
	}
	const double sc = std::sqrt(3.0 * double(X.size()) / d2), us = std::sqrt(u2 / double(X.size()));
	if (!(sc > 0) || !(us > 0) || !std::isfinite(sc))
		return fail("the corners do not spread (all at one point, or one coding position)");
	cv::Mat A(static_cast<int>(X.size()), 8, CV_64FC1), z;
	for (size_t i = 0; i < X.size(); i++) {
		const Eigen::Vector3d x = sc * (*X[i] - m);
		const double un = (u[i] - um) / us, row[8] = {un * x(0), un * x(1), un * x(2), un, -x(0), -x(1), -x(2), -1};
		std::copy(row, row + 8, A.ptr<double>(static_cast<int>(i)));
	}
	cv::SVD::solveZ(A, z); // the unit vector minimising |A z|
	Eigen::Matrix<double, 8, 1> sol;
	for (int k = 0; k < 8; k++)
		sol(k) = z.at<double>(k);
	Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
	T.topLeftCorner<3, 3>() *= sc;
	T.topRightCorner<3, 1>() = -sc * m;
	Eigen::RowVector4d P3 = sol.head<4>().transpose() * T, P1 = (us * sol.tail<4>().transpose() + um * sol.head<4>().transpose()) * T;
	double lam = P3.head<3>().norm();
	if (!(lam > 0))
		return fail("the linear start failed (degenerate corners)");
	if (P3.dot(Eigen::Vector4d(m.x(), m.y(), m.z(), 1.0)) < 0)
		lam = -lam; // the corners are in front of the projector
	P3 /= lam;
	P1 /= lam;
	const Eigen::Vector3d r3 = P3.head<3>().transpose();
	const double c0 = P1.head<3>().dot(P3.head<3>());
	const Eigen::Vector3d w = P1.head<3>().transpose() - c0 * r3;
	const double f0 = w.norm();
	Params q;
	q.axis = axis;
	q.R0 = rotation_from(w / f0, r3, axis);
	q.p[3] = f0;
	q.p[4] = c0;
	q.p[5] = (P1(3) - c0 * P3(3)) / f0;
	q.p[6] = P3(3);
	// 2. Levenberg-Marquardt on the seven parameters (twice: the rotation
	// folded into R0 between, so that w stays small).
	auto res = [&](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
		Params t = q;
		for (int k = 0; k < 7; k++)
			t.p[k] = p(k);
		residuals(t, X, u, r);
	};
	Eigen::VectorXd p(7), h(7);
	h << 1e-7, 1e-7, 1e-7, 1e-4 * f0, 1e-3, 1e-4, 1e-4 * std::abs(q.p[6]) + 1e-6;
	double cost = 0;
	for (int round = 0; round < 2; round++) {
		for (int k = 0; k < 7; k++)
			p(k) = q.p[k];
		cost = levenberg(res, p, h, 50);
		for (int k = 0; k < 7; k++)
			q.p[k] = p(k);
		q.R0 = q.R();
		q.p[0] = q.p[1] = q.p[2] = 0;
	}
	// 3. The joint refinement with the boards' poses, where the views carry
	// their image corners.
	const bool joint = std::all_of(views.begin(), views.end(),
				       [](const ProjectorView &v) { return v.px.size() == v.X.size(); });
	if (joint && std::isfinite(cost)) {
		const double s_code = std::max(std::sqrt(cost / double(X.size())), 1e-3);
		const double s_cam = std::max(corner_rms(views, cam), 1e-3);
		refine_jointly(q, views, cam, s_cam, s_code);
		q.R0 = q.R();
		q.p[0] = q.p[1] = q.p[2] = 0;
		X.clear();
		for (const auto &v : views)
			for (const auto &x : v.X)
				X.push_back(&x);
	}
	Eigen::VectorXd r;
	residuals(q, X, u, r);
	cost = r.squaredNorm();
	for (size_t i = 0, j = 0; i < views.size(); i++) {
		views[i].code_residual.resize(views[i].X.size());
		for (double &e : views[i].code_residual)
			e = r(static_cast<Eigen::Index>(j++));
	}
	out = ProjectorModel();
	out.coding_axis = axis;
	out.R = q.R();
	out.f_px = q.p[3];
	out.c_px = q.p[4];
	out.views = static_cast<int>(views.size());
	out.corners = static_cast<long>(X.size());
	out.rms_px = std::sqrt(cost / double(X.size()));
	// The centre: t = -R C with t_other free; the point of that line
	// nearest the camera centre.
	const int other = axis == 0 ? 1 : 0;
	Eigen::Vector3d t = Eigen::Vector3d::Zero();
	t(axis) = q.p[5];
	t(2) = q.p[6];
	const Eigen::Vector3d C0 = -out.R.transpose() * t, dir = out.R.row(other).transpose();
	out.C = C0 + (cam.C - C0).dot(dir) * dir;
	if (!std::isfinite(out.rms_px) || !(out.f_px > 0) || !out.C.allFinite() || !out.R.allFinite())
		return fail("the fit failed (RMS " + num(out.rms_px, 3) + " px)");
	if (!(out.C.z() > 0) || !(out.R(2, 2) < 0))
		return fail("the fit put the projector below the plane or looking away from it (centre height " +
			    num(out.C.z(), 1) + " mm)");
	out.fitted = true;
	return Status::ok();
}

Status geometric_from_projector(const ProjectorModel &p, const CameraModel &cam, double period_px,
				const cv::Mat &ref_phase, GeometricModel &out)
{
	if (!p.fitted)
		return fail("no fitted projector");
	if (!cam.valid() || ref_phase.cols != int(cam.width) || ref_phase.rows != int(cam.height) ||
	    ref_phase.type() != CV_64FC1)
		return fail("the geometric model needs the camera model of the frame's size");
	if (!(period_px > 0))
		return fail("no pattern period");
	GeometricModel g;
	Eigen::Vector2d ax = p.R.row(p.coding_axis).head<2>().transpose();
	if (!(ax.norm() > 1e-6))
		return fail("the projector's coding axis is normal to the plane");
	ax.normalize();
	g.axis[0] = ax.x();
	g.axis[1] = ax.y();
	g.h_p = p.C.z();
	g.X_p = ax.dot(p.C.head<2>());
	g.h_c = cam.C.z();
	g.C_s = ax.dot(cam.C.head<2>());
	g.q = g.C_s - g.X_p;
	g.h_c_fitted = false;
	// s = A + B phi: the plane point of each reference pixel against the
	// phase the fitted projector gives it.
	const int step = 4;
	Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
	Eigen::Vector2d y = Eigen::Vector2d::Zero();
	struct S {
		double s, phi_proj, phi_ref;
	};
	std::vector<S> pts;
	for (int v = 0; v < ref_phase.rows; v += step)
		for (int u = 0; u < ref_phase.cols; u += step) {
			double pr = ref_phase.at<double>(v, u), code;
			Eigen::Vector3d X;
			if (!std::isfinite(pr) || !cam.point_at_height(u, v, 0.0, X) || !p.code(X, code))
				continue;
			const double phi = (code + 0.5) / period_px, s = ax.dot(X.head<2>());
			Eigen::Vector2d a(1.0, phi);
			M += a * a.transpose();
			y += a * s;
			pts.push_back({s, phi, pr});
		}
	if (pts.size() < 100)
		return fail("the reference plane has too few decoded pixels");
	Eigen::Vector2d ab = M.ldlt().solve(y);
	g.A = ab(0);
	g.B = ab(1);
	if (!(std::abs(g.B) > 0) || !std::isfinite(g.A))
		return fail("the coding position does not vary over the plane");
	double ss = 0;
	for (const S &q : pts) {
		double e = q.phi_ref - (q.s - g.A) / g.B;
		ss += e * e;
	}
	g.ref_fit_rms_fringes = std::sqrt(ss / double(pts.size()));
	g.u0 = (g.A - g.X_p) / g.h_p;
	g.u1 = g.B / g.h_p;
	out = g;
	return Status::ok();
}

} // namespace fringe::calib
