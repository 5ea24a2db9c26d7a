// The scan session against fake devices with injected faults: dropped frames
// (retried), late frames and missed trigger edges (errors within the timeout),
// stale frames (never used), USB errors (one reopen), continuous mode.
#include <atomic>
#include <chrono>
#include <thread>

#include "devices/file_devices.hpp"
#include "session/scan_session.hpp"

#include <check.h> // last: it defines a fail() macro

using namespace fringe;

namespace {

constexpr int64_t kMs = 1000000;

void sleep_until_ns(int64_t t)
{
	int64_t d = t - monotonic_ns();
	if (d > 0)
		std::this_thread::sleep_for(std::chrono::nanoseconds(d));
}

struct Shared {
	int64_t shown_ns = 0;   // last flip
	unsigned releases = 0;  // frame holds released
	unsigned handed = 0;    // frames handed out
	bool held_during_decode = false;
	std::shared_ptr<int> live_hold; // the hold of the frame being handed out
};

class FakeDisplay : public PatternDisplay {
public:
	explicit FakeDisplay(Shared &s) : s_(s) {}
	Status show(const RgbImage &, int timeout_ms, int64_t &shown) override
	{
		if (fail)
			return {Error::Device, "display: page flip failed"};
		if (flip_ms > timeout_ms) {
			std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
			return {Error::Timeout, "display: page flip not completed"};
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(flip_ms));
		shown = s_.shown_ns = monotonic_ns();
		shows++;
		return Status::ok();
	}
	uint32_t width() const override { return 64; }
	uint32_t height() const override { return 48; }
	std::string name() const override { return "fake display"; }
	bool fail = false;
	int flip_ms = 1;
	unsigned shows = 0;

private:
	Shared &s_;
};

// The projector's TRIG_OUT: an edge belonging to the previous image just
// after the flip, then the real one `latency` periods after the flip.
class FakeTrigger : public Trigger {
public:
	FakeTrigger(Shared &s, int64_t period_ns) : s_(s), period_(period_ns) {}
	Status open(const TriggerConfig &) override { return Status::ok(); }
	Status flush() override
	{
		pending_ = 0;
		flushes++;
		return Status::ok();
	}
	Status wait_edge(int timeout_ms, int64_t &ts) override
	{
		const int64_t deadline = monotonic_ns() + timeout_ms * kMs;
		int64_t next = 0;
		if (!missed) {
			if (pending_ == 0 && early_edge)
				next = s_.shown_ns + 1 * kMs;
			else
				next = s_.shown_ns + (pending_ == 0 && !early_edge ? 1 : pending_) * period_;
		}
		if (missed || next > deadline) {
			sleep_until_ns(deadline);
			return {Error::Timeout, "trigger: no edge"};
		}
		sleep_until_ns(next);
		pending_++;
		ts = next;
		return Status::ok();
	}
	Status strobe(int) override { return Status::ok(); }
	std::string name() const override { return "fake trigger"; }
	bool missed = false, early_edge = true;
	unsigned flushes = 0;

private:
	Shared &s_;
	int64_t period_;
	int pending_ = 0;
};

// A free-running camera: frame k is exposed from k*P and completes at (k+1)*P.
class FakeCamera : public Camera {
public:
	explicit FakeCamera(Shared &s) : s_(s), px_(64 * 48 * 3, 0) {}
	Status start(const CameraConfig &) override
	{
		if (fail_start)
			return {Error::Device, "camera: start failed"};
		started++;
		return Status::ok();
	}
	Status capture(Frame &out, int timeout_ms) override
	{
		const int64_t now = monotonic_ns();
		out = Frame{};
		if (stale_backlog > 0) { // old frames still queued from before the pattern
			stale_backlog--;
			return fill(out, now - 200 * kMs + stale_backlog, true);
		}
		if (only_stale) {
			std::this_thread::sleep_for(std::chrono::milliseconds(1));
			return fill(out, s_.shown_ns - 50 * kMs, true);
		}
		if (drop_next > 0) {
			drop_next--;
			std::this_thread::sleep_for(std::chrono::milliseconds(2));
			return {Error::BadInput, "camera: frame dropped (error)"};
		}
		int64_t done = (now / period + 1) * period + late_ms * kMs;
		if (done > now + timeout_ms * kMs) {
			sleep_until_ns(now + timeout_ms * kMs);
			return {Error::Timeout, "camera: no frame"};
		}
		sleep_until_ns(done);
		return fill(out, done - period - late_ms * kMs, false);
	}
	void stop() override { stopped++; }
	uint32_t width() const override { return 64; }
	uint32_t height() const override { return 48; }
	std::string name() const override { return "fake camera"; }

