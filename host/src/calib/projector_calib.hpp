// Projector calibration from board views under the fringe pattern
// (docs/camera-calibration.md, "The projector"): with the camera calibrated,
// every board corner is a known point in the plane frame and the decoded
// phase around it gives its projector coding position (column for vertical
// fringes). Each such observation puts the point on one plane through the
// projector's centre; the planes of many points at different depths fix the
// projector as a one-dimensional camera: its rotation, its focal length and
// principal point along the coding axis, and the line its centre lies on.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "calib/camera_calib.hpp"
#include "calib/fit.hpp"
#include "core/camera_model.hpp"
#include "core/status.hpp"

namespace fringe::calib {

// The projector as the coding positions see it. Frame: the plane frame of
// the camera model (z = 0 on the reference plane, z up, mm). A world point X
// is at projector coding position f * (a . (X - C)) / (r3 . (X - C)) + c, a
// and r3 the rows `coding_axis` and 2 of R. The centre's position along the
// projector's other image axis (R's remaining row) does not change any
// coding position: C is the point of that line nearest the camera centre.
struct ProjectorModel {
	bool fitted = false;
	int coding_axis = 0;      // 0: columns code (vertical fringes), 1: rows
	double f_px = 0;          // focal length along the coding axis, projector px
	double c_px = 0;          // principal point along the coding axis, projector px
	Eigen::Matrix3d R = Eigen::Matrix3d::Identity(); // plane frame -> projector (z along the throw)
	Eigen::Vector3d C = Eigen::Vector3d::Zero();     // centre, mm (see above)
	double rms_px = 0;        // coding-position residual of the fit, projector px
	int views = 0;
	long corners = 0;
	// Angle between the projector's optical axis and the plane's normal
	// (the geometric model assumes 0), degrees.
	double tilt_deg() const;
	// Coding position of a point (false behind the projector).
	bool code(const Eigen::Vector3d &X, double &px) const;
};

// One board view under the pattern: its corners in the plane frame, where
// the camera saw them and their coding positions. fit_projector refines X
// (the board's pose) and fills code_residual.
struct ProjectorView {
	std::string name;
	std::vector<Eigen::Vector3d> X;
	std::vector<cv::Point2f> px;      // the corners in the camera image (empty: X taken as exact)
	std::vector<double> code_px;
	std::vector<double> code_residual; // after the fit: fitted - observed coding position, projector px
};

struct ProjectorCalibOptions {
	int min_views = 4;
	double min_valid = 0.8;        // fraction of a view's corners that need a decoded phase around them
	double min_normal_spread_deg = 8; // the board normals must differ by this much (else degenerate)
};

// A view from its corners (find_board on the frame lit white by the
// projector) and the phase (fringes, NaN where invalid) of the frame under
// the pattern: the board's pose (solvePnP with cam), and per corner the
// coding position phase * period_px - 0.5 of a projective model of the
// phase fitted over the board (a plane: exact for a pinhole projector),
// evaluated at the corner. Error::Calibration naming the view: too few
// corners with a decoded phase, a pose that cannot be solved.
Status projector_view(const cv::Mat &phase, const CameraModel &cam, const BoardView &corners, const BoardSpec &board,
		      double period_px, const ProjectorCalibOptions &opt, ProjectorView &out);

// Fits the projector: a linear start (the 2 x 4 rows of the projection
// matrix that the coding positions see), then Gauss-Newton on the rotation,
// f, c and the two observable parts of the centre. Then, for views with
// their image corners, one joint refinement of the projector and every
// board's pose against both the camera's corners and the coding positions
// (each weighted by its RMS): the projector, as a second view, fixes the
// boards' tilts that a narrow camera sees poorly. The views' X are replaced
// by the refined poses' corners. Error::Calibration: too few views,
// degenerate poses (board normals nearly parallel), a fit that fails or
// puts the projector below the plane.
Status fit_projector(std::vector<ProjectorView> &views, int coding_axis, const CameraModel &cam,
		     const ProjectorCalibOptions &opt, ProjectorModel &out);

// The geometric model (fit.hpp) from a fitted projector and the camera: the
// coding axis on the plane from the projector's rotation, X_p and h_p from
// its centre, C_s and h_c from the camera's, s = A + B phi by least squares
// over the reference pixels (ref_phase, fringes); ref_fit_rms_fringes is
// the reference phase against that line.
Status geometric_from_projector(const ProjectorModel &p, const CameraModel &cam, double period_px,
				const cv::Mat &ref_phase, GeometricModel &out);

} // namespace fringe::calib
