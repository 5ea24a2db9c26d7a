#include "core/camera_model.hpp"

#include <cmath>
#include <string>

#include <Eigen/Dense>

namespace fringe {

Status CameraModel::check(const std::string &what) const
{
	auto bad = [&](const std::string &m) { return Status(Error::Calibration, what + ": " + m); };
	if (width == 0 || height == 0 || width > 16384 || height > 16384)
		return bad("image size " + std::to_string(width) + "x" + std::to_string(height) + " (expected 1..16384)");
	for (double v : {fx, fy, cx, cy, k1, k2, k3, p1, p2})
		if (!std::isfinite(v))
			return bad("non-finite intrinsics or distortion (NaN or inf)");
	if (!R.allFinite() || !C.allFinite())
		return bad("non-finite pose (NaN or inf)");
	if (!(fx > 0 && fy > 0))
		return bad("focal length fx = " + std::to_string(fx) + ", fy = " + std::to_string(fy) +
			   " px: both must be positive");
	if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || !(R.determinant() > 0))
		return bad("the rotation is not a rotation matrix (R R^T = I, det R = +1)");
	if (!(C.z() > 0))
		return bad("the camera is not above the plane (centre at z = " + std::to_string(C.z()) + " mm)");
	if (!(R(2, 2) < 0)) // the optical axis, R's third row in world coordinates, must point down
		return bad("the camera looks away from the plane");
	return Status::ok();
}

void CameraModel::distort(double x, double y, double &xd, double &yd) const
{
	double r2 = x * x + y * y;
	double f = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
	xd = x * f + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
	yd = y * f + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
}

namespace {

// The undistortion of n points (n <= CameraModel::kRayLanes), each by the
// fixed-point iteration x = (xd - tangential(x)) / radial(x), which converges
// for the mild distortion of machine-vision lenses. At most 20 steps; a point
// stops early at an exact fixed point, where every further step would give
// the same x and y (so its result is that of all 20). The points' iterations
// are independent and run interleaved.
void undistort_n(const CameraModel &c, int n, const double *xd, const double *yd, double *x, double *y)
{
	bool live[CameraModel::kRayLanes];
	for (int l = 0; l < n; l++) {
		x[l] = xd[l];
		y[l] = yd[l];
		live[l] = true;
	}
	for (int i = 0; i < 20; i++) {
		bool any = false;
		for (int l = 0; l < n; l++) {
			if (!live[l])
				continue;
			const double X = x[l], Y = y[l];
			double r2 = X * X + Y * Y;
			double f = 1.0 + c.k1 * r2 + c.k2 * r2 * r2 + c.k3 * r2 * r2 * r2;
			double tx = 2 * c.p1 * X * Y + c.p2 * (r2 + 2 * X * X);
			double ty = c.p1 * (r2 + 2 * Y * Y) + 2 * c.p2 * X * Y;
			const double nx = (xd[l] - tx) / f, ny = (yd[l] - ty) / f;
			if (nx == X && ny == Y && std::signbit(nx) == std::signbit(X) && std::signbit(ny) == std::signbit(Y)) {
				live[l] = false;
				continue;
			}
			x[l] = nx;
			y[l] = ny;
			any = true;
		}
		if (!any)
			break;
	}
}

} // namespace

void CameraModel::undistort(double xd, double yd, double &x, double &y) const
{
	undistort_n(*this, 1, &xd, &yd, &x, &y);
}

Eigen::Vector3d CameraModel::ray(double u, double v) const
{
	Eigen::Vector3d d;
	rays(&u, v, 1, &d);
	return d;
}

void CameraModel::rays(const double *u, double v, int n, Eigen::Vector3d *out) const
{
	double xd[kRayLanes] = {}, yd[kRayLanes] = {}, x[kRayLanes], y[kRayLanes];
	for (int l = 0; l < n; l++) {
		xd[l] = (u[l] - cx) / fx;
		yd[l] = (v - cy) / fy;
	}
	undistort_n(*this, n, xd, yd, x, y);
	for (int l = 0; l < n; l++) {
		Eigen::Vector3d d = R.transpose() * Eigen::Vector3d(x[l], y[l], 1.0);
		out[l] = d.normalized();
	}
}

bool CameraModel::point_at_height(double u, double v, double h, Eigen::Vector3d &out) const
{
	Eigen::Vector3d d = ray(u, v);
	if (std::abs(d.z()) < 1e-12)
		return false;
	double t = (h - C.z()) / d.z();
	if (!(t > 0))
		return false;
	out = C + t * d;
	return true;
}

bool CameraModel::project(const Eigen::Vector3d &X, double &u, double &v) const
{
	Eigen::Vector3d p = R * (X - C);
	if (!(p.z() > 0))
		return false;
	double x = p.x() / p.z(), y = p.y() / p.z();
	double r2 = x * x + y * y;
	double f = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
	u = fx * x * f + cx + fx * (2 * p1 * x * y + p2 * (r2 + 2 * x * x));
	v = fy * y * f + cy + fy * (p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
	return true;
}

} // namespace fringe