	int64_t period = 5 * kMs;
	int stale_backlog = 0, drop_next = 0, late_ms = 0;
	bool only_stale = false, fail_start = false;
	unsigned started = 0, stopped = 0;
	std::vector<int64_t> stale_ts; // timestamps of stale frames handed out

private:
	Status fill(Frame &out, int64_t ts, bool stale)
	{
		if (stale)
			stale_ts.push_back(ts);
		px_.assign(px_.size(), static_cast<uint8_t>(seq_ & 0xFF));
		out.data = px_.data();
		out.width = 64;
		out.height = 48;
		out.stride = 64 * 3;
		out.format = PixelFormat::BGR888;
		out.sequence = seq_++;
		out.timestamp_ns = ts;
		s_.handed++;
		Shared *sh = &s_;
		out.hold = std::shared_ptr<void>(new int(0), [sh](void *p) {
			sh->releases++;
			delete static_cast<int *>(p);
		});
		return Status::ok();
	}
	Shared &s_;
	std::vector<uint8_t> px_;
	uint64_t seq_ = 0;
};

class FakeProjector : public ProjectorControl {
public:
	Status open() override
	{
		opens++;
		return Status::ok();
	}
	Status info(ProjectorInfo &) override { return Status::ok(); }
	Status configure(const ProjectorSetup &) override
	{
		configures++;
		if (fail_configure > 0) {
			fail_configure--;
			return {Error::Device, "usb: write to DLPC350: the projector vanished from USB"};
		}
		return Status::ok();
	}
	Status standby(bool) override { return Status::ok(); }
	std::string name() const override { return "fake projector"; }
	int fail_configure = 0;
	unsigned opens = 0, configures = 0;
};

struct Rig {
	Shared sh;
	Head head;
	FakeCamera *cam;
	FakeDisplay *disp;
	FakeTrigger *trig = nullptr;
	FakeProjector *proj = nullptr;
	ScanOptions opt;
	unsigned decodes = 0;
	int64_t decoded_ts = 0;
	DecodeFn decode;

	explicit Rig(bool trigger = true, bool projector = true)
	{
		head.projector_setup.frame_period_us = 10000; // 10 ms frames keep the tests fast
		auto c = std::make_unique<FakeCamera>(sh);
		cam = c.get();
		head.camera = std::move(c);
		auto d = std::make_unique<FakeDisplay>(sh);
		disp = d.get();
		head.display = std::move(d);
		if (trigger) {
			auto t = std::make_unique<FakeTrigger>(sh, 10 * kMs);
			trig = t.get();
			head.trigger = std::move(t);
			head.trigger_config.input_line = 17;
		}
		if (projector) {
			auto p = std::make_unique<FakeProjector>();
			proj = p.get();
			head.projector = std::move(p);
		}
		opt.pattern.width = 8;
		opt.pattern.height = 8;
		opt.pattern.rgb.assign(8 * 8 * 3, 128);
		opt.show_timeout_ms = 100;
		opt.trigger_timeout_ms = 100;
		opt.capture_timeout_ms = 150;
		decode = [this](const fringe_image &f, ScanResult &r) {
			decodes++;
			decoded_ts = r.timestamp_ns;
			sh.held_during_decode = sh.releases + 1 == sh.handed; // the frame being decoded is not back yet
			ck_assert_int_eq(f.width, 64);
			ck_assert_int_eq(f.height, 48);
			return Status::ok();
		};
	}
};

long elapsed_ms(std::chrono::steady_clock::time_point t0)
{
	return long(std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count());
}

} // namespace

START_TEST(scan_with_trigger)
{
	Rig r;
	r.cam->stale_backlog = 3;
	ScanResult res;
	ScanStats st;
	Status s = run_scan(r.head, r.opt, r.decode, res, &st);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_uint_eq(r.decodes, 1);
	ck_assert(st.by_trigger);
	ck_assert_uint_eq(st.early_edges, 1);          // the edge of the previous image was skipped
	ck_assert(st.on_ns >= st.shown_ns + 5 * kMs);  // one frame of projector latency
	ck_assert(res.timestamp_ns >= st.on_ns);       // exposed after the pattern was on
	ck_assert_uint_ge(st.stale, 3);
	ck_assert_uint_eq(r.trig->flushes, 1);
	ck_assert_uint_eq(r.proj->configures, 1);
	ck_assert_uint_eq(r.cam->stopped, 1);
	for (int64_t t : r.cam->stale_ts)
		ck_assert(t != res.timestamp_ns);
	ck_assert(r.sh.held_during_decode); // decoded from the camera's buffer, no copy first
	ck_assert_uint_eq(r.sh.releases, r.sh.handed); // and every buffer went back after
	ck_assert_str_eq(res.source.c_str(), "fake camera");
	ck_assert_int_eq(res.frame.type(), CV_8UC3);
}
END_TEST

