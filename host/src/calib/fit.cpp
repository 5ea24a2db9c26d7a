#include "calib/fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace fringe::calib {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double median(std::vector<double> v)
{
	if (v.empty())
		return kNaN;
	size_t m = v.size() / 2;
	std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
	return v[m];
}

} // namespace

PixelFrame::PixelFrame(uint32_t width, uint32_t height, const CameraModel *camera)
	: w_(width), h_(height), use_cam_(camera && camera->valid() && camera->width == width &&
					  camera->height == height)
{
	if (!use_cam_)
		return;
	xy_.create(static_cast<int>(height), static_cast<int>(width), CV_64FC2);
	for (int v = 0; v < xy_.rows; v++)
		for (int u = 0; u < xy_.cols; u++) {
			// Undistorted normalised coordinates: the ray in camera axes.
			Eigen::Vector3d r = camera->R * camera->ray(u, v);
			xy_.at<cv::Vec2d>(v, u) = cv::Vec2d(r.x() / r.z(), r.y() / r.z());
		}
}

void PixelFrame::map(int u, int v, double &x, double &y) const
{
	if (use_cam_) {
		const cv::Vec2d &p = xy_.at<cv::Vec2d>(v, u);
		x = p[0];
		y = p[1];
	} else {
		x = (u - 0.5 * w_) / w_;
		y = (v - 0.5 * h_) / w_;
	}
}

cv::Mat ProjectivePhase::render(const PixelFrame &frame) const
{
	cv::Mat out(static_cast<int>(frame.height()), static_cast<int>(frame.width()), CV_64FC1);
	for (int v = 0; v < out.rows; v++) {
		double *o = out.ptr<double>(v);
		for (int u = 0; u < out.cols; u++) {
			double x, y;
			frame.map(u, v, x, y);
			o[u] = eval(x, y);
		}
	}
	return out;
}

namespace {

struct Sample {
	double x, y, phi;
};

// Gauss-Newton on r = phi - model over the samples.
void gauss_newton(const std::vector<Sample> &s, ProjectivePhase &m, int iters)
{
	for (int it = 0; it < iters; it++) {
		Eigen::Matrix<double, 5, 5> JtJ = Eigen::Matrix<double, 5, 5>::Zero();
		Eigen::Matrix<double, 5, 1> Jtr = Eigen::Matrix<double, 5, 1>::Zero();
		for (const Sample &q : s) {
			double D = 1.0 + m.p[3] * q.x + m.p[4] * q.y;
			double N = m.p[0] + m.p[1] * q.x + m.p[2] * q.y;
			double r = q.phi - N / D;
			Eigen::Matrix<double, 5, 1> J;
			J << 1 / D, q.x / D, q.y / D, -N * q.x / (D * D), -N * q.y / (D * D);
			JtJ.selfadjointView<Eigen::Lower>().rankUpdate(J);
			Jtr += J * r;
		}
		JtJ = JtJ.selfadjointView<Eigen::Lower>();
		Eigen::Matrix<double, 5, 1> dp = JtJ.ldlt().solve(Jtr);
		for (int i = 0; i < 5; i++)
			m.p[i] += dp(i);
		if (dp.norm() < 1e-12 * (1 + std::abs(m.p[0])))
			break;
	}
}

} // namespace

