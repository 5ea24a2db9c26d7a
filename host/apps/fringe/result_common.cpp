#include "result_common.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

namespace fringe::cli {

namespace {

// A frame of another pattern (another period, same De Bruijn sequence)
// decodes "successfully" into wrong heights. Its fringes are wider or
// narrower than the calibration's: the median spacing over every 8th line
// must lie within kPeriodTolerance of the calibrated camera-side period.
// Heights within a scanner's range change the period by a few per cent (the
// shipped scenes: -5 % .. +1 %), another pattern by far more.
constexpr double kPeriodTolerance = 0.15;

Status check_period(const calib::Calibration &cal, const ScanResult &r)
{
	const cv::Mat &f = r.frame;
	if (f.empty() || f.type() != CV_8UC3 || cal.period_q16 == 0 || cal.pattern.orientation != FRINGE_VERTICAL)
		return Status::ok();
	const int step = f.rows >= 64 ? 8 : 1;
	fringe_image img{f.data, uint32_t(f.cols), uint32_t(f.rows / step), uint32_t(f.step * step),
			 FRINGE_FMT_BGR888};
	std::vector<uint64_t> work(fringe_estimate_period_workspace_size(img.width) / 8 + 1);
	uint32_t p = 0;
	if (fringe_estimate_period(&img, FRINGE_VERTICAL, work.data(), work.size() * 8, &p) != 0)
		return Status::ok(); // too few fringes to tell; the decode itself judges them
	const double seen = p / 65536.0, want = cal.period_q16 / 65536.0;
	if (std::fabs(seen / want - 1.0) <= kPeriodTolerance)
		return Status::ok();
	char m[240];
	std::snprintf(m, sizeof m,
		      ": fringes %.2f px apart, the calibration's pattern gives %.2f px (%+.0f %%): a frame of "
		      "another pattern, or the wrong calibration; nothing written",
		      seen, want, 100.0 * (seen / want - 1.0));
	return {Error::NoFringes, (r.source.empty() ? std::string("frame") : r.source) + m};
}

} // namespace

Status load_calibrated(const Args &a, uint32_t width, uint32_t height, Calibrated &out)
{
	if (!a.has("calib"))
		return {Error::Usage, "--calib FILE is required (make one with fringe calibrate)"};
	long threads;
	Status s = a.integer("threads", 0, 0, 256, threads);
	if (!s)
		return s;
	out.cal = std::make_unique<calib::Calibration>();
	if (!(s = calib::load(a.str("calib"), *out.cal, width, height)))
		return s;
	if (!out.cal->camera.valid()) {
		out.warnings.push_back(kNoCameraWarning);
		info(a, std::string("warning: ") + kNoCameraWarning);
	}
	return calib::make_decoder(*out.cal, out.decoder, unsigned(threads));
}

const char *const kNoCameraWarning = "no camera model: heights only (run fringe calibrate-camera)";

void warnings_json(Json &j, const Calibrated &c)
{
	j.begin_array("warnings");
	for (const auto &w : c.warnings)
		j.str(nullptr, w);
	j.end_array();
}

Status open_calibrated_head(const Args &a, Board &board, Calibrated &c, ScanOptions &so)
{
	Status s = open_board(a, board);
	if (!s || !(s = load_calibrated(a, board.head.camera_model.width, board.head.camera_model.height, c)))
		return s;
	return calib::render_pattern(c.cal->pattern, c.cal->profile, so.pattern);
}

Status finish_result(const Calibrated &c, ScanResult &r, const OutputOptions &opt, const std::string &dir,
		     std::vector<std::string> *written, OutputSummary *summary)
{
	if (r.decode.valid == 0)
		return {Error::NoFringes, (r.source.empty() ? std::string("frame") : r.source) +
						  ": no pixel could be decoded (black, saturated, out of focus, or "
						  "not lit by this calibration's pattern); nothing written"};
	Status s = check_period(*c.cal, r);
	if (s)
		s = calib::apply(*c.cal, r);
	if (!s || dir.empty())
		return s;
	if (c.cal->camera.valid())
		return write_outputs(r, opt, dir, written, summary);
	OutputOptions heights_only = opt; // no x, y: no cloud (kNoCameraWarning)
	heights_only.ply = false;
	return write_outputs(r, heights_only, dir, written, summary);
}

void result_json(Json &j, const ScanResult &r, const OutputSummary &sum)
{
	const fringe_decode_stats &st = r.decode.stats;

	j.integer("valid_pixels", r.decode.valid).integer("points", long(sum.vertices));
	j.num("anchored", st.proven ? double(st.anchored) / double(st.proven) : 0.0);
}

void report_errors(const Args &a, const std::string &name, const HeightErrors &e, Json *j)
{
	char line[256];
	std::snprintf(line, sizeof line,
		      "%-14s mean %+.3f  mean-abs %.3f  rms %.3f  p95 %.3f  max %.3f mm  coverage %.1f %%  gross %.2f %%",
		      name.c_str(), e.mean_mm, e.mean_abs_mm, e.rms_mm, e.p95_mm, e.max_mm, 100 * e.coverage,
		      100 * e.gross_rate);
	info(a, line);
	if (j) {
		j->begin_object("accuracy").str("scene", name).num("mean_mm", e.mean_mm).num("mean_abs_mm", e.mean_abs_mm);
		j->num("rms_mm", e.rms_mm).num("p95_mm", e.p95_mm).num("max_mm", e.max_mm);
		j->num("coverage", e.coverage).num("gross_rate", e.gross_rate).integer("valid", e.valid);
		j->integer("lit_seen", e.lit_seen).end_object();
	}
}

} // namespace fringe::cli
