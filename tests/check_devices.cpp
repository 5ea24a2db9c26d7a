// Device backends against fakes of their seams: the capture request life
// cycle, buffer mapping, DRM connector/mode choice and blit, GPIO edge waits,
// the headless file devices, the Pi board file, and (on a machine without
// hardware) the real backends failing cleanly.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <sys/mman.h>
#include <thread>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "devices/dlpc350_usb.hpp"
#include "devices/drm_display.hpp"
#include "devices/enumerate.hpp"
#include "devices/file_devices.hpp"
#include "devices/gpiod_trigger.hpp"
#include "devices/libcamera_camera.hpp"
#include "devices/mapped_buffer.hpp"
#include "devices/request_loop.hpp"
#include "platform/rpi/rpi_board.hpp"

#include <check.h> // last: it defines a fail() macro

using namespace fringe;

namespace {

long ms_since(std::chrono::steady_clock::time_point t0)
{
	return long(std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count());
}

// A fake camera pipeline: queued requests complete on its own thread after
// `delay`, some cancelled, as libcamera's requestCompleted would.
struct FakePipeline {
	std::mutex m;
	std::deque<void *> queued;
	std::atomic<bool> quit{false};
	std::atomic<int> cancel_next{0};
	std::atomic<int> fail_queue{0};
	std::atomic<unsigned> queues{0};
	RequestLoop *loop = nullptr;
	std::thread th;

	int queue(void *r)
	{
		if (fail_queue > 0) {
			fail_queue--;
			return -19; // -ENODEV
		}
		std::lock_guard<std::mutex> l(m);
		queued.push_back(r);
		queues++;
		return 0;
	}
	void run(int delay_ms)
	{
		th = std::thread([this, delay_ms] {
			while (!quit) {
				std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
				void *r = nullptr;
				{
					std::lock_guard<std::mutex> l(m);
					if (queued.empty())
						continue;
					r = queued.front();
					queued.pop_front();
				}
				bool c = cancel_next > 0;
				if (c)
					cancel_next--;
				loop->complete(r, c);
			}
		});
	}
	~FakePipeline()
	{
		quit = true;
		if (th.joinable())
			th.join();
	}
};

} // namespace

START_TEST(request_life_cycle)
{
	int reqs[3];
	FakePipeline p;
	RequestLoop loop([&p](void *r) { return p.queue(r); });
	p.loop = &loop;
	loop.start();
	for (int &r : reqs)
		ck_assert_int_eq(p.queue(&r), 0);
	p.run(2);

	void *r = nullptr;
	bool cancelled = true;
	ck_assert(loop.wait(500, r, cancelled));
	ck_assert(!cancelled);
	ck_assert(r == &reqs[0]);
	// Held: not requeued until the last copy goes.
	unsigned before = p.queues;
	bool synced = false;
	auto keep = std::make_shared<int>(7);
	std::weak_ptr<int> wk = keep;
	std::shared_ptr<void> h = loop.hold(r, [&] { synced = true; }, keep);
	keep.reset();
	std::shared_ptr<void> h2 = h;
	h.reset();
	ck_assert_uint_eq(loop.held(), 1);
	ck_assert_uint_eq(p.queues, before);
	ck_assert(!wk.expired()); // the mappings stay while a frame is held
	h2.reset();
	ck_assert(synced);
	ck_assert_uint_eq(p.queues, before + 1);
	ck_assert_uint_eq(loop.held(), 0);
	ck_assert(wk.expired());

	// A cancelled request arrives flagged; requeueing it keeps the loop going.
	// (Requests completed before cancel_next was set come first.)
	p.cancel_next = 1;
	int tries = 0;
	do {
		ck_assert(loop.wait(500, r, cancelled));
		if (!cancelled)
			loop.requeue(r);
	} while (!cancelled && ++tries < 10);
	ck_assert(cancelled);
	ck_assert_int_eq(loop.requeue(r), 0);
	for (int i = 0; i < 10; i++) { // the stream keeps flowing
		ck_assert(loop.wait(500, r, cancelled));
		ck_assert(!cancelled);
		loop.requeue(r);
	}
	// A failed requeue is counted as lost.
	p.fail_queue = 1;
	ck_assert(loop.wait(500, r, cancelled));
	ck_assert_int_lt(loop.requeue(r), 0);
	ck_assert_uint_eq(loop.lost(), 1);
	// Hold a frame across stop(): stop wakes waiters, the late release does not requeue.
	ck_assert(loop.wait(500, r, cancelled));
	std::shared_ptr<void> late = loop.hold(r);
	std::thread waker([&] {
		std::this_thread::sleep_for(std::chrono::milliseconds(30));
		loop.stop();
	});
	// Drain until the stop arrives: Error::Device, well before the timeout.
	auto t0 = std::chrono::steady_clock::now();
	Status s;
	do {
		s = loop.wait(2000, r, cancelled);
	} while (s.is_ok());
	waker.join();
	ck_assert_int_eq(int(s.code()), int(Error::Device));
	ck_assert_int_lt(ms_since(t0), 1000);
	unsigned q = p.queues;
	late.reset();
	ck_assert_uint_eq(p.queues, q);
	// A completion after stop is ignored.
	loop.complete(&reqs[0], false);
	loop.start();
	s = loop.wait(20, r, cancelled);
	ck_assert_int_eq(int(s.code()), int(Error::Timeout));
}
END_TEST