Status fit_projective(const cv::Mat &phase, const PixelFrame &frame, ProjectivePhase &model, int step)
{
	if (phase.type() != CV_64FC1 || static_cast<uint32_t>(phase.cols) != frame.width() ||
	    static_cast<uint32_t>(phase.rows) != frame.height())
		return {Error::Internal, "fit_projective: phase map does not match the frame"};
	step = std::max(1, step);
	std::vector<Sample> s;
	for (int v = 0; v < phase.rows; v += step) {
		const double *p = phase.ptr<double>(v);
		for (int u = 0; u < phase.cols; u += step) {
			if (!std::isfinite(p[u]))
				continue;
			Sample q;
			frame.map(u, v, q.x, q.y);
			q.phi = p[u];
			s.push_back(q);
		}
	}
	if (s.size() < 100)
		return {Error::NoFringes, "too few decoded pixels (" + std::to_string(s.size()) + ") to fit the plane's phase"};
	// Linear start: phi (1 + p3 x + p4 y) = p0 + p1 x + p2 y.
	Eigen::Matrix<double, 5, 5> AtA = Eigen::Matrix<double, 5, 5>::Zero();
	Eigen::Matrix<double, 5, 1> Atb = Eigen::Matrix<double, 5, 1>::Zero();
	for (const Sample &q : s) {
		Eigen::Matrix<double, 5, 1> a;
		a << 1, q.x, q.y, -q.phi * q.x, -q.phi * q.y;
		AtA += a * a.transpose();
		Atb += a * q.phi;
	}
	Eigen::Matrix<double, 5, 1> p0 = AtA.ldlt().solve(Atb);
	ProjectivePhase m;
	m.uses_camera = frame.uses_camera();
	for (int i = 0; i < 5; i++)
		m.p[i] = p0(i);
	gauss_newton(s, m, 8);
	// Drop order errors and far outliers, refit.
	for (int round = 0; round < 2; round++) {
		std::vector<double> ar;
		ar.reserve(s.size());
		for (const Sample &q : s)
			ar.push_back(std::abs(q.phi - m.eval(q.x, q.y)));
		double mad = median(ar);
		double lim = std::min(kOutlierFringes, std::max(6.0 * 1.4826 * mad, 0.01));
		std::vector<Sample> keep;
		keep.reserve(s.size());
		for (size_t i = 0; i < s.size(); i++)
			if (ar[i] <= lim)
				keep.push_back(s[i]);
		if (keep.size() < 100 || keep.size() == s.size())
			break;
		s.swap(keep);
		gauss_newton(s, m, 6);
	}
	for (double p : m.p)
		if (!std::isfinite(p))
			return {Error::NoFringes, "the plane's phase does not fit a smooth model"};
	model = m;
	return Status::ok();
}

PhaseError phase_error(const cv::Mat &phase, const PixelFrame &frame, const ProjectivePhase &model, cv::Mat *residual)
{
	PhaseError e;
	if (residual)
		residual->create(phase.size(), CV_64FC1);
	double sum = 0, sum2 = 0, sabs = 0, mx = 0;
	for (int v = 0; v < phase.rows; v++) {
		const double *p = phase.ptr<double>(v);
		double *r = residual ? residual->ptr<double>(v) : nullptr;
		for (int u = 0; u < phase.cols; u++) {
			double d = kNaN;
			if (std::isfinite(p[u])) {
				double x, y;
				frame.map(u, v, x, y);
				d = p[u] - model.eval(x, y);
				if (std::abs(d) > kOutlierFringes) {
					e.outliers++;
					d = kNaN;
				} else {
					e.pixels++;
					sum += d;
					sum2 += d * d;
					sabs += std::abs(d);
					mx = std::max(mx, std::abs(d));
				}
			}
			if (r)
				r[u] = d;
		}
	}
	if (e.pixels > 0) {
		double n = static_cast<double>(e.pixels);
		double mean = sum / n;
		double var = std::max(0.0, sum2 / n - mean * mean);
		e.mape_percent = 100.0 * sabs / n;
		e.std_percent = 100.0 * std::sqrt(var);
		e.rms_percent = 100.0 * std::sqrt(sum2 / n);
		e.mxape_percent = 100.0 * mx;
		e.mean_rad = 2 * M_PI * sabs / n;
		e.std_rad = 2 * M_PI * std::sqrt(var);
		e.max_rad = 2 * M_PI * mx;
	}
	return e;
}

// ---- geometric model ------------------------------------------------------

void GeometricModel::ab(double X, double Y, double phi_ref, double &a, double &b) const
{
	// From x_R + (C_s - x_R) h / h_c = s(phi) + (X_p - s(phi)) h / h_p with
	// s(phi) = A + B phi and s(phi_ref) = x_R on the plane:
	//   -B d = h (K - s(phi) / h_p + s_R / h_c),  K = X_p / h_p - C_s / h_c,
	// so 1 / h = 1 / h_p - (K - s(phi_ref) / h_p + s_R / h_c) / (B d).
	double K = X_p / h_p - C_s / h_c;
	double sR = axis[0] * X + axis[1] * Y;
	a = 1.0 / h_p;
	b = -(K - (A + B * phi_ref) / h_p + sR / h_c) / B;
}

