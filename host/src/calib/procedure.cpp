#include "calib/procedure.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/interrupt.hpp"

namespace fringe::calib {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Status frame_to_mat(const Frame &f, cv::Mat &out)
{
	if (!f.data || f.width == 0 || f.height == 0 || f.stride < 3 * f.width)
		return {Error::Device, "capture: the camera returned an empty or malformed frame"};
	cv::Mat view(static_cast<int>(f.height), static_cast<int>(f.width), CV_8UC3, const_cast<uint8_t *>(f.data),
		     f.stride);
	if (f.format == PixelFormat::BGR888)
		view.copyTo(out);
	else
		cv::cvtColor(view, out, cv::COLOR_RGB2BGR);
	return Status::ok();
}

} // namespace

Capture head_capture(Head &head, int timeout_ms)
{
	return [&head, timeout_ms](const RgbImage &pattern, cv::Mat &frame) -> Status {
		Status st = check_stop("before the next capture"); // a safe point of calibrate and compensate
		if (!st)
			return st;
		if (!head.display || !head.camera)
			return {Error::Device, "capture: the board has no display or no camera"};
		int64_t shown = 0;
		Status s = head.display->show(pattern, timeout_ms, shown);
		if (!s)
			return s.context("capture: showing the pattern");
		Frame f;
		for (int i = 0; i <= std::max(0, head.settle_frames); i++) {
			f = Frame();
			s = head.camera->capture(f, timeout_ms);
			if (!s)
				return s.context("capture");
		}
		return frame_to_mat(f, frame);
	};
}

Status check_frame(const cv::Mat &frame, const CaptureLimits &lim, CaptureCheck &out)
{
	if (frame.empty() || frame.type() != CV_8UC3)
		return {Error::BadInput, "capture: the frame is not an 8-bit colour image"};
	std::vector<long> hist(256, 0);
	long sat = 0;
	for (int v = 0; v < frame.rows; v++) {
		const uint8_t *p = frame.ptr<uint8_t>(v);
		for (int u = 0; u < frame.cols; u++, p += 3) {
			uint8_t m = std::max(p[0], std::max(p[1], p[2]));
			hist[m]++;
			sat += m >= 255;
		}
	}
	const long n = static_cast<long>(frame.total());
	long acc = 0;
	int p99 = 255;
	for (int i = 0; i < 256; i++) {
		acc += hist[i];
		if (acc >= n * 99 / 100) {
			p99 = i;
			break;
		}
	}
	out.saturated = double(sat) / n;
	out.bright = p99;
	if (p99 < lim.min_bright)
		return {Error::NoFringes, "capture is black (the brightest 1 % of pixels reach only " + std::to_string(p99) +
						  " DN): is the projector on, the lens cap off, the exposure long enough?"};
	if (out.saturated > lim.max_saturated)
		return {Error::NoFringes, "capture is saturated (" + std::to_string(int(100 * out.saturated + 0.5)) +
						  " % of pixels at 255): shorten the exposure or dim the projector"};
	return Status::ok();
}

Status check_decode(const DecodeResult &dec, const CaptureLimits &lim, CaptureCheck &out)
{
	std::vector<long> hist(256, 0);
	long valid = 0;
	for (int v = 0; v < dec.flags.rows; v++) {
		const uint8_t *f = dec.flags.ptr<uint8_t>(v);
		const uint8_t *q = dec.quality.ptr<uint8_t>(v);
		for (int u = 0; u < dec.flags.cols; u++)
			if (f[u] & FRINGE_PX_VALID) {
				valid++;
				hist[q[u]]++;
			}
	}
	out.coverage = dec.flags.total() ? double(valid) / dec.flags.total() : 0.0;
	long acc = 0;
	out.contrast = 0;
	for (int i = 0; i < 256 && valid; i++) {
		acc += hist[i];
		if (acc * 2 >= valid) {
			out.contrast = i;
			break;
		}
	}
	if (valid == 0)
		return {Error::NoFringes, "no fringes decoded in the capture: is the target in view and lit by the projector?"};
	if (out.contrast < lim.min_contrast)
		return {Error::NoFringes, "fringe contrast too low (median modulation " + std::to_string(int(out.contrast)) +
						  " DN, need " + std::to_string(int(lim.min_contrast)) +
						  "): more exposure, less ambient light"};
	if (out.coverage < lim.min_coverage)
		return {Error::NoFringes, "only " + std::to_string(int(100 * out.coverage + 0.5)) +
						  " % of the frame decoded (need " +
						  std::to_string(int(100 * lim.min_coverage + 0.5)) +
						  " %): the target must fill the view"};
	return Status::ok();
}