START_TEST(request_timeout)
{
	RequestLoop loop([](void *) { return 0; });
	loop.start();
	void *r;
	bool c;
	auto t0 = std::chrono::steady_clock::now();
	Status s = loop.wait(60, r, c);
	long ms = ms_since(t0);
	ck_assert_int_eq(int(s.code()), int(Error::Timeout));
	ck_assert_int_ge(ms, 55);
	ck_assert_int_lt(ms, 300);
	// A hold that outlives the loop is still safe to drop.
	std::shared_ptr<void> h;
	{
		RequestLoop l2([](void *) { return 0; });
		l2.start();
		int x;
		h = l2.hold(&x);
	}
	h.reset();
}
END_TEST

START_TEST(buffer_mapping)
{
	int fd = memfd_create("fringe-test", MFD_CLOEXEC);
	ck_assert_int_ge(fd, 0);
	ck_assert_int_eq(ftruncate(fd, 8192), 0);
	const char msg[] = "plane-one";
	ck_assert_int_eq(pwrite(fd, msg, sizeof msg, 4096), ssize_t(sizeof msg));
	int fd2 = memfd_create("fringe-test2", MFD_CLOEXEC);
	ck_assert_int_eq(ftruncate(fd2, 100), 0);
	{
		MappedBuffer mb;
		// Two planes on one fd share one mapping; a third fd gets its own.
		ck_assert(mb.map({{fd, 0, 4096}, {fd, 4096, 4096}, {fd2, 0, 100}}));
		ck_assert_uint_eq(mb.planes(), 3);
		ck_assert_uint_eq(mb.mappings(), 2);
		ck_assert(std::memcmp(mb.plane(1), msg, sizeof msg) == 0);
		ck_assert(mb.plane(1) == mb.plane(0) + 4096);
		ck_assert(mb.sync(true)); // memfd is no dma-buf: accepted, nothing to sync
		ck_assert(mb.sync(false));
		// A plane beyond the end of its buffer is refused.
		Status s = mb.map({{fd2, 50, 100}});
		ck_assert_int_eq(int(s.code()), int(Error::Device));
		ck_assert_uint_eq(mb.mappings(), 0);
		s = mb.map({{-1, 0, 10}});
		ck_assert(!s.is_ok());
	}
	close(fd);
	close(fd2);
}
END_TEST