Status fit_geometric(const cv::Mat &ref_phase, const CameraModel &camera, const std::vector<HeightTarget> &targets,
		     GeometricModel &out)
{
	if (!camera.valid() || camera.width != static_cast<uint32_t>(ref_phase.cols) ||
	    camera.height != static_cast<uint32_t>(ref_phase.rows))
		return {Error::Calibration, "the geometric model needs the camera-to-plane mapping (a camera model of the "
					    "frame's size)"};
	if (targets.empty())
		return {Error::Calibration, "the geometric model needs one object of known height"};
	const int step = 2;
	// 1. The reference plane: phi_ref = c0 + c1 X + c2 Y on the plane.
	cv::Mat PX(ref_phase.size(), CV_64FC2, cv::Scalar(kNaN, kNaN));
	Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
	Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
	long n = 0;
	for (int v = 0; v < ref_phase.rows; v += step)
		for (int u = 0; u < ref_phase.cols; u += step) {
			Eigen::Vector3d X;
			if (!camera.point_at_height(u, v, 0.0, X))
				continue;
			PX.at<cv::Vec2d>(v, u) = cv::Vec2d(X.x(), X.y());
			double phi = ref_phase.at<double>(v, u);
			if (!std::isfinite(phi))
				continue;
			Eigen::Vector3d a(1, X.x(), X.y());
			AtA += a * a.transpose();
			Atb += a * phi;
			n++;
		}
	if (n < 100)
		return {Error::Calibration, "the reference plane has too few decoded pixels"};
	Eigen::Vector3d c = AtA.ldlt().solve(Atb);
	double cn = std::hypot(c(1), c(2));
	if (!(cn > 0))
		return {Error::Calibration, "the reference phase does not vary over the plane"};
	GeometricModel m;
	m.axis[0] = c(1) / cn;
	m.axis[1] = c(2) / cn;
	m.B = 1.0 / cn;
	m.A = -c(0) / cn;
	double ss = 0;
	for (int v = 0; v < ref_phase.rows; v += step)
		for (int u = 0; u < ref_phase.cols; u += step) {
			double phi = ref_phase.at<double>(v, u);
			cv::Vec2d X = PX.at<cv::Vec2d>(v, u);
			if (std::isfinite(phi) && std::isfinite(X[0])) {
				double r = phi - (c(0) + c(1) * X[0] + c(2) * X[1]);
				ss += r * r;
			}
		}
	m.ref_fit_rms_fringes = std::sqrt(ss / n);
	m.C_s = m.axis[0] * camera.C.x() + m.axis[1] * camera.C.y();
	const double hc0 = camera.C.z();

	// 2. The targets: -B d = h (K - (s_ref + B d) / h_p + s_R / h_c),
	// linear in (K, 1/h_p, 1/h_c).
	std::vector<double> heights;
	for (const HeightTarget &t : targets) {
		if (t.phase.size() != ref_phase.size())
			return {Error::Calibration, "target " + t.name + ": phase map has the wrong size"};
		if (!(t.height_mm > 0) && !(t.height_mm < 0))
			return {Error::Calibration, "target " + t.name + ": its known height must not be zero"};
		bool dup = false;
		for (double h : heights)
			dup |= std::abs(h - t.height_mm) < 1e-6;
		if (!dup)
			heights.push_back(t.height_mm);
	}
	const bool full = heights.size() >= 2;
	struct Row {
		double h, sref, Bd, sR;
		size_t t;
	};
	std::vector<Row> rows;
	for (size_t ti = 0; ti < targets.size(); ti++) {
		const HeightTarget &t = targets[ti];
		for (int v = 0; v < ref_phase.rows; v += step)
			for (int u = 0; u < ref_phase.cols; u += step) {
				double pr = ref_phase.at<double>(v, u), po = t.phase.at<double>(v, u);
				cv::Vec2d X = PX.at<cv::Vec2d>(v, u);
				if (!std::isfinite(pr) || !std::isfinite(po) || !std::isfinite(X[0]))
					continue;
				if (!t.mask.empty() && !t.mask.at<uint8_t>(v, u))
					continue;
				Row r;
				r.h = t.height_mm;
				r.sref = m.A + m.B * pr;
				r.Bd = m.B * (po - pr);
				r.sR = m.axis[0] * X[0] + m.axis[1] * X[1];
				r.t = ti;
				rows.push_back(r);
			}
	}
	if (rows.size() < 50)
		return {Error::Calibration, "the known-height object has too few decoded pixels"};
	auto solve = [&](const std::vector<char> &use, Eigen::Vector3d &th) {
		if (full) {
			Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
			Eigen::Vector3d y = Eigen::Vector3d::Zero();
			for (size_t i = 0; i < rows.size(); i++) {
				if (!use[i])
					continue;
				const Row &r = rows[i];
				Eigen::Vector3d a(r.h, -r.h * (r.sref + r.Bd), r.h * r.sR);
				M += a * a.transpose();
				y += a * (-r.Bd);
			}
			th = M.ldlt().solve(y);
		} else {
			Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
			Eigen::Vector2d y = Eigen::Vector2d::Zero();
			for (size_t i = 0; i < rows.size(); i++) {
				if (!use[i])
					continue;
				const Row &r = rows[i];
				Eigen::Vector2d a(r.h, -r.h * (r.sref + r.Bd));
				M += a * a.transpose();
				y += a * (-r.Bd - r.h * r.sR / hc0);
			}
			Eigen::Vector2d s = M.ldlt().solve(y);
			th = Eigen::Vector3d(s(0), s(1), 1.0 / hc0);
		}
	};
	auto height_of = [&](const Row &r, const Eigen::Vector3d &th) {
		// 1/h = 1/h_p - (K - s_ref/h_p + s_R/h_c) / (B d)
		double inv = th(1) - (th(0) - r.sref * th(1) + r.sR * th(2)) / r.Bd;
		return 1.0 / inv;
	};
	std::vector<char> use(rows.size(), 1);
	Eigen::Vector3d th;
	solve(use, th);
	// One robust pass: drop pixels off by more than 6 MAD (order errors at
	// the object's edges), refit.
	{
		std::vector<double> ae(rows.size());
		for (size_t i = 0; i < rows.size(); i++)
			ae[i] = std::abs(height_of(rows[i], th) - rows[i].h);
		double lim = std::max(6.0 * 1.4826 * median(ae), 0.02);
		for (size_t i = 0; i < rows.size(); i++)
			use[i] = ae[i] <= lim;
		solve(use, th);
	}
	if (!(th(1) > 0) || !(th(2) > 0) || !th.allFinite())
		return {Error::Calibration, "the geometric fit gave a projector or camera below the plane (h_p = " +
						    show(1 / th(1)) + " mm, h_c = " + show(1 / th(2)) +
						    " mm): check the known height and its sign"};
	m.h_p = 1.0 / th(1);
	m.h_c = 1.0 / th(2);
	m.h_c_fitted = full;
	m.X_p = m.h_p * (th(0) + m.C_s / m.h_c);
	m.q = m.C_s - m.X_p;
	m.u0 = (m.A - m.X_p) / m.h_p;
	m.u1 = m.B / m.h_p;
	m.target_rms_mm.assign(targets.size(), 0.0);
	std::vector<long> cnt(targets.size(), 0);
	for (size_t i = 0; i < rows.size(); i++) {
		if (!use[i])
			continue;
		double e = height_of(rows[i], th) - rows[i].h;
		m.target_rms_mm[rows[i].t] += e * e;
		cnt[rows[i].t]++;
	}
	for (size_t t = 0; t < targets.size(); t++) {
		m.target_rms_mm[t] = cnt[t] ? std::sqrt(m.target_rms_mm[t] / cnt[t]) : kNaN;
		if (!(m.target_rms_mm[t] < std::max(1.0, 0.05 * std::abs(targets[t].height_mm))))
			return {Error::Calibration, "target " + targets[t].name + " does not fit a height of " +
							    show(targets[t].height_mm) + " mm (residual " +
							    show(m.target_rms_mm[t]) +
							    " mm RMS): check the known height and its sign"};
	}
	out = m;
	return Status::ok();
}

