// Faults on the head, end to end through the scan session: the simulated
// head (platform/sim) with its fault injection, camera at 64 x 16 so every
// scan is quick. Two projector images alternate, white and black, and every
// result is checked against the one that was meant to be on: a frame from
// before the pattern change (stale, duplicated, late) must never be used.
// Every failure must come back with its own error class within its timeout.
// The device fakes of check_session.cpp and check_dlpc350.cpp cover the same
// session paths with exact timing, and the projector vanishing from USB in
// the middle of a command.
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "platform/sim/board.hpp"
#include "platform/sim/scene.hpp"
#include "session/scan_session.hpp"

extern "C" {
#include <check.h>
}

using namespace fringe;

namespace {

const std::string kScenes = "../platform/sim/scenes/";

RgbImage flat(uint32_t w, uint32_t h, uint8_t v)
{
	RgbImage img;
	img.width = w;
	img.height = h;
	img.rgb.assign(size_t(w) * h * 3, v);
	return img;
}

// The shipped reference plane with the camera cut to 64 x 16 (same optics).
sim::Scene small_scene()
{
	sim::Scene sc;
	Status s = sim::load_scene(kScenes + "plane_0.yaml", sc);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	sc.camera.width = 64;
	sc.camera.height = 16;
	sc.camera.cx = 31.5;
	sc.camera.cy = 7.5;
	return sc;
}

Head make(const sim::FaultConfig &f, uint64_t seed)
{
	sim::SimOptions o;
	o.seed = seed;
	o.faults = f;
	Head h;
	Status s = sim::make_head(small_scene(), o, h);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	return h;
}

double mean_of(const cv::Mat &bgr)
{
	return cv::mean(bgr)[1];
}

long ms_since(std::chrono::steady_clock::time_point t0)
{
	return long(std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count());
}

// A display that disappears (unplugged, mode lost) after `ok_shows` shows.
class VanishingDisplay : public PatternDisplay {
public:
	VanishingDisplay(std::unique_ptr<PatternDisplay> d, int ok_shows) : d_(std::move(d)), left_(ok_shows) {}
	Status show(const RgbImage &img, int timeout_ms, int64_t &shown_ns) override
	{
		if (left_-- <= 0)
			return {Error::Device, "display: the connector went away (unplugged)"};
		return d_->show(img, timeout_ms, shown_ns);
	}
	uint32_t width() const override { return d_->width(); }
	uint32_t height() const override { return d_->height(); }
	std::string name() const override { return d_->name(); }

private:
	std::unique_ptr<PatternDisplay> d_;
	int left_;
};

struct Tally {
	int ok = 0, timeout = 0, device = 0, other = 0, wrong = 0;
	long worst_ms = 0;
};

// n scans alternating white and black, each a fresh session (as `fringe
// scan` does); a scan that succeeds must hold a frame of its own image.
Tally alternate(Head &h, int n, const ScanOptions &base)
{
	Tally t;
	const RgbImage white = flat(h.display->width(), h.display->height(), 255);
	const RgbImage black = flat(h.display->width(), h.display->height(), 0);
	for (int i = 0; i < n; i++) {
		ScanOptions o = base;
		const bool bright = i % 2 == 0;
		o.pattern = bright ? white : black;
		bool right = true;
		DecodeFn check = [&](const fringe_image &f, ScanResult &) -> Status {
			double m = mean_of(cv::Mat(int(f.height), int(f.width), CV_8UC3, const_cast<uint8_t *>(f.data), f.stride));
			right = bright ? m > 100 : m < 40;
			return Status::ok();
		};
		ScanResult r;
		auto t0 = std::chrono::steady_clock::now();
		Status s = run_scan(h, o, check, r);
		long ms = ms_since(t0);
		t.worst_ms = std::max(t.worst_ms, ms);
		if (s.is_ok()) {
			t.ok++;
			t.wrong += !right;
		} else if (s.code() == Error::Timeout) {
			t.timeout++;
		} else if (s.code() == Error::Device) {
			t.device++;
		} else {
			t.other++;
		}
	}
	return t;
}

ScanOptions quick_options()
{
	ScanOptions o;
	o.show_timeout_ms = 200;
	o.trigger_timeout_ms = 200;
	o.capture_timeout_ms = 400;
	return o;
}

// The longest a failing scan may take: its waits plus rendering and start-up slack.
constexpr long kSlackMs = 600;

} // namespace

START_TEST(stale_duplicate_dropped_never_used)
{
	sim::FaultConfig f;
	f.stale_rate = 0.4;
	f.duplicate_rate = 0.3;
	f.drop_rate = 0.3;
	Head h = make(f, 11);
	ScanOptions o = quick_options();
	Tally t = alternate(h, 16, o);
	printf("faults stale 0.4 duplicate 0.3 drop 0.3: %d ok, %d timeout, %d device, %d wrong frames, worst %ld ms\n",
	       t.ok, t.timeout, t.device, t.wrong, t.worst_ms);
	ck_assert_int_eq(t.wrong, 0);
	ck_assert_int_eq(t.other, 0);
	ck_assert_int_ge(t.ok, 12); // retried past the bad frames
	ck_assert_int_le(t.worst_ms, o.show_timeout_ms + o.capture_timeout_ms + kSlackMs);
}
END_TEST