START_TEST(drm_connector_selection)
{
	std::vector<DrmConnectorDesc> c(3);
	c[0] = {40, "DSI-1", true, false, {{800, 480, 60, true}}};
	c[1] = {41, "HDMI-A-1", false, true, {}};
	c[2] = {42, "HDMI-A-2", true, true, {{1920, 1080, 60, true}, {912, 1140, 60, false}}};
	size_t i = 99;
	ck_assert(select_connector(c, "", i));
	ck_assert_uint_eq(i, 2); // connected HDMI first
	ck_assert(select_connector(c, "DSI-1", i));
	ck_assert_uint_eq(i, 0);
	Status s = select_connector(c, "HDMI-A-1", i);
	ck_assert_int_eq(int(s.code()), int(Error::NotFound));
	ck_assert(s.message().find("no display connected") != std::string::npos);
	s = select_connector(c, "HDMI-A-9", i);
	ck_assert(s.message().find("HDMI-A-2 (connected)") != std::string::npos);
	c[2].connected = false;
	ck_assert(select_connector(c, "", i));
	ck_assert_uint_eq(i, 0); // no HDMI: any connected one
	c[0].connected = false;
	s = select_connector(c, "", i);
	ck_assert_int_eq(int(s.code()), int(Error::NotFound));
	ck_assert(select_connector({}, "", i).code() == Error::NotFound);
}
END_TEST

START_TEST(drm_mode_fallback)
{
	std::vector<DrmMode> m = {{1280, 720, 60, false}, {1920, 1080, 60, true}, {912, 1140, 60, false},
				  {912, 1140, 120, false}};
	size_t i;
	std::string note;
	ck_assert(select_mode(m, 0, 0, 0, i, note));
	ck_assert_uint_eq(i, 1);
	ck_assert(note.empty());
	ck_assert(select_mode(m, 912, 1140, 60, i, note));
	ck_assert_uint_eq(i, 2);
	ck_assert(select_mode(m, 912, 1140, 0, i, note));
	ck_assert_uint_eq(i, 3); // any refresh: the highest
	ck_assert(select_mode(m, 912, 1140, 50, i, note));
	ck_assert_uint_eq(i, 3);
	ck_assert(!note.empty());
	ck_assert(select_mode(m, 640, 480, 60, i, note));
	ck_assert_uint_eq(i, 1); // not offered: the preferred mode, said so
	ck_assert(note.find("preferred") != std::string::npos);
	std::vector<DrmMode> np = {{1024, 768, 60, false}, {800, 600, 60, false}};
	ck_assert(select_mode(np, 640, 480, 60, i, note));
	ck_assert_uint_eq(i, 0); // no preferred: the first
	ck_assert(select_mode({}, 0, 0, 0, i, note).code() == Error::NotFound);
}
END_TEST

START_TEST(drm_blit)
{
	RgbImage img;
	img.width = 2;
	img.height = 1;
	img.rgb = {10, 20, 30, 40, 50, 60};
	std::vector<uint8_t> buf(4 * 4 * 3 + 4 * 3, 0xEE); // 4x3 with a 16-byte pitch + slack
	const uint32_t pitch = 16;
	ck_assert(blit_xrgb8888(img, buf.data(), 4, 3, pitch));
	auto px = [&](int x, int y) {
		uint32_t v;
		std::memcpy(&v, buf.data() + y * pitch + x * 4, 4);
		return v;
	};
	ck_assert_uint_eq(px(1, 1), 0x000A141Eu); // centred at x = 1, y = 1
	ck_assert_uint_eq(px(2, 1), 0x0028323Cu);
	ck_assert_uint_eq(px(0, 1), 0u);
	ck_assert_uint_eq(px(3, 1), 0u);
	ck_assert_uint_eq(px(1, 0), 0u);
	ck_assert_uint_eq(px(1, 2), 0u);
	img.width = 5;
	img.rgb.resize(15);
	ck_assert(blit_xrgb8888(img, buf.data(), 4, 3, pitch).code() == Error::BadInput);
}
END_TEST