void init_calibration(Calibration &cal, const fringe_pattern &pat, uint32_t w, uint32_t h, const CameraModel &camera)
{
	cal = Calibration();
	cal.pattern = pat;
	cal.width = w;
	cal.height = h;
	cal.camera = camera;
	cal.k = pat.k;
	for (int i = 0; i < pat.k; i++) {
		uint8_t s, v;
		fringe_rgb_to_hsv(pat.colors[i][0], pat.colors[i][1], pat.colors[i][2], &cal.hue_centre_turn16[i], &s, &v);
	}
	cal.created = utc_now_iso8601();
}

Status decode_frame(const Calibration &cal, const cv::Mat &frame, DecodeResult &dec, cv::Mat &phase, bool stages)
{
	Decoder d;
	Status s = make_decoder(cal, d);
	if (!s)
		return s;
	s = d.decode(frame, dec, stages);
	if (!s)
		return s;
	phase = phase_to_fringes(dec.phase);
	return Status::ok();
}

Status measure_decode_setup(const cv::Mat &frame, Calibration &cal, DecodeSetupReport &rep, const CaptureLimits &lim)
{
	CaptureCheck chk;
	Status s = check_frame(frame, lim, chk);
	if (!s)
		return s;
	if (frame.cols != static_cast<int>(cal.width) || frame.rows != static_cast<int>(cal.height))
		return {Error::BadInput, "capture is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
						 ", the camera was set up as " + std::to_string(cal.width) + "x" +
						 std::to_string(cal.height)};
	fringe_image img{frame.data, static_cast<uint32_t>(frame.cols), static_cast<uint32_t>(frame.rows),
			 static_cast<uint32_t>(frame.step[0]), FRINGE_FMT_BGR888};
	uint32_t len = cal.pattern.orientation == FRINGE_HORIZONTAL ? img.height : img.width;
	std::vector<uint64_t> work((fringe_estimate_period_workspace_size(len) + 7) / 8);
	uint32_t per = 0;
	int r = fringe_estimate_period_info(&img, cal.pattern.orientation, work.data(), work.size() * 8, &per,
					    &rep.period_from);
	if (r == FRINGE_ERR_NOFRINGE)
		return {Error::NoFringes, "no fringes in the reference-plane capture: " +
						  std::to_string(rep.period_from.lines) + " of " +
						  std::to_string(rep.period_from.lines_seen) +
						  " lines show 4 or more regular fringes, a quarter must"};
	if (r < 0)
		return {Error::Internal, std::string("period estimate: ") + fringe_strerror(r)};
	cal.period_q16 = per;
	rep.period_px = per / 65536.0;
	uint16_t nominal[FRINGE_MAX_K];
	std::memcpy(nominal, cal.hue_centre_turn16, sizeof nominal);
	std::vector<uint16_t> hue(frame.cols);
	std::vector<uint8_t> sat(frame.cols), val(frame.cols);
	for (int round = 0; round < 2; round++) {
		DecodeResult dec;
		cv::Mat phase;
		s = decode_frame(cal, frame, dec, phase, true);
		if (!s)
			return s;
		s = check_decode(dec, lim, chk);
		if (!s)
			return s.context("reference plane");
		double cs[FRINGE_MAX_K] = {}, sn[FRINGE_MAX_K] = {};
		long cnt[FRINGE_MAX_K] = {};
		for (int v = 0; v < frame.rows; v++) {
			fringe_rgb_to_hsv_row(frame.ptr<uint8_t>(v), FRINGE_FMT_BGR888, static_cast<uint32_t>(frame.cols),
					      hue.data(), sat.data(), val.data());
			const uint8_t *f = dec.flags.ptr<uint8_t>(v);
			const uint16_t *o = dec.order.ptr<uint16_t>(v);
			const uint16_t *nq = dec.norm.ptr<uint16_t>(v);
			for (int u = 0; u < frame.cols; u++) {
				if (!(f[u] & FRINGE_PX_VALID) || o[u] == FRINGE_ORDER_UNKNOWN || o[u] >= cal.pattern.count)
					continue;
				if (nq[u] < 16384 || sat[u] < 40 || val[u] < 24) // central pixels of the fringe only
					continue;
				int c = cal.pattern.seq[o[u]];
				double ang = hue[u] * (2 * M_PI / 65536.0);
				cs[c] += std::cos(ang);
				sn[c] += std::sin(ang);
				cnt[c]++;
			}
		}
		for (int c = 0; c < cal.k; c++) {
			rep.hue_pixels[c] = cnt[c];
			if (cnt[c] < 100)
				return {Error::NoFringes, "reference plane: colour " + std::to_string(c) + " seen at only " +
								  std::to_string(cnt[c]) + " pixels; cannot measure its hue"};
			double ang = std::atan2(sn[c], cs[c]);
			if (ang < 0)
				ang += 2 * M_PI;
			cal.hue_centre_turn16[c] = static_cast<uint16_t>(std::lround(ang * 65536.0 / (2 * M_PI)) & 0xFFFF);
			rep.hue_shift_deg[c] =
				static_cast<int16_t>(cal.hue_centre_turn16[c] - nominal[c]) * (360.0 / 65536.0);
		}
		if (round == 1) { // with the final hue centres: the channel mixing for the colour stage
			Status m = fit_colour_mixing(frame, dec, cal.pattern, cal.colour_mix);
			if (!m) {
				cal.colour_mix = ColourMixing();
				rep.colour_mix_skipped = m.message();
			}
		}
	}
	return s.context("reference plane");
}

