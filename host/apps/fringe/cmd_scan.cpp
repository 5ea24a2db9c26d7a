// fringe scan: one scan on a head (show the pattern, capture one frame
// exposed after it is on, decode, heights, files).
#include <algorithm>
#include <cstdio>

#include "boards.hpp"
#include "calib/calibration.hpp"
#include "result_common.hpp"
#include "session/decode_fn.hpp"
#include "session/scan_session.hpp"

namespace fringe::cli {
namespace {

std::string usage()
{
	return std::string("usage: fringe scan --calib FILE --out DIR [options]\n\n"
			   "Shows the calibration's (compensated) pattern, waits until it is on (trigger\n"
			   "edge or page flip), captures one frame exposed after that, decodes it and\n"
			   "writes heights, the point cloud and pictures into DIR.\n\n"
			   "options:\n"
			   "  --calib FILE             calibration file (fringe calibrate)\n"
			   "  --out DIR                output folder (created if missing)\n"
			   "  --eval                   sim only: compare with the scene's ground truth\n"
			   "  --stages                 keep the stage planes (for --outputs report)\n"
			   "  --threads N              decode threads (default: every core)\n") +
	       board_options_help() + output_options_help() +
	       "\nexample:\n"
	       "  fringe scan --board sim --scene platform/sim/scenes/fan_blade.yaml \\\n"
	       "      --calib out/demo/calib.yaml --out out/fan --outputs all --eval\n";
}

Status run(const Args &a)
{
	Status s = a.only({"calib", "out", "eval", "stages", "threads"}, {&board_option_keys(), &output_option_keys()});
	if (!s)
		return s;
	if (!a.has("out"))
		return {Error::Usage, "--out DIR is required (see fringe scan --help)"};
	OutputOptions oo;
	if (!(s = parse_output_options(a.opts_, oo)))
		return s;
	bool stages = a.has("stages") || oo.report;

	Board board;
	Calibrated c;
	ScanOptions so;
	if (!(s = open_calibrated_head(a, board, c, so)))
		return s;
	if (a.has("eval") && !board.truth)
		return {Error::Usage, "--eval needs the simulated head (the real one has no ground truth)"};
	ScanResult r;
	ScanStats st;
	info(a, "scan: " + board.name + " head (" + board.source + ")");
	if (!(s = run_scan(board.head, so, process_with(*c.cal, c.decoder, pipeline_options(oo, stages)), r, &st)))
		return s.context("scan");
	r.source = board.source;
	std::vector<std::string> written;
	OutputSummary sum;
	if (!(s = finish_result(c, r, oo, a.str("out"), &written, &sum)))
		return s;
	Json j;
	j.begin_object().str("board", board.name).str("source", board.source).str("out", a.str("out"));
	result_json(j, r, sum);
	warnings_json(j, c);
	j.num("frame_after_pattern_ms", (st.frame_ns - st.on_ns) / 1e6).boolean("by_trigger", st.by_trigger);
	j.integer("stale_skipped", st.stale).integer("dropped_retried", st.dropped);
	char line[160];
	std::snprintf(line, sizeof line, "scan: %ld valid pixels, %zu points; frame exposed %.1f ms after the pattern was on",
		      r.decode.valid, sum.vertices, (st.frame_ns - st.on_ns) / 1e6);
	info(a, line);
	if (a.has("eval")) {
		cv::Mat truth, lit, object;
		if (!(s = board.truth(so.pattern, truth, lit, object)))
			return s;
		HeightErrors e;
		if (!(s = height_errors(r.height_mm, truth, lit, e)))
			return s;
		std::string name = board.source.substr(board.source.rfind('/') + 1);
		report_errors(a, name.substr(0, name.rfind('.')), e, &j);
		// and each object of the scene that is lit and seen (objects of one
		// name together: the squares of a checkerboard)
		j.begin_array("objects");
		std::vector<std::string> done;
		for (size_t i = 0; i < board.objects.size() && i < 254; i++) {
			const std::string &on = board.objects[i];
			if (std::find(done.begin(), done.end(), on) != done.end())
				continue;
			done.push_back(on);
			cv::Mat mask = cv::Mat::zeros(object.size(), CV_8UC1);
			for (size_t k = i; k < board.objects.size() && k < 254; k++)
				if (board.objects[k] == on)
					mask |= object == static_cast<int>(k + 1);
			if (cv::countNonZero(mask & lit) == 0)
				continue;
			if (!(s = height_errors(r.height_mm, truth, lit, e, mask)))
				return s;
			report_errors(a, "  " + on, e, nullptr);
			j.begin_object().str("object", on).num("mean_abs_mm", e.mean_abs_mm);
			j.num("rms_mm", e.rms_mm).num("coverage", e.coverage).num("gross_rate", e.gross_rate);
			j.integer("valid", e.valid).integer("lit_seen", e.lit_seen).end_object();
		}
		j.end_array();
	}
	j.begin_array("files");
	for (const auto &f : written)
		j.str(nullptr, f);
	j.end_array().end_object();
	if (a.json)
		std::printf("%s\n", j.text().c_str());
	info(a, "scan: wrote " + std::to_string(written.size()) + " files to " + a.str("out"));
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("scan", "scan once on a head: pattern, capture, decode, heights, files", usage(), run);

} // namespace fringe::cli