START_TEST(scan_without_trigger_uses_latency)
{
	// No trigger: the pattern is taken to be on one projector frame after the flip.
	Rig r(false, true);
	ScanResult res;
	ScanStats st;
	Status s = run_scan(r.head, r.opt, r.decode, res, &st);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert(!st.by_trigger);
	ck_assert_int_eq(st.on_ns - st.shown_ns, 10 * kMs);
	ck_assert(res.timestamp_ns >= st.on_ns);
	// Without a projector control, no latency.
	Rig r2(false, false);
	s = run_scan(r2.head, r2.opt, r2.decode, res, &st);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_int_eq(st.on_ns, st.shown_ns);
}
END_TEST

START_TEST(settle_frames)
{
	Rig r;
	r.head.settle_frames = 2;
	ScanResult res;
	ScanStats st;
	Status s = run_scan(r.head, r.opt, r.decode, res, &st);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_uint_eq(st.settled, 2);
	ck_assert(res.timestamp_ns >= st.on_ns + 2 * r.cam->period);
}
END_TEST

START_TEST(dropped_frames_retried)
{
	Rig r;
	r.cam->drop_next = 2;
	ScanResult res;
	ScanStats st;
	Status s = run_scan(r.head, r.opt, r.decode, res, &st);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_uint_eq(st.dropped, 2);
	ck_assert_uint_eq(r.decodes, 1);

	Rig r2;
	r2.cam->drop_next = 10;
	s = run_scan(r2.head, r2.opt, r2.decode, res, &st);
	ck_assert_int_eq(int(s.code()), int(Error::Device));
	ck_assert(s.message().find("dropped") != std::string::npos);
	ck_assert_uint_eq(r2.decodes, 0);
}
END_TEST

START_TEST(late_frame_times_out)
{
	Rig r;
	r.cam->late_ms = 400;
	ScanResult res;
	auto t0 = std::chrono::steady_clock::now();
	ScanSession ss(r.head, r.opt);
	ck_assert(ss.open());
	ck_assert(ss.show());
	auto t1 = std::chrono::steady_clock::now();
	Status s = ss.capture(r.decode, res);
	long ms = elapsed_ms(t1);
	ck_assert_int_eq(int(s.code()), int(Error::Timeout));
	ck_assert_int_ge(ms, 140);
	ck_assert_int_lt(ms, 400); // within the 150 ms capture timeout (plus slack for a loaded machine)
	ck_assert_uint_eq(r.decodes, 0);
	(void)t0;
}
END_TEST

START_TEST(missed_trigger_edge)
{
	Rig r;
	r.trig->missed = true;
	ScanResult res;
	auto t0 = std::chrono::steady_clock::now();
	Status s = run_scan(r.head, r.opt, r.decode, res);
	long ms = elapsed_ms(t0);
	ck_assert_int_eq(int(s.code()), int(Error::Timeout));
	ck_assert(s.message().find("trigger") != std::string::npos);
	ck_assert_int_lt(ms, 400);
	ck_assert_uint_eq(r.decodes, 0);
}
END_TEST

START_TEST(stale_frames_never_used)
{
	// A camera that only ever delivers frames from before the pattern.
	Rig r;
	r.cam->only_stale = true;
	ScanResult res;
	ScanStats st;
	Status s = run_scan(r.head, r.opt, r.decode, res, &st);
	ck_assert(!s.is_ok());
	ck_assert(s.code() == Error::Device || s.code() == Error::Timeout);
	ck_assert_uint_eq(r.decodes, 0);

	// Without a trigger, a frame exposed during the projector's latency
	// (after the flip, before the image is on) is stale too.
	Rig r2(false, true);
	r2.cam->period = 3 * kMs;
	s = run_scan(r2.head, r2.opt, r2.decode, res, &st);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert(res.timestamp_ns >= st.shown_ns + 10 * kMs);
	ck_assert_uint_ge(st.stale, 1);
}
END_TEST

START_TEST(usb_error)
{
	// One USB error: reopened and configured again.
	Rig r;
	r.proj->fail_configure = 1;
	ScanResult res;
	Status s = run_scan(r.head, r.opt, r.decode, res);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_uint_eq(r.proj->opens, 2);
	// A persistent one: a Device error, and the camera never starts.
	Rig r2;
	r2.proj->fail_configure = 5;
	s = run_scan(r2.head, r2.opt, r2.decode, res);
	ck_assert_int_eq(int(s.code()), int(Error::Device));
	ck_assert(s.message().find("vanished") != std::string::npos);
	ck_assert_uint_eq(r2.cam->started, 0);
	ck_assert_uint_eq(r2.proj->opens, 2);
}
END_TEST

