#include "calib/compensate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "io/atomic_file.hpp"

namespace fringe::calib {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

uint32_t coding_len(const fringe_pattern &p) { return p.orientation == FRINGE_HORIZONTAL ? p.height : p.width; }

// Fringe index and position t in [0, 1) of coding position x (pattern.h).
void fringe_pos(const fringe_pattern &p, uint32_t x, uint32_t &i, double &t)
{
	double P = p.period_q16 / 65536.0;
	double c = (x + 0.5) / P;
	i = static_cast<uint32_t>(std::floor(c));
	t = c - i;
}

// One capture of the plane with a profile: decode with stages, fit the plane.
struct Shot {
	DecodeResult dec;
	cv::Mat phase, model, residual;
	ProjectivePhase fit;
	PhaseError err;
};

Status shoot(const Capture &capture, const Calibration &cal, const std::vector<uint8_t> &profile,
	     const std::vector<int16_t> &corr, const PixelFrame &frame, const CaptureLimits &lim, Shot &s)
{
	RgbImage img;
	Status st = render_pattern(cal.pattern, profile, img);
	if (!st)
		return st;
	cv::Mat bgr;
	st = capture(img, bgr);
	if (!st)
		return st;
	CaptureCheck chk;
	st = check_frame(bgr, lim, chk);
	if (!st)
		return st;
	Calibration c2;
	c2.pattern = cal.pattern;
	c2.width = cal.width;
	c2.height = cal.height;
	c2.period_q16 = cal.period_q16;
	c2.demod = cal.demod;
	c2.k = cal.k;
	std::copy(cal.hue_centre_turn16, cal.hue_centre_turn16 + FRINGE_MAX_K, c2.hue_centre_turn16);
	c2.phase_corr = corr;
	st = decode_frame(c2, bgr, s.dec, s.phase, true);
	if (!st)
		return st;
	st = check_decode(s.dec, lim, chk);
	if (!st)
		return st;
	st = fit_projective(s.phase, frame, s.fit, 2);
	if (!st)
		return st;
	s.err = phase_error(s.phase, frame, s.fit, &s.residual);
	s.model = s.fit.render(frame);
	return Status::ok();
}

std::vector<double> middle_line(const cv::Mat &residual, uint32_t orientation)
{
	std::vector<double> out;
	if (orientation == FRINGE_HORIZONTAL) {
		int u = residual.cols / 2;
		for (int v = 0; v < residual.rows; v++)
			out.push_back(residual.at<double>(v, u));
	} else {
		const double *r = residual.ptr<double>(residual.rows / 2);
		out.assign(r, r + residual.cols);
	}
	return out;
}

// The wrapped-phase correction table from a shot: entry i is minus the mean
// residual (turn16) at wrapped phase i * 256, from pixels within one entry of
// it (linear weights, circular).
std::vector<int16_t> fit_corr(const Shot &s, const std::vector<int16_t> &prev)
{
	const int N = FRINGE_PHASE_CORR_SIZE;
	std::vector<double> sum(N, 0.0), w(N, 0.0);
	for (int v = 0; v < s.residual.rows; v++) {
		const double *r = s.residual.ptr<double>(v);
		const uint16_t *wr = s.dec.wrapped.ptr<uint16_t>(v);
		for (int u = 0; u < s.residual.cols; u++) {
			if (!std::isfinite(r[u]))
				continue;
			double pos = wr[u] / 256.0;
			int i0 = static_cast<int>(pos);
			double f = pos - i0;
			sum[i0 % N] += (1 - f) * r[u];
			w[i0 % N] += 1 - f;
			sum[(i0 + 1) % N] += f * r[u];
			w[(i0 + 1) % N] += f;
		}
	}
	std::vector<int16_t> out(N, 0);
	for (int i = 0; i < N; i++) {
		double base = prev.empty() ? 0.0 : prev[i];
		double m = w[i] > 5 ? sum[i] / w[i] : 0.0;
		double c = base - m * 65536.0;
		out[i] = static_cast<int16_t>(std::lround(std::max(-8192.0, std::min(8192.0, c))));
	}
	return out;
}

} // namespace

std::vector<double> ideal_values(const fringe_pattern &pat)
{
	uint32_t L = coding_len(pat);
	std::vector<double> I(L);
	for (uint32_t x = 0; x < L; x++) {
		uint32_t i;
		double t;
		fringe_pos(pat, x, i, t);
		I[x] = 0.5 * (1.0 - std::cos(2 * M_PI * t));
	}
	return I;
}