void geometric_ab(const GeometricModel &model, const CameraModel &camera, const cv::Mat &ref_phase, cv::Mat &a,
		  cv::Mat &b)
{
	a.create(ref_phase.size(), CV_64FC1);
	b.create(ref_phase.size(), CV_64FC1);
	for (int v = 0; v < ref_phase.rows; v++)
		for (int u = 0; u < ref_phase.cols; u++) {
			double pr = ref_phase.at<double>(v, u);
			Eigen::Vector3d X;
			double aa = kNaN, bb = kNaN;
			if (std::isfinite(pr) && camera.point_at_height(u, v, 0.0, X))
				model.ab(X.x(), X.y(), pr, aa, bb);
			a.at<double>(v, u) = aa;
			b.at<double>(v, u) = bb;
		}
}

// ---- per-pixel model ------------------------------------------------------

namespace {

// Weighted least squares of 1/h = a + b/d with weight h^4 (so that the
// residual is approximately in height: dh = h^2 d(1/h)).
bool fit_ab(const double *h, const double *d, const char *use, int n, double &a, double &b)
{
	double S00 = 0, S01 = 0, S11 = 0, y0 = 0, y1 = 0;
	int k = 0;
	for (int i = 0; i < n; i++) {
		if (!use[i])
			continue;
		double w = h[i] * h[i] * h[i] * h[i];
		double x = 1.0 / d[i], y = 1.0 / h[i];
		S00 += w;
		S01 += w * x;
		S11 += w * x * x;
		y0 += w * y;
		y1 += w * x * y;
		k++;
	}
	if (k < 2)
		return false;
	double det = S00 * S11 - S01 * S01;
	if (!(std::abs(det) > 1e-300))
		return false;
	a = (S11 * y0 - S01 * y1) / det;
	b = (S00 * y1 - S01 * y0) / det;
	return std::isfinite(a) && std::isfinite(b) && b != 0.0;
}

} // namespace

