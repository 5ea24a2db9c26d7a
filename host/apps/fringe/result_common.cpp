#include "result_common.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

namespace fringe::cli {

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
	Status s = check_and_apply(*c.cal, r);
	if (!s || dir.empty())
		return s;
	OutputOptions o = opt;
	if (!c.cal->camera.valid()) // no x, y: no cloud and no mesh (kNoCameraWarning)
		o.ply = o.mesh = o.ply_normals = false;
	OutputSummary sum;
	s = write_outputs(r, o, dir, written, &sum);
	if (s && sum.png.clipped > 0) // a loss is never silent
		std::fprintf(stderr, "\n%s: height.png: %ld valid heights outside its range %g .. %g mm written as 0 "
				     "(invalid); height.tiff and cloud.ply keep them (--png-strict refuses)\n",
			     dir.c_str(), sum.png.clipped, sum.png.offset_mm + sum.png.scale_mm,
			     sum.png.offset_mm + 65535 * sum.png.scale_mm);
	if (summary)
		*summary = sum;
	return s;
}

PipelineOptions pipeline_options(const OutputOptions &opt, bool stages)
{
	PipelineOptions p;
	p.stages = stages;
	p.colour = opt.ply || opt.mesh; // the points' colour, for cloud.ply and the mesh
	p.colour_opt = opt.colour;
	return p;
}

void result_json(Json &j, const ScanResult &r, const OutputSummary &sum)
{
	const fringe_decode_stats &st = r.decode.stats;

	j.integer("valid_pixels", r.decode.valid).integer("points", long(sum.vertices));
	j.integer("png_clipped", sum.png.clipped);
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