std::vector<uint8_t> profile_from_values(const fringe_pattern &pat, const std::vector<double> &I)
{
	std::vector<uint8_t> prof(3 * I.size());
	for (uint32_t x = 0; x < I.size(); x++) {
		uint32_t i;
		double t;
		fringe_pos(pat, x, i, t);
		const uint8_t *col = pat.colors[pat.seq[std::min(i, pat.count - 1)]];
		double v = pat.v_lo + (pat.v_hi - pat.v_lo) * std::max(0.0, std::min(1.0, I[x]));
		long vi = std::lround(v);
		for (int ch = 0; ch < 3; ch++)
			prof[3 * x + ch] = static_cast<uint8_t>((col[ch] * vi + 127) / 255);
	}
	return prof;
}

Status compensate(const Capture &capture, const Calibration &cal, const CompensateOptions &opt, CompensateResult &res,
		  const std::function<void(const IterationReport &)> &on_iter)
{
	res = CompensateResult();
	if (cal.period_q16 == 0)
		return {Error::Internal, "compensate: measure the decode setup (period, hues) first"};
	const fringe_pattern &pat = cal.pattern;
	const uint32_t L = coding_len(pat);
	const double P = pat.period_q16 / 65536.0;
	PixelFrame frame(cal.width, cal.height, &cal.camera);
	const std::vector<double> ideal = ideal_values(pat);
	std::vector<int> colour(L);
	for (uint32_t x = 0; x < L; x++) {
		uint32_t i;
		double t;
		fringe_pos(pat, x, i, t);
		colour[x] = pat.seq[std::min(i, pat.count - 1)];
	}
	std::vector<double> I = ideal;
	std::vector<double> bestI = I;
	Shot best_shot;
	double best_mape = std::numeric_limits<double>::infinity();
	const std::vector<int16_t> nocorr;
	std::vector<double> prevR, prevPred;
	double gain = 1.0;
	int last_gain_it = 0;
	for (int it = 0;; it++) {
		Shot s;
		Status st = shoot(capture, cal, profile_from_values(pat, I), nocorr, frame, opt.limits, s);
		if (!st)
			return st.context("compensate, iteration " + std::to_string(it));
		IterationReport rep;
		rep.iteration = it;
		rep.error = s.err;
		if (it == 0)
			res.line_before = middle_line(s.residual, pat.orientation);
		if (s.err.mape_percent < best_mape) {
			// A new best; it counts as progress only if clearly better.
			if (s.err.mape_percent < best_mape * (1.0 - opt.min_gain))
				last_gain_it = it;
			best_mape = s.err.mape_percent;
			res.best = it;
			bestI = I;
			best_shot = s;
		}
		res.iterations.push_back(rep);
		if (on_iter)
			on_iter(rep);
		if (it >= opt.max_iterations) {
			res.stop_reason = "maximum number of iterations reached";
			break;
		}
		if (it - last_gain_it >= opt.patience) {
			res.stop_reason = "the phase error stopped improving";
			break;
		}
		// R: the acquired normalised intensity back at projector coding
		// positions, through the plane's smooth phase.
		std::vector<double> sn(L, 0.0), sw(L, 0.0);
		for (int v = 0; v < s.phase.rows; v++) {
			const double *ph = s.phase.ptr<double>(v);
			const double *m = s.model.ptr<double>(v);
			const uint16_t *nq = s.dec.norm.ptr<uint16_t>(v);
			for (int u = 0; u < s.phase.cols; u++) {
				if (!std::isfinite(ph[u]) || std::abs(ph[u] - m[u]) > kOutlierFringes)
					continue;
				double xp = m[u] * P - 0.5;
				if (!(xp >= 0) || xp >= L - 1)
					continue;
				int x0 = static_cast<int>(xp);
				double f = xp - x0;
				double n = nq[u] / 32768.0;
				sn[x0] += (1 - f) * n;
				sw[x0] += 1 - f;
				sn[x0 + 1] += f * n;
				sw[x0 + 1] += f;
			}
		}
		std::vector<double> R(L, kNaN);
		for (uint32_t x = 0; x < L; x++)
			if (sw[x] >= 2.0)
				R[x] = sn[x] / sw[x];
		// Slope of the transfer I -> N per colour: binned means, central differences.
		const int NB = 16;
		std::vector<double> slope_tab(size_t(pat.k) * NB, 1.0);
		if (!opt.plain) {
			for (int c = 0; c < pat.k; c++) {
				std::vector<double> bs(NB, 0.0), bx(NB, 0.0), bn(NB, 0.0);
				for (uint32_t x = 0; x < L; x++) {
					if (colour[x] != c || !std::isfinite(R[x]))
						continue;
					int b = std::min(NB - 1, static_cast<int>(I[x] * NB));
					bs[b] += R[x];
					bx[b] += I[x];
					bn[b] += 1;
				}
				std::vector<int> ok;
				for (int b = 0; b < NB; b++)
					if (bn[b] >= 3)
						ok.push_back(b);
				for (size_t j = 0; j < ok.size(); j++) {
					size_t lo = j == 0 ? j : j - 1, hi = j + 1 == ok.size() ? j : j + 1;
					if (lo == hi)
						continue;
					int bl = ok[lo], bh = ok[hi];
					double dx = bx[bh] / bn[bh] - bx[bl] / bn[bl];
					double dy = bs[bh] / bn[bh] - bs[bl] / bn[bl];
					if (dx > 1e-3)
						slope_tab[size_t(c) * NB + ok[j]] = std::max(0.1, std::min(5.0, dy / dx));
				}
			}
		}
		// Secant gain: how the last update's measured response compares with
		// the response the slopes predicted (blur in projector and camera and
		// the decoder's low-pass shrink the harmonics that carry the error).
		if (!opt.plain && !prevR.empty()) {
			double num = 0, den = 0;
			for (uint32_t x = 0; x < L; x++)
				if (std::isfinite(R[x]) && std::isfinite(prevR[x])) {
					num += (R[x] - prevR[x]) * prevPred[x];
					den += prevPred[x] * prevPred[x];
				}
			if (den > 0)
				gain = std::max(0.3, std::min(1.5, num / den));
		}
		res.iterations.back().gain = gain;
		prevR = R;
		prevPred.assign(L, 0.0);
		for (uint32_t x = 0; x < L; x++) {
			if (!std::isfinite(R[x]))
				continue;
			int b = std::min(NB - 1, static_cast<int>(I[x] * NB));
			double sl = slope_tab[size_t(colour[x]) * NB + b];
			double nx = std::max(0.0, std::min(1.0, I[x] - opt.damping * (R[x] - ideal[x]) / (sl * gain)));
			prevPred[x] = (nx - I[x]) * sl;
			I[x] = nx;
		}
	}
	res.profile_value = bestI;
	res.profile = profile_from_values(pat, bestI);
	res.line_after = middle_line(best_shot.residual, pat.orientation);
	res.with_corr = best_shot.err;
	if (opt.phase_corr) {
		// Camera-side residual table: two rounds, each kept only if better.
		std::vector<int16_t> corr;
		const Shot *from = &best_shot;
		Shot s[2];
		for (int round = 0; round < 2; round++) {
			std::vector<int16_t> c = fit_corr(*from, corr);
			Status st = shoot(capture, cal, res.profile, c, frame, opt.limits, s[round]);
			if (!st)
				return st.context("compensate, phase-correction table");
			if (!(s[round].err.mape_percent < res.with_corr.mape_percent))
				break;
			corr = c;
			res.with_corr = s[round].err;
			from = &s[round];
		}
		res.phase_corr = corr;
	}
	return Status::ok();
}