namespace {

// A scripted GPIO line: events become ready at given times.
class FakeLines : public GpioLines {
public:
	struct Ev {
		int64_t at_ns;
		bool rising;
	};
	std::deque<Ev> evs;
	TriggerConfig got;
	std::string consumer;
	std::vector<int> strobe;
	bool fail_open = false, fail_wait = false;

	Status open(const TriggerConfig &cfg, const std::string &c) override
	{
		if (fail_open)
			return {Error::Permission, "trigger: no permission on GPIO chip"};
		got = cfg;
		consumer = c;
		return Status::ok();
	}
	int wait(int64_t timeout_ns) override
	{
		if (fail_wait) {
			errno = EIO;
			return -1;
		}
		int64_t now = monotonic_ns();
		if (!evs.empty() && evs.front().at_ns <= now + timeout_ns) {
			if (evs.front().at_ns > now)
				std::this_thread::sleep_for(std::chrono::nanoseconds(evs.front().at_ns - now));
			return 1;
		}
		std::this_thread::sleep_for(std::chrono::nanoseconds(timeout_ns));
		return 0;
	}
	int read(EdgeEvent &e) override
	{
		e.rising = evs.front().rising;
		e.ts_ns = evs.front().at_ns;
		evs.pop_front();
		return 0;
	}
	int set_strobe(bool on) override
	{
		strobe.push_back(on);
		return 0;
	}
	std::string name() const override { return "fake gpio"; }
};

} // namespace

START_TEST(gpio_waits)
{
	auto fl = std::make_unique<FakeLines>();
	FakeLines *f = fl.get();
	GpiodTrigger t(std::move(fl));
	TriggerConfig cfg;
	cfg.chip = "gpiochip0";
	cfg.input_line = 17;
	cfg.strobe_line = 27;
	ck_assert(t.open(cfg));
	ck_assert_str_eq(f->consumer.c_str(), "fringe");
	ck_assert_int_eq(f->got.input_line, 17);

	// Old edges are flushed.
	const int64_t now = monotonic_ns();
	f->evs = {{now - 3000000, true}, {now - 2000000, false}, {now - 1000000, true}};
	ck_assert(t.flush());
	ck_assert_uint_eq(t.flushed(), 3);
	ck_assert(f->evs.empty());

	// A rising edge 20 ms from now, after a falling one that must be skipped.
	const int64_t t1 = monotonic_ns();
	f->evs = {{t1 + 5000000, false}, {t1 + 20000000, true}};
	int64_t ts = 0;
	ck_assert(t.wait_edge(200, ts));
	ck_assert(ts == t1 + 20000000);

	// No edge: Timeout within the timeout.
	auto t0 = std::chrono::steady_clock::now();
	Status s = t.wait_edge(50, ts);
	long ms = ms_since(t0);
	ck_assert_int_eq(int(s.code()), int(Error::Timeout));
	ck_assert(s.message().find("line 17") != std::string::npos);
	ck_assert_int_ge(ms, 45);
	ck_assert_int_lt(ms, 250);
	// An edge after the timeout is not waited for.
	f->evs = {{monotonic_ns() + 500000000, true}};
	t0 = std::chrono::steady_clock::now();
	ck_assert(t.wait_edge(30, ts).code() == Error::Timeout);
	ck_assert_int_lt(ms_since(t0), 200);
	f->evs.clear();

	// Strobe: high then low.
	ck_assert(t.strobe(100));
	ck_assert(f->strobe == std::vector<int>({1, 0}));

	// Errors.
	f->fail_wait = true;
	ck_assert(t.wait_edge(10, ts).code() == Error::Device);
	auto fl2 = std::make_unique<FakeLines>();
	fl2->fail_open = true;
	GpiodTrigger t2(std::move(fl2));
	ck_assert(t2.open(cfg).code() == Error::Permission);
	ck_assert(t2.wait_edge(10, ts).code() == Error::Device);
	GpiodTrigger t3(std::make_unique<FakeLines>());
	cfg.strobe_line = 17;
	ck_assert(t3.open(cfg).code() == Error::Usage);
	cfg.chip.clear();
	ck_assert(t3.open(cfg).code() == Error::Usage);
}
END_TEST