START_TEST(display_faults)
{
	Rig r;
	r.disp->fail = true;
	ScanResult res;
	Status s = run_scan(r.head, r.opt, r.decode, res);
	ck_assert_int_eq(int(s.code()), int(Error::Device));
	Rig r2;
	r2.disp->flip_ms = 1000;
	auto t0 = std::chrono::steady_clock::now();
	s = run_scan(r2.head, r2.opt, r2.decode, res);
	ck_assert_int_eq(int(s.code()), int(Error::Timeout));
	ck_assert_int_lt(elapsed_ms(t0), 400);
	// Missing pieces are usage errors.
	Rig r3;
	r3.opt.pattern = RgbImage{};
	ck_assert_int_eq(int(run_scan(r3.head, r3.opt, r3.decode, res).code()), int(Error::Usage));
	Rig r4;
	r4.cam->fail_start = true;
	ck_assert_int_eq(int(run_scan(r4.head, r4.opt, r4.decode, res).code()), int(Error::Device));
}
END_TEST

START_TEST(continuous)
{
	Rig r;
	r.opt.count = 4;
	std::vector<int64_t> ts;
	std::vector<uint64_t> seq;
	Status s = run_stream(r.head, r.opt, r.decode, [&](const ScanResult &res, const ScanStats &st) {
		ck_assert(res.timestamp_ns >= st.on_ns);
		ts.push_back(res.timestamp_ns);
		seq.push_back(res.sequence);
		return Status::ok();
	});
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_uint_eq(ts.size(), 4);
	for (size_t i = 1; i < ts.size(); i++) {
		ck_assert(ts[i] > ts[i - 1]); // never the same frame twice
		ck_assert(seq[i] > seq[i - 1]);
	}
	ck_assert_uint_eq(r.disp->shows, 1); // the pattern stays up
	ck_assert_uint_eq(r.decodes, 4);

	// stop() ends it; a callback error ends it with that error.
	Rig r2;
	int n = 0;
	r2.opt.stop = [&] { return n >= 2; };
	s = run_stream(r2.head, r2.opt, r2.decode, [&](const ScanResult &, const ScanStats &) {
		n++;
		return Status::ok();
	});
	ck_assert(s.is_ok());
	ck_assert_int_eq(n, 2);
	Rig r3;
	r3.opt.reshow_each_scan = true;
	r3.opt.count = 5;
	s = run_stream(r3.head, r3.opt, r3.decode, [&](const ScanResult &, const ScanStats &st) {
		return st.scans >= 2 ? Status(Error::Output, "disk full") : Status::ok();
	});
	ck_assert_int_eq(int(s.code()), int(Error::Output));
	ck_assert_uint_eq(r3.disp->shows, 2);
}
END_TEST

START_TEST(frame_conversion)
{
	uint8_t px[2 * 2 * 3 + 6] = {1, 2, 3, 4, 5, 6, 0, 0, 0, 7, 8, 9, 10, 11, 12, 0, 0, 0};
	Frame f;
	f.data = px;
	f.width = 2;
	f.height = 2;
	f.stride = 9; // padded rows
	f.format = PixelFormat::RGB888;
	cv::Mat bgr;
	ck_assert(frame_to_bgr(f, bgr));
	ck_assert_int_eq(bgr.at<cv::Vec3b>(0, 0)[0], 3);
	ck_assert_int_eq(bgr.at<cv::Vec3b>(1, 1)[2], 10);
	f.format = PixelFormat::BGR888;
	ck_assert(frame_to_bgr(f, bgr));
	ck_assert_int_eq(bgr.at<cv::Vec3b>(1, 0)[0], 7);
	f.stride = 5;
	ck_assert(!frame_to_bgr(f, bgr));
}
END_TEST

int main(void)
{
	Suite *su = suite_create("session");
	TCase *tc = tcase_create("session");
	tcase_set_timeout(tc, 20);
	tcase_add_test(tc, scan_with_trigger);
	tcase_add_test(tc, scan_without_trigger_uses_latency);
	tcase_add_test(tc, settle_frames);
	tcase_add_test(tc, dropped_frames_retried);
	tcase_add_test(tc, late_frame_times_out);
	tcase_add_test(tc, missed_trigger_edge);
	tcase_add_test(tc, stale_frames_never_used);
	tcase_add_test(tc, usb_error);
	tcase_add_test(tc, display_faults);
	tcase_add_test(tc, continuous);
	tcase_add_test(tc, frame_conversion);
	suite_add_tcase(su, tc);
	SRunner *sr = srunner_create(su);
	srunner_run_all(sr, CK_NORMAL);
	int nf = srunner_ntests_failed(sr);
	srunner_free(sr);
	return nf ? 1 : 0;
}
