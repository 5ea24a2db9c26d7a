// Calibration fits (docs/method.md §4 to §6): the smooth phase model of a
// plane, the phase-error metric, the thesis's geometric model and the
// per-pixel phase-height model.
//
// Phases here are absolute phases in fringes (double, NaN where invalid), as
// phase_to_fringes() returns them; heights are millimetres above the
// reference plane z = 0.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera_model.hpp"
#include "core/status.hpp"

namespace fringe::calib {

// Pixel coordinates the phase models are written in: undistorted normalised
// camera coordinates when a camera model is known (a plane's phase is then an
// exact projective function of them for any pinhole projector and camera),
// else the pixel scaled by the image width around the image centre.
class PixelFrame {
public:
	PixelFrame() = default;
	PixelFrame(uint32_t width, uint32_t height, const CameraModel *camera);
	void map(int u, int v, double &x, double &y) const; // pixel (u, v) inside the frame
	uint32_t width() const { return w_; }
	uint32_t height() const { return h_; }
	bool uses_camera() const { return use_cam_; }

private:
	uint32_t w_ = 0, h_ = 0;
	bool use_cam_ = false;
	cv::Mat xy_; // CV_64FC2 normalised coordinates per pixel (camera case), computed once
};

// phi(x, y) = (p0 + p1 x + p2 y) / (1 + p3 x + p4 y), fringes.
struct ProjectivePhase {
	double p[5] = {0, 0, 0, 0, 0};
	bool uses_camera = false; // coordinates are PixelFrame's camera-normalised ones
	double eval(double x, double y) const { return (p[0] + p[1] * x + p[2] * y) / (1.0 + p[3] * x + p[4] * y); }
	// The model on every pixel of the frame (CV_64FC1).
	cv::Mat render(const PixelFrame &frame) const;
};

// The phase error of a plane (docs/method.md §6): measured minus the
// best-fit smooth model, over inliers. Percentages are of one fringe (2 pi).
struct PhaseError {
	double mape_percent = 0;  // mean absolute
	double std_percent = 0;   // standard deviation
	double mxape_percent = 0; // maximum absolute
	double rms_percent = 0;
	double mean_rad = 0, std_rad = 0, max_rad = 0; // the same, in radians (mean of |e|)
	long pixels = 0;   // inliers the statistics are over
	long outliers = 0; // valid pixels off the model by more than the outlier bound (order errors)
};

// Pixels farther than this from the model (fringes) are order errors, not
// phase errors: counted as outliers and left out of the statistics.
constexpr double kOutlierFringes = 0.25;

// Fits the projective model to the finite pixels of phase (CV_64FC1,
// fringes), robustly (Gauss-Newton from a linear start, then outliers
// dropped and refitted). Subsamples with `step` for speed (1 = every pixel).
// Error::NoFringes when fewer than 100 pixels are usable.
Status fit_projective(const cv::Mat &phase, const PixelFrame &frame, ProjectivePhase &model, int step = 1);

// The metric of section 6 for a measured plane phase against a model; the
// residual (measured - model, fringes, NaN where invalid or an outlier) is
// returned in residual if non-null.
PhaseError phase_error(const cv::Mat &phase, const PixelFrame &frame, const ProjectivePhase &model,
		       cv::Mat *residual = nullptr);

// A target of known height for the fits: its decoded phase (fringes) and
// which pixels stand at height_mm (an empty mask means every valid pixel).
struct HeightTarget {
	std::string name;
	double height_mm = 0;
	cv::Mat phase; // CV_64FC1, NaN where invalid
	cv::Mat mask;  // CV_8UC1 or empty
};

// The thesis's geometric model in the plane spanned by the coding axis s (on
// the reference plane) and z. The projector's centre is at (X_p, h_p) in that
// plane, the camera's at (C_s, h_c), q = C_s - X_p. The projector ray of
// absolute phase phi meets the reference plane at s = A + B phi (the thesis's
// set-up: projector axis normal to the plane, so this is linear); its
// angle's tangent is u = (s - X_p) / h_p = u0 + u1 phi.
// Height of a pixel (docs/method.md §1): h = h_p (u_obj - u_ref) / (u_obj + (q - x_R) / h_c),
// which per pixel is 1 / h = a + b / d with a = 1 / h_p.
struct GeometricModel {
	double h_p = 0, h_c = 0, q = 0; // mm
	double X_p = 0, C_s = 0;        // mm, along the coding axis
	double A = 0, B = 0;            // mm, mm per fringe: s = A + B phi on the plane
	double u0 = 0, u1 = 0;          // phase-to-angle: u = u0 + u1 phi (u1 per fringe)
	double axis[2] = {1, 0};        // coding axis on the plane (unit, world x, y)
	bool h_c_fitted = false;        // false: h_c taken from the camera model (one height only)
	double ref_fit_rms_fringes = 0; // reference phase vs A + B phi: how well the thesis's set-up holds
	std::vector<double> target_rms_mm; // height residual per target
	// Per-pixel 1/h = a + b/d for a pixel whose ray meets the plane at
	// (X, Y) and whose reference phase is phi_ref.
	void ab(double X, double Y, double phi_ref, double &a, double &b) const;
};

// Fits the geometric model by least squares from the reference phase (the
// smooth model or the measured map, fringes), the camera-to-plane mapping
// and one or more targets of known height. With a single height h_c is taken
// from the camera model (one flat height cannot separate h_p from h_c: the
// normal equations are rank 2); with two or more, h_c is fitted too.
Status fit_geometric(const cv::Mat &ref_phase, const CameraModel &camera, const std::vector<HeightTarget> &targets,
		     GeometricModel &model);

// Per-pixel a, b maps (CV_64FC1, NaN where unknown) from a geometric model.
void geometric_ab(const GeometricModel &model, const CameraModel &camera, const cv::Mat &ref_phase, cv::Mat &a,
		  cv::Mat &b);

// Residual report of the per-pixel model.
struct PerPixelReport {
	std::vector<double> plane_rms_mm;  // per target: RMS of predicted - known height over fitted pixels
	std::vector<double> plane_mean_mm; // per target: mean of predicted - known
	double rms_mm = 0;                 // over all targets and pixels
	long pixels = 0;                   // pixels with a fit
	long rejected = 0;                 // plane samples the robust fit dropped
};

// Per pixel, 1/h = a + b/d from the reference and >= 2 targets (d = phi -
// phi_ref, fringes), weighted so that the residual is in height, with a
// Huber-style reweighting when there are 3 or more targets. a, b get
// CV_64FC1 maps, NaN where fewer than 2 targets are valid.
Status fit_per_pixel(const cv::Mat &ref_phase, const std::vector<HeightTarget> &targets, cv::Mat &a, cv::Mat &b,
		     PerPixelReport &report);

// Height from 1/h = a + b/d (double, for reports and tests).
inline double height_from_ab(double a, double b, double d) { return d / (a * d + b); }

} // namespace fringe::calib
