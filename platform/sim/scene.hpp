// The simulated head's scene: projector, camera, radiometry, objects and the
// fault configuration, loaded from a YAML scene file (platform/sim/README.md
// documents the format).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera_model.hpp"
#include "core/status.hpp"
#include "platform/sim/geometry.hpp"

namespace fringe::sim {

// Pinhole projector, same conventions as fringe::CameraModel: R maps world to
// projector coordinates (z forward along the throw, x to the right of the
// image, y down), C is the optical centre (mm), and pixel (u, v) of the
// projected image has its centre at (u, v) (OpenCV). The principal point may
// lie far off the image centre (a projector's lens offset).
struct Projector {
	uint32_t width = 1024, height = 768;
	double fx = 2800, fy = 2800, cx = 512, cy = 691.2;
	Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
	Eigen::Vector3d C = Eigen::Vector3d::Zero();
	// World point to projector pixel; false when behind the projector.
	bool project(const Eigen::Vector3d &X, double &u, double &v) const;
};

// Light and sensor: the chain pattern value -> gamma -> crosstalk -> albedo ->
// ambient -> gain -> blur -> noise -> 8 bits (render.hpp).
struct Radiometry {
	Eigen::Vector3d gamma = Eigen::Vector3d::Constant(2.2); // projector gamma per channel (R, G, B)
	// crosstalk(c, p): response of camera channel c (R, G, B) to projector channel p.
	Eigen::Matrix3d crosstalk = Eigen::Matrix3d::Identity();
	Eigen::Vector3d ambient = Eigen::Vector3d::Constant(0.02); // ambient irradiance, fraction of full projector white
	double gain = 0.72;           // DN = 255 * gain * radiance, at the nominal exposure
	double exposure_us = 10000;   // nominal exposure (CameraConfig.exposure_us scales the gain)
	bool lambert = true;          // projector irradiance times cos(incidence)
	double blur_sigma_px = 0.7;   // camera defocus, Gaussian sigma in camera pixels (0 = none)
	double electrons_per_dn = 40; // shot noise: Poisson in electrons (0 = no shot noise)
	double read_noise_dn = 2.0;   // Gaussian read noise sigma, DN
	double black_level_dn = 0;    // offset added before quantisation, DN
};

struct RenderSettings {
	int supersample = 3;          // s x s stratified samples per pixel at edges (1..4)
	bool supersample_all = false; // every pixel (slow), not only where neighbours differ
	double depth_jump_mm = 1.0;   // a neighbour farther apart than this along the ray marks an edge
	unsigned threads = 0;         // 0 = every core
};

// Faults for the board's devices; every decision is drawn from the seed.
// Rates are probabilities per frame / edge / call.
struct FaultConfig {
	double drop_rate = 0;         // camera frame lost: its sequence number is skipped
	double late_rate = 0;         // frame delivered late_ms late (a Timeout if beyond the wait)
	double late_ms = 200;
	double duplicate_rate = 0;    // the previous frame delivered again (same sequence and pixels)
	double stale_rate = 0;        // exposure started before the last pattern went on (shows the old one)
	double exposure_drift = 0;    // gain changes by this fraction per delivered frame (0.01 = +1 %/frame)
	double saturate_rate = 0;     // frame exposed saturate_gain times too long
	double saturate_gain = 4;
	double trigger_jitter_us = 0; // Gaussian sigma on trigger edge timestamps
	double trigger_miss_rate = 0; // pattern goes on without an edge
	double trigger_double_rate = 0; // a second edge follows after trigger_double_us
	double trigger_double_us = 500;
	double usb_error_rate = 0;    // a projector control call fails with a device error
	bool usb_open_fails = false;  // the projector controller cannot be opened
	bool any() const;
};

// An albedo image laid on a planar face: texel (c, r) covers the square
// origin + [c, c+1) du + [r, r+1) dv (world mm), its value at its centre;
// between centres bilinear, beyond the last ones the edge texel. A point
// whose projection falls outside the image keeps the object's own albedo.
struct Texture {
	cv::Mat rgb;              // CV_32FC3, R, G, B reflectance factors 0..1
	Eigen::Vector3d origin = Eigen::Vector3d::Zero(), du = Eigen::Vector3d::UnitX(), dv = Eigen::Vector3d::UnitY();
	// The factor at world point X (1, 1, 1 outside the image).
	Eigen::Vector3d at(const Eigen::Vector3d &X) const;
};

struct Object {
	std::string name;
	std::string type;
	std::shared_ptr<const Shape> shape;
	Eigen::Vector3d albedo = Eigen::Vector3d::Constant(0.85); // camera-channel reflectance R, G, B
	std::shared_ptr<const Texture> texture; // times albedo where it covers the surface (null: none)
};

struct Scene {
	std::string name;   // "name" key, else the file's stem
	std::string path;
	Projector projector;
	CameraModel camera;
	Radiometry radiometry;
	RenderSettings render;
	FaultConfig faults;
	std::vector<Object> objects;
};

// Loads a scene file (and its includes). Error::NotFound for a missing file,
// Error::BadInput for a malformed or inconsistent one.
Status load_scene(const std::string &path, Scene &out);
// Reads a fault configuration: a file whose top level is the faults map, or
// a scene file with a "faults" map.
Status load_faults(const std::string &path, FaultConfig &out);

// Orientation for a camera or projector: looking from `from` at `at`, with
// `right` (world direction) as close as possible to the image's +x. Returns
// the world-to-device rotation.
Eigen::Matrix3d look_at(const Eigen::Vector3d &from, const Eigen::Vector3d &at, const Eigen::Vector3d &right);

} // namespace fringe::sim