START_TEST(file_devices)
{
	char dir[] = "/tmp/fringe-devtest-XXXXXX";
	ck_assert(mkdtemp(dir) != nullptr);
	std::string d = dir;
	cv::Mat a(6, 8, CV_8UC3, cv::Scalar(10, 20, 30)), b(6, 8, CV_8UC3, cv::Scalar(40, 50, 60));
	ck_assert(cv::imwrite(d + "/f1.png", a));
	ck_assert(cv::imwrite(d + "/f0.png", b));
	std::FILE *junk = std::fopen((d + "/notes.txt").c_str(), "w");
	std::fclose(junk);

	FileCamera cam({d});
	CameraConfig cc;
	ck_assert(cam.start(cc));
	ck_assert_uint_eq(cam.files().size(), 2);
	ck_assert_uint_eq(cam.width(), 8);
	Frame f;
	int64_t t0 = monotonic_ns();
	ck_assert(cam.capture(f, 10));
	ck_assert_uint_eq(f.data[0], 40); // f0 first (name order), BGR
	ck_assert(f.timestamp_ns >= t0);
	ck_assert(cam.capture(f, 10));
	ck_assert_uint_eq(f.data[2], 30);
	ck_assert_uint_eq(f.sequence, 1);
	ck_assert(cam.capture(f, 10).code() == Error::NotFound);
	cc.format = PixelFormat::RGB888;
	FileCamera loop({d + "/f1.png"}, true);
	ck_assert(loop.start(cc));
	for (int i = 0; i < 3; i++) {
		ck_assert(loop.capture(f, 10));
		ck_assert_uint_eq(f.data[0], 30);
	}
	cc.width = 99;
	cc.height = 99;
	ck_assert(loop.start(cc).code() == Error::BadInput);
	FileCamera none({d + "/missing"});
	ck_assert(none.start(CameraConfig{}).code() == Error::NotFound);

	ImageDisplay disp(d + "/shown.png", 16, 16);
	RgbImage img;
	img.width = 4;
	img.height = 2;
	img.rgb.assign(4 * 2 * 3, 0);
	img.rgb[0] = 255; // R of pixel 0
	int64_t shown = 0;
	ck_assert(disp.show(img, 100, shown));
	ck_assert(shown > 0);
	cv::Mat back = cv::imread(d + "/shown.png");
	ck_assert_int_eq(back.cols, 4);
	ck_assert_int_eq(back.at<cv::Vec3b>(0, 0)[2], 255);
	img.width = 32;
	img.rgb.assign(32 * 2 * 3, 0);
	ck_assert(disp.show(img, 100, shown).code() == Error::BadInput);

	for (const char *n : {"/f0.png", "/f1.png", "/notes.txt", "/shown.png"})
		std::remove((d + n).c_str());
	rmdir(dir);
}
END_TEST

