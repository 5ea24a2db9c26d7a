// The host's band pipeline (session/pipeline.hpp), its thread pool
// (core/thread_pool.hpp) and the Decoder shared between threads: the same
// planes for any number of threads, from RGB888 with a padded stride as
// from the BGR copy, as the steps it replaces one after another; and the
// decoder's own period measurement (fringe_decode_period).
#include <atomic>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "calib/calibration.hpp"
#include "common/synth_calib.hpp"
#include "core/thread_pool.hpp"
#include "session/pipeline.hpp"
extern "C" {
#include "common/frame.h"
}
#include <check.h> // last: it defines a fail() macro

using namespace fringe;

namespace {

constexpr uint32_t W = 320, H = 96;

// A synthetic frame (RGB888, stride padded by 5 bytes) and its decoder config.
struct Fixture {
	fringe_pattern pat{};
	frame f{};
	fringe_decode_config cfg{};
	explicit Fixture(double scale = 0.8, uint32_t stride_pad = 5)
	{
		fringe_pattern_config pc{};
		pc.width = 1024;
		pc.height = 768;
		ck_assert_int_eq(fringe_pattern_init(&pat, &pc), 0);
		frame_spec sp{};
		sp.pat = &pat;
		sp.width = W;
		sp.height = H;
		sp.scale = scale;
		sp.stride_pad = stride_pad;
		sp.cam.blur = 0.7;
		sp.cam.noise = 2;
		frame_make(&f, &sp);
		sp.scale = 0.8; // the decoder's period is always that of scale 0.8
		frame_decode_config(&sp, &cfg);
	}
	~Fixture() { frame_free(&f); }
	fringe_image view() const { return fringe_image{f.data, f.width, f.height, f.stride, f.format}; }
};

bool same(const cv::Mat &a, const cv::Mat &b)
{
	if (a.size() != b.size() || a.type() != b.type())
		return false;
	for (int y = 0; y < a.rows; y++)
		if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0)
			return false;
	return true;
}

} // namespace

START_TEST(pool_runs_every_part_once)
{
	ThreadPool pool(3);
	ck_assert_uint_eq(pool.size(), 3);
	std::atomic<unsigned> calls[3] = {{0}, {0}, {0}};
	auto fn = [&](unsigned t) { calls[t]++; };
	// two callers at once take turns: every run still calls each part once
	std::thread other([&] {
		for (int i = 0; i < 200; i++)
			pool.run(fn);
	});
	for (int i = 0; i < 200; i++)
		pool.run(fn);
	other.join();
	for (auto &c : calls)
		ck_assert_uint_eq(c.load(), 400);
	ThreadPool one(1);
	unsigned n = 0;
	one.run([&](unsigned t) { n += 1 + t; });
	ck_assert_uint_eq(n, 1);
}
END_TEST

START_TEST(decoder_shared_between_threads)
{
	Fixture fx;
	Decoder one, shared;
	ck_assert(one.init(fx.cfg, 1).is_ok());
	ck_assert(shared.init(fx.cfg, 3).is_ok());
	DecodeResult want, a, b;
	ck_assert(one.decode(fx.view(), want).is_ok());
	ck_assert_int_gt(want.valid, long(W) * H / 2);
	bool ok_a = true, ok_b = true;
	std::thread t([&] {
		for (int i = 0; i < 10; i++)
			ok_a = ok_a && shared.decode(fx.view(), a).is_ok() && same(a.phase, want.phase) &&
			       same(a.flags, want.flags) && a.valid == want.valid;
	});
	for (int i = 0; i < 10; i++)
		ok_b = ok_b && shared.decode(fx.view(), b).is_ok() && same(b.phase, want.phase) &&
		       same(b.flags, want.flags) && b.valid == want.valid;
	t.join();
	ck_assert(ok_a && ok_b);
}
END_TEST