Status set_reference(Calibration &cal, const cv::Mat &phase, double compact_max_percent)
{
	PixelFrame frame(cal.width, cal.height, &cal.camera);
	ReferencePhase &R = cal.reference;
	Status s = fit_projective(phase, frame, R.model, 2);
	if (!s)
		return s.context("reference plane");
	PhaseError e = phase_error(phase, frame, R.model);
	R.model_rms_percent = e.rms_percent;
	R.compact = e.rms_percent <= compact_max_percent;
	// Coverage: decoded pixels, holes closed (about two camera periods).
	cv::Mat cov(phase.size(), CV_8UC1);
	for (int v = 0; v < phase.rows; v++)
		for (int u = 0; u < phase.cols; u++)
			cov.at<uint8_t>(v, u) = std::isfinite(phase.at<double>(v, u)) ? 1 : 0;
	int ks = std::max(3, 2 * static_cast<int>(cal.period_q16 / 65536.0) | 1);
	cv::morphologyEx(cov, cov, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(ks, ks)));
	R.coverage = cov;
	if (R.compact) {
		// An empty Mat of no type, as the loader makes it (release() keeps the
		// type, which the checksum covers: a second reference fit, after the
		// automatic correction table, then wrote a file that failed its check).
		R.measured_q16 = cv::Mat();
	} else {
		R.measured_q16.create(phase.size(), CV_32SC1);
		for (int v = 0; v < phase.rows; v++)
			for (int u = 0; u < phase.cols; u++) {
				double p = phase.at<double>(v, u);
				R.measured_q16.at<uint32_t>(v, u) = std::isfinite(p) && p >= 0
									    ? static_cast<uint32_t>(std::lround(p * 65536.0))
									    : FRINGE_PHASE_INVALID;
			}
	}
	return Status::ok();
}

