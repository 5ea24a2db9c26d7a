// CameraModel: a calibrated pinhole camera in the scanner's world frame,
// for turning a pixel and a height into a metric 3D point (docs/method.md §4.3,
// "x and y of each point follow from the camera ray and the height").
//
// World frame: the reference plane is z = 0, z points up towards the
// projector and camera, millimetres. Pixel coordinates follow OpenCV: pixel
// (u, v) has its centre at (u, v), u to the right, v down. Distortion is
// OpenCV's five-coefficient model (k1, k2, p1, p2, k3) of normalised
// coordinates (docs/camera-calibration.md).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "core/status.hpp"

namespace fringe {

struct CameraModel {
	uint32_t width = 0, height = 0;
	double fx = 0, fy = 0, cx = 0, cy = 0; // intrinsics, px
	double k1 = 0, k2 = 0, k3 = 0;         // radial distortion of normalised coordinates
	double p1 = 0, p2 = 0;                 // tangential (decentring) distortion
	Eigen::Matrix3d R = Eigen::Matrix3d::Identity(); // world -> camera rotation (camera z looks forward)
	Eigen::Vector3d C = Eigen::Vector3d::Zero();     // camera centre in the world, mm

	bool valid() const { return width > 0 && height > 0 && fx > 0 && fy > 0; }
	// Something was set (a zero model means "no camera").
	bool present() const { return width || height || fx != 0 || fy != 0; }
	// Every check a loaded model must pass: sizes, finite values, fx, fy > 0,
	// R a rotation, the camera above the plane (C_z > 0) looking down at it.
	// Error::Calibration naming the first failure; `what` prefixes it.
	Status check(const std::string &what) const;
	// Normalised ideal (x, y) -> distorted (xd, yd), and back (iterative).
	void distort(double x, double y, double &xd, double &yd) const;
	void undistort(double xd, double yd, double &x, double &y) const;
	// Unit direction, in the world, of the ray through pixel (u, v).
	Eigen::Vector3d ray(double u, double v) const;
	// ray() of the n pixels (u[i], v), n <= kRayLanes: the same operations
	// per pixel, interleaved (a whole camera's rays in a fraction of the time).
	static constexpr int kRayLanes = 8;
	void rays(const double *u, double v, int n, Eigen::Vector3d *out) const;
	// Where that ray meets the plane z = h (mm). Returns false when it does
	// not (ray parallel to the plane or pointing away).
	bool point_at_height(double u, double v, double h, Eigen::Vector3d &out) const;
	// Projects a world point to pixel coordinates (with distortion). Returns
	// false when the point is behind the camera.
	bool project(const Eigen::Vector3d &X, double &u, double &v) const;
};

} // namespace fringe