START_TEST(board_config)
{
	rpi::BoardConfig c;
	Status s = rpi::load_config("../platform/rpi/fringe-rpi.conf", c);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_str_eq(c.camera.id.c_str(), "0");
	ck_assert_uint_eq(c.camera.width, 1456);
	ck_assert_int_eq(c.camera.exposure_us, 16000);
	ck_assert_str_eq(c.display.connector.c_str(), "HDMI-A-1");
	ck_assert(c.display.card.empty());
	ck_assert_uint_eq(c.display.height, 1140);
	ck_assert_uint_eq(c.usb_vid, 0x0451);
	ck_assert_uint_eq(c.usb_pid, 0x6401);
	ck_assert_int_eq(c.projector_setup.trigger_delay_code, 0xBB);
	ck_assert_int_eq(c.trigger_config.input_line, 17);
	ck_assert(c.trigger);

	s = rpi::parse_config("camera.widht = 4\n", "x.conf", c);
	ck_assert_int_eq(int(s.code()), int(Error::Usage));
	ck_assert(s.message().find("x.conf:1") != std::string::npos);
	s = rpi::parse_config("# ok\n\ncamera.width = -3\n", "x.conf", c);
	ck_assert(s.message().find("x.conf:3") != std::string::npos);
	ck_assert(rpi::parse_config("gpio.edge = sideways\n", "x", c).code() == Error::Usage);
	ck_assert(rpi::parse_config("projector.led_current = 1,2\n", "x", c).code() == Error::Usage);
	ck_assert(rpi::parse_config("no equals sign\n", "x", c).code() == Error::Usage);
	ck_assert(rpi::parse_config("projector.led_current = 1, 2, 3\ngpio.trigger_line = -1\n", "x", c));
	ck_assert_uint_eq(c.projector_setup.led_current[2], 3);
	ck_assert(!c.trigger); // no line: sync on the display alone
	ck_assert(rpi::load_config("/nonexistent/rpi.conf", c).code() == Error::NotFound);
}
END_TEST

START_TEST(no_hardware_fails_cleanly)
{
	// This test is about a machine without scanner hardware (CI); on a board
	// with devices attached it checks only that nothing hangs.
	auto t0 = std::chrono::steady_clock::now();
	DeviceList l = enumerate_devices();
	const bool bare = l.cameras.empty() && l.displays.empty() && l.projectors.empty();

	Head h;
	Status s = rpi::make_head("../platform/rpi/fringe-rpi.conf", h);
	if (bare) {
		ck_assert(!s.is_ok());
		ck_assert(s.code() == Error::NotFound || s.code() == Error::Permission);
		ck_assert(s.message().find("display") != std::string::npos);
		ck_assert(!h.display);

		LibcameraCamera cam;
		s = cam.start(CameraConfig{});
		ck_assert(s.code() == Error::NotFound || s.code() == Error::Permission);
		Frame f;
		ck_assert(cam.capture(f, 10).code() == Error::Device);

		DrmDisplay d;
		s = d.open(DrmConfig{});
		ck_assert(s.code() == Error::NotFound || s.code() == Error::Permission);
		int64_t ts;
		ck_assert(d.show(RgbImage{}, 10, ts).code() == Error::Device);

		Dlpc350 p;
		ck_assert(!p.open().is_ok());
	}
	GpiodTrigger g;
	TriggerConfig tc;
	tc.chip = "no-such-chip";
	tc.input_line = 1;
	s = g.open(tc);
	ck_assert(s.code() == Error::NotFound || s.code() == Error::Permission);
	ck_assert(!gpiod_version().empty());
	ck_assert_int_lt(ms_since(t0), 5000);
}
END_TEST

int main(void)
{
	Suite *su = suite_create("devices");
	TCase *tc = tcase_create("seams");
	tcase_set_timeout(tc, 20);
	tcase_add_test(tc, request_life_cycle);
	tcase_add_test(tc, request_timeout);
	tcase_add_test(tc, buffer_mapping);
	tcase_add_test(tc, drm_connector_selection);
	tcase_add_test(tc, drm_mode_fallback);
	tcase_add_test(tc, drm_blit);
	tcase_add_test(tc, gpio_waits);
	tcase_add_test(tc, file_devices);
	tcase_add_test(tc, board_config);
	tcase_add_test(tc, no_hardware_fails_cleanly);
	suite_add_tcase(su, tc);
	SRunner *sr = srunner_create(su);
	srunner_run_all(sr, CK_NORMAL);
	int nf = srunner_ntests_failed(sr);
	srunner_free(sr);
	return nf ? 1 : 0;
}
