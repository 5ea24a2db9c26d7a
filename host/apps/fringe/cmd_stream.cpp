// fringe stream: continuous capture and decode on a head, with frame rate,
// latency and dropped-frame counts; writes every Nth result or the latest.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <vector>

#include "boards.hpp"
#include "core/interrupt.hpp"
#include "result_common.hpp"
#include "session/decode_fn.hpp"
#include "session/scan_session.hpp"

namespace fringe::cli {
namespace {

std::string usage()
{
	return std::string("usage: fringe stream --calib FILE [--frames N] [--out DIR] [options]\n\n"
			   "Shows the pattern once and decodes frames continuously (Ctrl-C stops after the\n"
			   "current frame). Prints frames per second, latency (exposure start to heights\n"
			   "ready) and dropped frames. With --out, writes every Nth result (--every N) into\n"
			   "DIR/frame_<sequence>/, or with --latest replaces DIR/latest/ each time.\n\n"
			   "options:\n"
			   "  --calib FILE             calibration file (fringe calibrate)\n"
			   "  --frames N               stop after N results (default: until interrupted)\n"
			   "  --out DIR                write results here\n"
			   "  --every N                write every Nth result (default 10)\n"
			   "  --latest                 keep only the latest result, in DIR/latest/\n"
			   "  --threads N              decode threads (default: every core)\n") +
	       board_options_help() + output_options_help() +
	       "\nexample:\n"
	       "  fringe stream --board sim --calib out/demo/calib.yaml --frames 100 --out out/stream --latest\n";
}

int64_t now_ns()
{
	timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

Status run(const Args &a)
{
	Status s = a.only({"calib", "frames", "out", "every", "latest", "threads"}, {&board_option_keys(), &output_option_keys()});
	if (!s)
		return s;
	long frames, every;
	if (!(s = a.integer("frames", 0, 0, 100000000, frames)) || !(s = a.integer("every", 10, 1, 1000000, every)))
		return s;
	OutputOptions oo;
	if (!(s = parse_output_options(a.opts_, oo)))
		return s;
	const std::string out = a.str("out");
	const bool latest = a.has("latest");
	if (latest && out.empty())
		return {Error::Usage, "--latest needs --out DIR"};

	Board board;
	Calibrated c;
	ScanOptions so;
	if (!(s = open_calibrated_head(a, board, c, so)))
		return s;
	so.count = unsigned(frames);
	so.stop = [] { return stop_signal() != 0; }; // SIGINT/SIGTERM: the stream ends after the current frame

	long n = 0, no_fringes = 0, written_sets = 0, png_clipped = 0;
	unsigned long dropped = 0, stale = 0; // totals over the stream (ScanStats counts per frame)
	// The latency median over the last kLatencyWindow frames (bounded memory
	// for a stream that runs for days).
	constexpr size_t kLatencyWindow = 4096;
	std::vector<double> latency_ms;
	size_t latency_next = 0;
	double latency_last = 0;
	const int64_t t0 = now_ns();
	auto on_result = [&](const ScanResult &res, const ScanStats &st) -> Status {
		n++;
		dropped += st.dropped;
		stale += st.stale;
		ScanResult r = res;
		std::string dir;
		if (!out.empty() && (latest || (n - 1) % every == 0))
			dir = latest ? out + "/latest" : out + "/frame_" + std::to_string(r.sequence);
		OutputSummary sum;
		Status fs = finish_result(c, r, oo, dir, nullptr, &sum);
		png_clipped += sum.png.clipped;
		if (fs.code() == Error::Interrupted) {
			return Status::ok(); // this result discarded; the stream ends at the stop check
		} else if (fs.code() == Error::NoFringes) {
			no_fringes++; // reported, not fatal: the next frame may be fine
		} else if (!fs) {
			return fs;
		} else if (!dir.empty()) {
			written_sets++;
		}
		const int64_t t = now_ns();
		latency_last = (t - r.timestamp_ns) / 1e6;
		if (latency_ms.size() < kLatencyWindow)
			latency_ms.push_back(latency_last);
		else
			latency_ms[latency_next++ % kLatencyWindow] = latency_last;
		double secs = (t - t0) / 1e9;
		char line[200];
		std::snprintf(line, sizeof line, "stream: frame %ld  %.1f fps  latency %.0f ms  dropped %u  stale %u%s", n,
			      n / std::max(secs, 1e-9), latency_last, st.dropped, st.stale,
			      fs.code() == Error::NoFringes ? "  (no fringes)" : "");
		progress(a, line);
		return Status::ok();
	};
	s = run_stream(board.head, so, process_with(*c.cal, c.decoder, pipeline_options(oo, false)), on_result);
	if (!a.quiet)
		std::fprintf(stderr, "\n");
	double secs = (now_ns() - t0) / 1e9;
	std::vector<double> lat = latency_ms;
	std::sort(lat.begin(), lat.end());
	double med = lat.empty() ? 0 : lat[lat.size() / 2];
	Json j;
	j.begin_object().str("board", board.name).integer("frames", n).num("seconds", secs);
	j.num("fps", n / std::max(secs, 1e-9)).num("latency_median_ms", med);
	j.integer("dropped", long(dropped)).integer("stale", long(stale)).integer("no_fringes", no_fringes);
	j.integer("written", written_sets).integer("png_clipped", png_clipped).boolean("ok", s.is_ok());
	if (!s)
		j.str("error", s.context("stream").message()).integer("exit", s.exit_code());
	warnings_json(j, c);
	j.end_object();
	if (a.json)
		std::printf("%s\n", j.text().c_str());
	a.json_written = a.json;
	char line[200];
	std::snprintf(line, sizeof line,
		      "stream: %ld frames in %.1f s (%.1f fps), median latency %.0f ms, %lu dropped, %lu stale, %ld without fringes",
		      n, secs, n / std::max(secs, 1e-9), med, dropped, stale, no_fringes);
	info(a, line);
	return s.context("stream");
}

} // namespace

FRINGE_COMMAND("stream", "capture and decode continuously; fps, latency, dropped frames", usage(), run);

} // namespace fringe::cli
