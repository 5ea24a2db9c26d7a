// CameraModel: a calibrated pinhole camera in the scanner's world frame,
// for turning a pixel and a height into a metric 3D point (docs/method.md §4.3,
// "x and y of each point follow from the camera ray and the height").
//
// World frame: the reference plane is z = 0, z points up towards the
// projector and camera, millimetres. Pixel coordinates follow OpenCV: pixel
// (u, v) has its centre at (u, v), u to the right, v down.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace fringe {

struct CameraModel {
	uint32_t width = 0, height = 0;
	double fx = 0, fy = 0, cx = 0, cy = 0; // intrinsics, px
	double k1 = 0, k2 = 0;                  // radial distortion of normalised coordinates
	Eigen::Matrix3d R = Eigen::Matrix3d::Identity(); // world -> camera rotation (camera z looks forward)
	Eigen::Vector3d C = Eigen::Vector3d::Zero();     // camera centre in the world, mm

	bool valid() const { return width > 0 && height > 0 && fx > 0 && fy > 0; }
	// Unit direction, in the world, of the ray through pixel (u, v).
	Eigen::Vector3d ray(double u, double v) const;
	// Where that ray meets the plane z = h (mm). Returns false when it does
	// not (ray parallel to the plane or pointing away).
	bool point_at_height(double u, double v, double h, Eigen::Vector3d &out) const;
	// Projects a world point to pixel coordinates (with distortion). Returns
	// false when the point is behind the camera.
	bool project(const Eigen::Vector3d &X, double &u, double &v) const;
};

} // namespace fringe