cv::Mat object_mask(const cv::Mat &phase, const cv::Mat &ref)
{
	cv::Mat m(phase.size(), CV_8UC1, cv::Scalar(0));
	std::vector<double> moved;
	for (int v = 0; v < phase.rows; v++)
		for (int u = 0; u < phase.cols; u++) {
			double d = std::abs(phase.at<double>(v, u) - ref.at<double>(v, u));
			if (std::isfinite(d) && d > 0.1)
				moved.push_back(d);
		}
	if (moved.size() < 100)
		return m;
	std::nth_element(moved.begin(), moved.begin() + static_cast<long>(moved.size() / 2), moved.end());
	double med = moved[moved.size() / 2];
	for (int v = 0; v < phase.rows; v++)
		for (int u = 0; u < phase.cols; u++) {
			double d = std::abs(phase.at<double>(v, u) - ref.at<double>(v, u));
			m.at<uint8_t>(v, u) = std::isfinite(d) && d > 0.5 * med && d < 1.5 * med;
		}
	// Away from the object's edges.
	cv::erode(m, m, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
	return m;
}

namespace {

// The geometric model's height residual per target (fit_geometric fills
// them for its own fit; a model built from the projector gets them here).
Status target_residuals(const cv::Mat &ref, const CameraModel &cam, const std::vector<HeightTarget> &targets,
			GeometricModel &g)
{
	cv::Mat a, b;
	geometric_ab(g, cam, ref, a, b);
	g.target_rms_mm.clear();
	for (const HeightTarget &t : targets) {
		double s2 = 0;
		long n = 0;
		for (int v = 0; v < ref.rows; v += 2)
			for (int u = 0; u < ref.cols; u += 2) {
				double d = t.phase.at<double>(v, u) - ref.at<double>(v, u);
				if (!std::isfinite(d) || !std::isfinite(a.at<double>(v, u)) || (!t.mask.empty() && !t.mask.at<uint8_t>(v, u)))
					continue;
				double e = height_from_ab(a.at<double>(v, u), b.at<double>(v, u), d) - t.height_mm;
				if (std::abs(e) > 1.0) // fringe-order errors, as the fits leave them out
					continue;
				s2 += e * e;
				n++;
			}
		if (n < 50)
			return {Error::Calibration, "target " + t.name + ": too few pixels for the projector's geometric model"};
		g.target_rms_mm.push_back(std::sqrt(s2 / double(n)));
	}
	return Status::ok();
}

// RMS of the height difference of two models (a, b maps) over the planes' pixels.
double height_difference(const cv::Mat &ref, const std::vector<HeightTarget> &planes, const cv::Mat &a1,
			 const cv::Mat &b1, const cv::Mat &a2, const cv::Mat &b2)
{
	double s2 = 0;
	long n = 0;
	for (const HeightTarget &t : planes)
		for (int v = 0; v < ref.rows; v += 2)
			for (int u = 0; u < ref.cols; u += 2) {
				double d = t.phase.at<double>(v, u) - ref.at<double>(v, u);
				double x1 = a1.at<double>(v, u), y1 = b1.at<double>(v, u), x2 = a2.at<double>(v, u),
				       y2 = b2.at<double>(v, u);
				if (!std::isfinite(d) || !std::isfinite(x1 + y1 + x2 + y2))
					continue;
				double e = height_from_ab(x1, y1, d) - height_from_ab(x2, y2, d);
				if (std::abs(e) > 1.0) // fringe-order errors
					continue;
				s2 += e * e;
				n++;
			}
	return n ? std::sqrt(s2 / double(n)) : std::numeric_limits<double>::quiet_NaN();
}

} // namespace

Status fit_models(Calibration &cal, const std::vector<HeightTarget> &targets, ModelType want, FitReport &rep)
{
	rep = FitReport();
	cv::Mat ref = cal.reference_fringes();
	cv::Mat ga, gb, pa, pb;
	if (cal.camera.valid()) {
		Status s = cal.projector.fitted ? geometric_from_projector(cal.projector, cal.camera,
									     cal.pattern.period_q16 / 65536.0, ref, rep.geometric)
						: fit_geometric(ref, cal.camera, targets, rep.geometric);
		rep.geometric_from_projector = cal.projector.fitted;
		if (s && rep.geometric_from_projector)
			s = target_residuals(ref, cal.camera, targets, rep.geometric);
		if (s) {
			geometric_ab(rep.geometric, cal.camera, ref, ga, gb);
			rep.geometric_ok = true;
		} else {
			rep.geometric_error = s.message();
		}
	} else {
		rep.geometric_error = "no camera model (camera-to-plane mapping)";
	}
	std::vector<HeightTarget> planes;
	for (const HeightTarget &t : targets)
		if (t.mask.empty())
			planes.push_back(t);
	if (planes.size() >= 2) {
		Status s = fit_per_pixel(ref, planes, pa, pb, rep.per_pixel);
		if (s)
			rep.per_pixel_ok = true;
		else
			rep.per_pixel_error = s.message();
	} else {
		rep.per_pixel_error = "needs at least two planes of known height";
	}
	if (rep.per_pixel_ok && rep.geometric_ok)
		rep.geometric_vs_per_pixel_mm = height_difference(ref, planes, ga, gb, pa, pb);
	if (want == ModelType::None)
		want = rep.per_pixel_ok ? ModelType::PerPixel : ModelType::Geometric;
	if (want == ModelType::PerPixel && !rep.per_pixel_ok)
		return {Error::Calibration, "per-pixel model: " + rep.per_pixel_error};
	if (want == ModelType::Geometric && !rep.geometric_ok)
		return {Error::Calibration, "geometric model: " + rep.geometric_error};
	const cv::Mat &a = want == ModelType::PerPixel ? pa : ga;
	const cv::Mat &b = want == ModelType::PerPixel ? pb : gb;
	cal.model = want;
	cal.geometric = rep.geometric_ok ? rep.geometric : GeometricModel();
	cal.a.create(a.size(), CV_32FC1);
	cal.b.create(b.size(), CV_32FC1);
	// The per-pixel fit needs every plane at a pixel; where some plane was
	// not seen (the view's edges, beyond the highest plate) the geometric
	// model, fitted on the same captures, stands in.
	const bool fill = want == ModelType::PerPixel && rep.geometric_ok;
	rep.filled_from_geometric = 0;
	for (int v = 0; v < a.rows; v++)
		for (int u = 0; u < a.cols; u++) {
			double x = a.at<double>(v, u), y = b.at<double>(v, u);
			if (fill && !(std::isfinite(x) && std::isfinite(y)) && std::isfinite(ga.at<double>(v, u)) &&
			    std::isfinite(gb.at<double>(v, u))) {
				x = ga.at<double>(v, u);
				y = gb.at<double>(v, u);
				rep.filled_from_geometric++;
			}
			bool ok = std::isfinite(x) && std::isfinite(y);
			cal.a.at<float>(v, u) = ok ? static_cast<float>(x) : 0.0f;
			cal.b.at<float>(v, u) = ok ? static_cast<float>(y) : 0.0f;
		}
	cal.target_heights_mm.clear();
	cal.target_rms_mm.clear();
	if (want == ModelType::PerPixel) {
		for (size_t i = 0; i < planes.size(); i++) {
			cal.target_heights_mm.push_back(planes[i].height_mm);
			cal.target_rms_mm.push_back(rep.per_pixel.plane_rms_mm[i]);
		}
	} else {
		for (size_t i = 0; i < targets.size(); i++) {
			cal.target_heights_mm.push_back(targets[i].height_mm);
			cal.target_rms_mm.push_back(rep.geometric.target_rms_mm[i]);
		}
	}
	std::vector<double> seen;
	for (const HeightTarget &t : targets)
		seen.push_back(t.height_mm);
	default_volume(seen, cal.volume_mm);
	rep.model = want;
	return cal.build();
}

} // namespace fringe::calib
