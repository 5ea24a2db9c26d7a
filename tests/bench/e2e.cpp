// The benchmark's end-to-end run (make bench): frame -> heights + points +
// surface colour, the host's band pipeline as `fringe decode` runs it, with
// a calibration made up for the synthetic frame (common/synth_calib.hpp).
#include "bench/e2e.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include "common/synth_calib.hpp"
#include "session/pipeline.hpp"

struct bench_e2e {
	fringe::calib::Calibration cal;
	fringe::Decoder dec;
	fringe::PipelineOptions opt;
	fringe::ScanResult r;
};

extern "C" struct bench_e2e *bench_e2e_new(const struct fringe_decode_config *cfg, const struct fringe_image *img,
					   unsigned threads)
{
	auto e = std::make_unique<bench_e2e>();
	fringe::Status s = fringe::synth_calibration(*cfg, *img, e->cal);
	if (s)
		s = e->dec.init(*cfg, threads);
	if (!s) {
		std::fprintf(stderr, "e2e: %s\n", s.message().c_str());
		return nullptr;
	}
	e->opt.colour = true;
	return e.release();
}

extern "C" double bench_e2e_run(struct bench_e2e *e, const struct fringe_image *img)
{
	const auto t0 = std::chrono::steady_clock::now();
	fringe::Status s = fringe::process_frame(e->cal, e->dec, *img, e->r, e->opt);
	const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	if (s && e->r.applied_valid == 0)
		s = fringe::Status(fringe::Error::NoFringes, "no height");
	if (!s) {
		std::fprintf(stderr, "e2e: %s\n", s.message().c_str());
		return -1;
	}
	return t;
}

extern "C" void bench_e2e_free(struct bench_e2e *e)
{
	delete e;
}