cv::Mat plot_phase_error(const CompensateResult &res, const std::string &title)
{
	const int W = 1000, H = 460, ml = 70, mr = 20, mt = 40, mb = 50;
	cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
	size_t n = std::max(res.line_before.size(), res.line_after.size());
	double ymax = 0.5;
	for (const auto *line : {&res.line_before, &res.line_after})
		for (double r : *line)
			if (std::isfinite(r))
				ymax = std::max(ymax, std::abs(100 * r));
	ymax = std::ceil(ymax);
	auto X = [&](double i) { return ml + (W - ml - mr) * i / std::max<double>(1, n - 1); };
	auto Y = [&](double p) { return mt + (H - mt - mb) * (0.5 - 0.5 * p / ymax); };
	cv::rectangle(img, cv::Point(ml, mt), cv::Point(W - mr, H - mb), cv::Scalar(0, 0, 0), 1);
	cv::line(img, cv::Point(ml, static_cast<int>(Y(0))), cv::Point(W - mr, static_cast<int>(Y(0))),
		 cv::Scalar(160, 160, 160), 1);
	char b[128];
	for (double p : {-ymax, -ymax / 2, 0.0, ymax / 2, ymax}) {
		std::snprintf(b, sizeof b, "%+.1f", p);
		cv::putText(img, b, cv::Point(8, static_cast<int>(Y(p)) + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
			    cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
	}
	auto draw = [&](const std::vector<double> &line, const cv::Scalar &col) {
		for (size_t i = 1; i < line.size(); i++)
			if (std::isfinite(line[i - 1]) && std::isfinite(line[i]))
				cv::line(img, cv::Point2d(X(i - 1), Y(100 * line[i - 1])), cv::Point2d(X(i), Y(100 * line[i])),
					 col, 1, cv::LINE_AA);
	};
	draw(res.line_before, cv::Scalar(40, 40, 220));
	draw(res.line_after, cv::Scalar(200, 90, 20));
	cv::putText(img, title, cv::Point(ml, 25), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
	const PhaseError &e0 = res.iterations.empty() ? PhaseError() : res.iterations.front().error;
	const PhaseError &e1 = res.iterations.empty() ? PhaseError() : res.iterations[res.best].error;
	std::snprintf(b, sizeof b, "before: MAPE %.2f %%  std %.2f %%", e0.mape_percent, e0.std_percent);
	cv::putText(img, b, cv::Point(ml, H - 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(40, 40, 220), 1, cv::LINE_AA);
	std::snprintf(b, sizeof b, "after (iteration %d): MAPE %.2f %%  std %.2f %%", res.best, e1.mape_percent,
		      e1.std_percent);
	cv::putText(img, b, cv::Point(ml + 360, H - 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(200, 90, 20), 1,
		    cv::LINE_AA);
	cv::putText(img, "phase error, % of 2 pi, along the middle line", cv::Point(W - 420, 25),
		    cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
	return img;
}

} // namespace fringe::calib

namespace fringe::calib {

namespace {
constexpr const char *kProfileFormat = "fringe-profile";
constexpr int kProfileVersion = 1;
} // namespace

Status save_profile(const std::string &path, const fringe_pattern &pat, const std::vector<uint8_t> &profile,
		    const std::vector<int16_t> &phase_corr)
{
	std::string text;
	try {
		cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::BASE64);
		fs << "format" << kProfileFormat << "version" << kProfileVersion;
		fs << "width" << int(pat.width) << "height" << int(pat.height) << "orientation" << int(pat.orientation);
		fs << "period_q16" << double(pat.period_q16) << "k" << int(pat.k) << "n" << int(pat.n);
		fs << "v_lo" << int(pat.v_lo) << "v_hi" << int(pat.v_hi) << "count" << int(pat.count);
		fs << "seq" << std::vector<uint8_t>(pat.seq, pat.seq + pat.count);
		fs << "profile" << profile;
		if (phase_corr.empty())
			fs << "phase_corr_turn16" << "[" << "]";
		else
			fs << "phase_corr_turn16" << std::vector<int>(phase_corr.begin(), phase_corr.end());
		text = fs.releaseAndGetString();
	} catch (const cv::Exception &e) {
		return {Error::Output, std::string("profile: ") + e.what()};
	}
	return write_atomic_bytes(path, text);
}

Status load_profile(const std::string &path, const fringe_pattern &pat, std::vector<uint8_t> &profile,
		    std::vector<int16_t> &phase_corr)
{
	auto bad = [&](const std::string &m) { return Status(Error::Calibration, path + ": " + m); };
	cv::FileStorage fs;
	try {
		if (!fs.open(path, cv::FileStorage::READ))
			return {Error::NotFound, "cannot open profile " + path};
		if (std::string(fs["format"]) != kProfileFormat)
			return bad("not a compensated-profile file");
		if (int(fs["version"]) != kProfileVersion)
			return bad("profile file version " + std::to_string(int(fs["version"])) + ", expected " +
				   std::to_string(kProfileVersion));
		std::vector<uint8_t> seq, prof;
		fs["seq"] >> seq;
		fs["profile"] >> prof;
		std::vector<int> pc;
		fs["phase_corr_turn16"] >> pc;
		if (uint32_t(int(fs["width"])) != pat.width || uint32_t(int(fs["height"])) != pat.height ||
		    uint32_t(int(fs["orientation"])) != pat.orientation ||
		    uint32_t(double(fs["period_q16"])) != pat.period_q16 || int(fs["k"]) != pat.k ||
		    int(fs["n"]) != pat.n || int(fs["v_lo"]) != pat.v_lo || int(fs["v_hi"]) != pat.v_hi ||
		    seq.size() != pat.count || !std::equal(seq.begin(), seq.end(), pat.seq))
			return bad("the profile was made for another pattern");
		if (prof.size() != size_t(3) * coding_len(pat))
			return bad("wrong size: profile has " + std::to_string(prof.size()) + " bytes");
		if (!pc.empty() && pc.size() != FRINGE_PHASE_CORR_SIZE)
			return bad("wrong size: phase correction has " + std::to_string(pc.size()) + " entries");
		phase_corr.clear();
		for (int v : pc) {
			if (v < -32768 || v > 32767)
				return bad("out of range: phase correction entry");
			phase_corr.push_back(int16_t(v));
		}
		profile = prof;
	} catch (const cv::Exception &e) {
		return bad(std::string("damaged (") + e.what() + ")");
	}
	return Status::ok();
}

} // namespace fringe::calib