Status fit_per_pixel(const cv::Mat &ref_phase, const std::vector<HeightTarget> &targets, cv::Mat &a, cv::Mat &b,
		     PerPixelReport &rep)
{
	const int T = static_cast<int>(targets.size());
	if (T < 2)
		return {Error::Calibration, "the per-pixel model needs at least two planes of known height"};
	for (const HeightTarget &t : targets) {
		if (t.phase.size() != ref_phase.size())
			return {Error::Calibration, "target " + t.name + ": phase map has the wrong size"};
		if (!(std::abs(t.height_mm) > 1e-6))
			return {Error::Calibration, "target " + t.name + ": its known height must not be zero"};
	}
	// A sample is a gross error if it is this far (mm) off the fit of the others.
	const double gross_mm = 0.5;
	a.create(ref_phase.size(), CV_64FC1);
	b.create(ref_phase.size(), CV_64FC1);
	rep = PerPixelReport();
	std::vector<double> ss(T, 0.0), sm(T, 0.0);
	std::vector<long> cnt(T, 0);
	std::vector<double> h(T), d(T);
	std::vector<char> use(T);
	for (int v = 0; v < ref_phase.rows; v++)
		for (int u = 0; u < ref_phase.cols; u++) {
			double pr = ref_phase.at<double>(v, u);
			int k = 0;
			for (int t = 0; t < T; t++) {
				h[t] = targets[t].height_mm;
				d[t] = std::isfinite(pr) ? targets[t].phase.at<double>(v, u) - pr : kNaN;
				bool ok = std::isfinite(d[t]) && std::abs(d[t]) > 1e-6 &&
					  (targets[t].mask.empty() || targets[t].mask.at<uint8_t>(v, u));
				use[t] = ok;
				k += ok;
			}
			double aa = kNaN, bb = kNaN;
			if (k >= 2 && fit_ab(h.data(), d.data(), use.data(), T, aa, bb)) {
				// Robust: with 3 or more samples, drop the worst one while it is
				// a gross error and at least 2 would remain.
				while (k >= 3) {
					int worst = -1;
					double we = 0;
					for (int t = 0; t < T; t++) {
						if (!use[t])
							continue;
						double e = std::abs(height_from_ab(aa, bb, d[t]) - h[t]);
						if (e > we) {
							we = e;
							worst = t;
						}
					}
					if (we <= gross_mm)
						break;
					use[worst] = 0;
					k--;
					rep.rejected++;
					if (!fit_ab(h.data(), d.data(), use.data(), T, aa, bb)) {
						aa = bb = kNaN;
						break;
					}
				}
			} else {
				aa = bb = kNaN;
			}
			a.at<double>(v, u) = aa;
			b.at<double>(v, u) = bb;
			if (!std::isfinite(aa))
				continue;
			rep.pixels++;
			for (int t = 0; t < T; t++) {
				if (!use[t])
					continue;
				double e = height_from_ab(aa, bb, d[t]) - h[t];
				ss[t] += e * e;
				sm[t] += e;
				cnt[t]++;
			}
		}
	if (rep.pixels < 100)
		return {Error::Calibration, "the per-pixel model could be fitted at only " + std::to_string(rep.pixels) +
						    " pixels (the planes must be decoded where the reference is)"};
	double tot = 0;
	long tn = 0;
	for (int t = 0; t < T; t++) {
		rep.plane_rms_mm.push_back(cnt[t] ? std::sqrt(ss[t] / cnt[t]) : kNaN);
		rep.plane_mean_mm.push_back(cnt[t] ? sm[t] / cnt[t] : kNaN);
		tot += ss[t];
		tn += cnt[t];
	}
	rep.rms_mm = tn ? std::sqrt(tot / tn) : kNaN;
	return Status::ok();
}

} // namespace fringe::calib
