// Camera calibration from images of a chessboard (docs/camera-calibration.md):
// intrinsics and distortion (k1, k2, p1, p2, k3) with OpenCV's corner
// detector and cv::calibrateCamera, then the pose of the camera relative to
// the reference plane from one view of the board lying on it (solvePnP).
//
// Plane frame: z = 0 on the reference plane, z up; origin below the board's
// first inner corner, x along its first row of corners. A board point
// (i s, j s, 0) in OpenCV's board frame (z into the board) is at
// (i s, -j s, thickness) in the plane frame.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera_model.hpp"
#include "core/status.hpp"

namespace fringe::calib {

struct BoardSpec {
	int cols = 9, rows = 6;    // inner corners
	double square_mm = 8;      // side of one square
	double thickness_mm = 3;   // the board's top face above the plane when lying on it
};

// One image with the board: the corners found (cols * rows, OpenCV order).
struct BoardView {
	std::string name;            // the file (or scene) it came from, for messages
	std::vector<cv::Point2f> corners;
	double blur_px = 0;          // estimated edge blur (Gaussian sigma, px)
	double rms_px = 0;           // reprojection RMS after the calibration
	double tilt_deg = 0;         // board normal vs the optical axis
	std::vector<cv::Point2f> residual; // per corner, measured - reprojected (px)
};

struct CameraCalibOptions {
	BoardSpec board;
	int min_views = 5;
	double max_blur_px = 2.5;     // views blurred more than this are refused
	double max_saturated = 0.02;  // fraction of the board's pixels at 255
	double min_tilt_deg = 10;     // at least one view tilted more (else focal length is undetermined)
	int coverage_cells = 3;       // the image in n x n regions, each must hold corners
	int coverage_min_corners = 5;
	bool full_distortion = false; // fit p1, p2, k3 even where they do not lower the RMS
};

struct CameraCalibReport {
	std::vector<BoardView> views;
	double rms_px = 0;                  // all corners of all views
	std::string distortion_terms;       // the terms fitted ("k1 k2", "k1 k2 p1 p2 k3"); the others are 0
	std::vector<std::string> uncovered; // image regions without corners ("top left", ...)
	BoardView plane;                    // the plane-pose view
	double plane_rms_px = 0;
	double camera_height_mm = 0;        // camera centre above the plane
};

// Finds the board in a BGR or grey 8-bit image: sub-pixel corners, blur and
// saturation checked. Error::Calibration naming `name` when the board is not
// found (absent, of another size, out of view), blurred or saturated.
Status find_board(const cv::Mat &image, const std::string &name, const CameraCalibOptions &opt, BoardView &out);

// OpenCV's pose (Rodrigues rvec, tvec: X_cam = R X_board + t) as Eigen.
void board_pose(const cv::Mat &rvec, const cv::Mat &tvec, Eigen::Matrix3d &R, Eigen::Vector3d &t);

// Error::Calibration unless n views reach opt.min_views.
Status enough_views(size_t n, const CameraCalibOptions &opt);

// The image in opt.coverage_cells x coverage_cells regions: those holding
// fewer than opt.coverage_min_corners corners of the views ("top left", ...).
std::vector<std::string> uncovered_regions(const std::vector<BoardView> &views, cv::Size size,
					   const CameraCalibOptions &opt);

// Intrinsics and distortion from the views (each from find_board; k1, k2
// always, p1, p2 and k3 where they lower the RMS by 5 %), then
// the plane pose from plane_view. Fills cam (width, height, fx .. k3, R, C)
// and rep. Error::Calibration: too few views, degenerate poses (none
// tilted), a failed fit, a camera not above the plane.
Status calibrate_camera(const std::vector<BoardView> &views, const BoardView &plane_view, cv::Size image_size,
			const CameraCalibOptions &opt, CameraModel &cam, CameraCalibReport &rep);

// The camera file: OpenCV's calibration YAML (image_width, image_height,
// camera_matrix, distortion_coefficients [k1 k2 p1 p2 k3]) plus plane_R,
// plane_t (X_cam = plane_R X_plane + plane_t, mm). save writes atomically;
// load checks sizes and the model (CameraModel::check): Error::NotFound,
// Error::BadInput (malformed) or Error::Calibration (a model that fails).
Status save_camera_file(const std::string &path, const CameraModel &cam, const CameraCalibReport *rep);
Status load_camera_file(const std::string &path, CameraModel &cam);

} // namespace fringe::calib