START_TEST(camera_timeout)
{
	sim::FaultConfig f;
	f.drop_rate = 1; // the camera delivers nothing
	Head h = make(f, 12);
	ScanOptions o = quick_options();
	Tally t = alternate(h, 2, o);
	ck_assert_int_eq(t.timeout, 2);
	ck_assert_int_le(t.worst_ms, o.capture_timeout_ms + o.show_timeout_ms + kSlackMs);
	f = sim::FaultConfig();
	f.late_rate = 1;
	f.late_ms = 2000; // beyond the capture wait: the frame is gone
	Head h2 = make(f, 13);
	t = alternate(h2, 2, o);
	ck_assert_int_eq(t.timeout, 2);
	ck_assert_int_le(t.worst_ms, o.capture_timeout_ms + o.show_timeout_ms + kSlackMs);
	f.late_ms = 60; // within it: a delay, the right frame
	Head h3 = make(f, 14);
	t = alternate(h3, 4, o);
	ck_assert_int_eq(t.ok, 4);
	ck_assert_int_eq(t.wrong, 0);
}
END_TEST

START_TEST(trigger_missed_and_doubled)
{
	sim::FaultConfig f;
	f.trigger_miss_rate = 1;
	Head h = make(f, 21);
	ScanOptions o = quick_options();
	Tally t = alternate(h, 2, o);
	ck_assert_int_eq(t.timeout, 2); // no edge: reported, never a guess
	ck_assert_int_le(t.worst_ms, o.show_timeout_ms + o.trigger_timeout_ms + kSlackMs);
	f.trigger_miss_rate = 0.4;
	Head h2 = make(f, 22);
	t = alternate(h2, 10, o);
	ck_assert_int_eq(t.wrong, 0);
	ck_assert_int_eq(t.ok + t.timeout, 10);
	ck_assert_int_gt(t.ok, 0);
	f = sim::FaultConfig();
	f.trigger_double_rate = 1;
	f.trigger_jitter_us = 200;
	Head h3 = make(f, 23);
	t = alternate(h3, 8, o);
	ck_assert_int_eq(t.ok, 8);
	ck_assert_int_eq(t.wrong, 0);
}
END_TEST

START_TEST(projector_usb)
{
	sim::FaultConfig f;
	f.usb_open_fails = true;
	Head h = make(f, 31);
	ScanOptions o = quick_options();
	Tally t = alternate(h, 2, o);
	ck_assert_int_eq(t.device, 2);
	ck_assert_int_le(t.worst_ms, kSlackMs);
	f = sim::FaultConfig();
	f.usb_error_rate = 0.3; // the session reopens once after a USB error
	Head h2 = make(f, 32);
	t = alternate(h2, 12, o);
	ck_assert_int_eq(t.wrong, 0);
	ck_assert_int_eq(t.ok + t.device, 12);
	ck_assert_int_ge(t.ok, 8);
}
END_TEST

START_TEST(display_vanishes_mid_stream)
{
	Head h = make(sim::FaultConfig(), 41);
	h.display = std::make_unique<VanishingDisplay>(std::move(h.display), 3);
	ScanOptions o = quick_options();
	o.pattern = flat(h.display->width(), h.display->height(), 255);
	o.reshow_each_scan = true;
	o.count = 10;
	int results = 0;
	auto t0 = std::chrono::steady_clock::now();
	Status s = run_stream(h, o, nullptr, [&](const ScanResult &r, const ScanStats &) -> Status {
		ck_assert(mean_of(r.frame) > 100);
		results++;
		return Status::ok();
	});
	ck_assert_int_eq(int(s.code()), int(Error::Device));
	ck_assert(s.message().find("unplugged") != std::string::npos);
	ck_assert_int_eq(results, 3); // the frames before it went away, none after
	ck_assert_int_le(ms_since(t0), 3 * 300 + kSlackMs);
}
END_TEST

START_TEST(stream_random_faults_every_frame_accounted)
{
	sim::FaultConfig f;
	f.drop_rate = 0.2;
	f.duplicate_rate = 0.2;
	f.stale_rate = 0.2;
	f.late_rate = 0.1;
	f.late_ms = 50;
	f.trigger_double_rate = 0.2;
	f.saturate_rate = 0.1;
	Head h = make(f, 51);
	ScanOptions o = quick_options();
	o.pattern = flat(h.display->width(), h.display->height(), 200);
	o.count = 20;
	uint64_t last_seq = 0;
	int results = 0, reordered = 0;
	Status s = run_stream(h, o, nullptr, [&](const ScanResult &r, const ScanStats &) -> Status {
		if (results > 0 && r.sequence <= last_seq)
			reordered++; // the same or an older frame twice
		last_seq = r.sequence;
		results++;
		return Status::ok();
	});
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_int_eq(results, 20);
	ck_assert_int_eq(reordered, 0);
}
END_TEST

int main()
{
	Suite *s = suite_create("faults");
	TCase *tc = tcase_create("sim head");
	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, stale_duplicate_dropped_never_used);
	tcase_add_test(tc, camera_timeout);
	tcase_add_test(tc, trigger_missed_and_doubled);
	tcase_add_test(tc, projector_usb);
	tcase_add_test(tc, display_vanishes_mid_stream);
	tcase_add_test(tc, stream_random_faults_every_frame_accounted);
	suite_add_tcase(s, tc);
	SRunner *sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	int failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