// _i: 0 vertical fringes (bands of lines are bands of rows), 1 the frame
// transposed, horizontal fringes (the rows' work after all lines).
START_TEST(pipeline_matches_the_steps)
{
	Fixture fx;
	const bool across = _i == 1;
	cv::Mat rgb(int(H), int(W), CV_8UC3, fx.f.data, fx.f.stride), rgb_t;
	fringe_image view = fx.view();
	fringe_decode_config cfg = fx.cfg;
	if (across) {
		cv::transpose(rgb, rgb_t);
		rgb = rgb_t;
		view = fringe_image{rgb.data, uint32_t(rgb.cols), uint32_t(rgb.rows), uint32_t(rgb.step[0]), FRINGE_FMT_RGB888};
		cfg.orientation = FRINGE_HORIZONTAL;
		cfg.width = H;
		cfg.height = W;
	}
	calib::Calibration cal;
	ck_assert(synth_calibration(cfg, view, cal).is_ok());
	cal.pattern.orientation = cfg.orientation;
	// the steps one after another, on the BGR copy
	Decoder ref_dec;
	ck_assert(ref_dec.init(cfg, 1).is_ok());
	ScanResult want;
	cv::cvtColor(rgb, want.frame, cv::COLOR_RGB2BGR);
	ck_assert(ref_dec.decode(want.frame, want.decode).is_ok());
	ck_assert(calib::check_frame(cal, want).is_ok());
	ck_assert(calib::apply(cal, want).is_ok());
	ColourOptions co;
	co.axis = across ? CodingAxis::Columns : CodingAxis::Rows;
	co.period_px = cal.period_q16 / 65536.0;
	ck_assert(estimate_colour(want.frame, want.decode, co, want.colour).is_ok());
	ck_assert(!want.decode.surface.empty()); // colour mode: the decoder's surface colour plane
	PipelineOptions opt;
	opt.colour = true;
	// 0 threads: 2 threads, the decoder without its surface plane (the host's estimate)
	for (unsigned threads : {1u, 2u, 5u, 0u}) {
		Decoder dec;
		ck_assert(dec.init(cfg, threads ? threads : 2u).is_ok());
		dec.surface_colour = threads != 0;
		for (int from_copy = 0; from_copy < 2; from_copy++) {
			ScanResult r;
			if (from_copy)
				r.frame = want.frame.clone();
			ck_assert(process_frame(cal, dec, from_copy ? bgr_view(r.frame) : view, r, opt).is_ok());
			ck_assert(r.applied);
			ck_assert(check_and_apply(cal, r).is_ok());
			ck_assert_int_gt(r.applied_valid, long(W) * H / 2);
			ck_assert(same(r.frame, want.frame));
			ck_assert(same(r.decode.phase, want.decode.phase));
			ck_assert(same(r.decode.flags, want.decode.flags));
			ck_assert(same(r.decode.quality, want.decode.quality));
			ck_assert(same(r.height_mm, want.height_mm));
			ck_assert(same(r.points, want.points));
			if (dec.surface_colour) {
				ck_assert(r.colour.empty());
				ck_assert(same(r.decode.surface, want.decode.surface));
			} else {
				ck_assert(r.decode.surface.empty());
				ck_assert(same(r.colour, want.colour));
			}
			ck_assert_int_eq(r.decode.valid, want.decode.valid);
		}
	}
}
END_TEST

START_TEST(decoder_measures_the_period)
{
	// a frame of the calibrated period, and frames whose fringes are 25 %
	// narrower or wider (another pattern): the measured period follows
	for (double scale : {0.8, 1.0, 0.64}) {
		Fixture fx(scale);
		Decoder dec;
		ck_assert(dec.init(fx.cfg, 2).is_ok());
		DecodeResult r;
		(void)dec.decode(fx.view(), r); // may be refused as another sequence; the stats are there
		ck_assert_uint_gt(r.period_q16, 0);
		const double seen = r.period_q16 / double(fx.cfg.period_q16), want = 0.8 / scale;
		ck_assert_msg(std::abs(seen / want - 1) < 0.04, "scale %.2f: period %.3f of the configured, want %.3f", scale,
			      seen, want);
	}
	fringe_decode_stats none{};
	Fixture fx;
	fringe_decoder dec;
	uint32_t p = 0;
	ck_assert_int_eq(fringe_decoder_init(&dec, &fx.cfg), 0);
	ck_assert_int_eq(fringe_decode_period(&dec, &none, &p), FRINGE_ERR_NOFRINGE);
	ck_assert_int_eq(fringe_decode_period(&dec, nullptr, &p), FRINGE_ERR_INVAL);
}
END_TEST

int main(void)
{
	Suite *su = suite_create("pipeline");
	TCase *tc = tcase_create("pipeline");
	tcase_set_timeout(tc, 30);
	tcase_add_test(tc, pool_runs_every_part_once);
	tcase_add_test(tc, decoder_shared_between_threads);
	tcase_add_loop_test(tc, pipeline_matches_the_steps, 0, 2);
	tcase_add_test(tc, decoder_measures_the_period);
	suite_add_tcase(su, tc);
	SRunner *sr = srunner_create(su);
	srunner_run_all(sr, CK_NORMAL);
	int nf = srunner_ntests_failed(sr);
	srunner_free(sr);
	return nf ? 1 : 0;
}
