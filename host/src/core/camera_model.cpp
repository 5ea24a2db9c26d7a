#include "core/camera_model.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace fringe {

Eigen::Vector3d CameraModel::ray(double u, double v) const
{
	// Undistort: solve xd = x (1 + k1 r^2 + k2 r^4) for x by fixed-point
	// iteration (converges for the mild distortion of machine-vision lenses).
	double xd = (u - cx) / fx, yd = (v - cy) / fy;
	double x = xd, y = yd;
	for (int i = 0; i < 20; i++) {
		double r2 = x * x + y * y;
		double f = 1.0 + k1 * r2 + k2 * r2 * r2;
		x = xd / f;
		y = yd / f;
	}
	Eigen::Vector3d d = R.transpose() * Eigen::Vector3d(x, y, 1.0);
	return d.normalized();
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
	double f = 1.0 + k1 * r2 + k2 * r2 * r2;
	u = fx * x * f + cx;
	v = fy * y * f + cy;
	return true;
}

} // namespace fringe
