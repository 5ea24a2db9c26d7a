#include "platform/sim/board.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <time.h>
#include <vector>

namespace fringe::sim {

namespace {

int64_t now_ns()
{
	timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleep_until_ns(int64_t t)
{
	timespec ts;
	ts.tv_sec = t / 1000000000;
	ts.tv_nsec = t % 1000000000;
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
	}
}

// Fault streams: one key per kind of decision.
enum Stream : uint64_t {
	S_DROP = 1, S_LATE, S_DUP, S_STALE, S_SAT, S_TRIG_MISS, S_TRIG_JITTER, S_TRIG_DOUBLE, S_USB
};

} // namespace

// The shared state of one simulated head.
class World {
public:
	World(const Scene &sc, const SimOptions &opt) : scene(sc), opt_(opt), epoch_ns(now_ns())
	{
		faults = opt.faults ? *opt.faults : sc.faults;
		if (opt.threads)
			scene.render.threads = opt.threads;
		black.width = sc.projector.width;
		black.height = sc.projector.height;
		black.rgb.assign(static_cast<size_t>(black.width) * black.height * 3, 0);
	}

	bool chance(Stream s, uint64_t n, double rate) const
	{
		return rate > 0 && uniform01(mix64(opt_.seed * 0x100 + s), n) < rate;
	}
	double gauss(Stream s, uint64_t n) const { return normal01(mix64(opt_.seed * 0x100 + s), n); }
	uint64_t seed() const { return opt_.seed; }
	const SimOptions &options() const { return opt_; }

	struct Shown {
		std::shared_ptr<const RgbImage> img;
		int64_t on_ns = 0;
		uint64_t gen = 0;
	};

	void push_pattern(std::shared_ptr<const RgbImage> img, int64_t on_ns)
	{
		uint64_t n;
		bool armed;
		{
			std::lock_guard<std::mutex> l(mu);
			Shown s{std::move(img), on_ns, ++gen_};
			history.push_back(s);
			if (history.size() > 8)
				history.pop_front();
			n = shows_++;
			armed = trigger_open;
		}
		// The projector's trigger edge for this pattern.
		if (!armed)
			return;
		if (chance(S_TRIG_MISS, n, faults.trigger_miss_rate))
			return;
		int64_t ts = on_ns;
		if (faults.trigger_jitter_us > 0)
			ts += static_cast<int64_t>(std::llround(faults.trigger_jitter_us * 1000 * gauss(S_TRIG_JITTER, n)));
		std::lock_guard<std::mutex> l(mu);
		edges.push_back(ts);
		if (chance(S_TRIG_DOUBLE, n, faults.trigger_double_rate))
			edges.push_back(ts + static_cast<int64_t>(faults.trigger_double_us * 1000));
		std::sort(edges.begin(), edges.end());
		cv_edges.notify_all();
	}

	// The pattern on at time t (black before any, or in standby), and its generation (0 = black).
	Shown pattern_at(int64_t t, bool before_last = false)
	{
		std::lock_guard<std::mutex> l(mu);
		Shown out{nullptr, 0, 0};
		if (standby)
			return out;
		size_t end = history.size();
		if (before_last && end > 0)
			end--;
		for (size_t i = 0; i < end; i++)
			if (history[i].on_ns <= t)
				out = history[i];
		return out;
	}
	Shown last_shown()
	{
		std::lock_guard<std::mutex> l(mu);
		return history.empty() ? Shown{nullptr, 0, 0} : history.back();
	}

	// Noise-free radiance for a pattern, cached by generation (two entries).
	Status radiance(const Shown &s, cv::Mat &out)
	{
		{
			std::lock_guard<std::mutex> l(mu);
			auto it = cache_.find(s.gen);
			if (it != cache_.end()) {
				out = it->second;
				return Status::ok();
			}
		}
		cv::Mat r;
		Status st = render_radiance(scene, s.img ? *s.img : black, r, nullptr);
		if (!st)
			return st;
		std::lock_guard<std::mutex> l(mu);
		// Keep black (generation 0) and the newest patterns.
		while (cache_.size() >= 3) {
			auto victim = cache_.begin();
			if (victim->first == 0)
				victim++;
			cache_.erase(victim);
		}
		cache_[s.gen] = r;
		out = r;
		return Status::ok();
	}

	Scene scene;
	FaultConfig faults;
	SimOptions opt_;
	int64_t epoch_ns;
	RgbImage black;
	std::mutex mu;
	std::condition_variable cv_edges;
	std::deque<Shown> history;
	std::deque<int64_t> edges;
	std::atomic<int> latency_frames{0}; // display frames from page flip to light: 1 once the projector is in pattern mode
	bool trigger_open = false;
	bool standby = false;

private:
	uint64_t gen_ = 0, shows_ = 0;
	std::map<uint64_t, cv::Mat> cache_;
};

namespace {

class SimDisplay : public PatternDisplay {
public:
	explicit SimDisplay(std::shared_ptr<World> w) : w_(std::move(w)) {}
	Status show(const RgbImage &img, int timeout_ms, int64_t &shown_ns) override
	{
		const Projector &p = w_->scene.projector;
		if (img.width != p.width || img.height != p.height ||
		    img.rgb.size() != static_cast<size_t>(img.width) * img.height * 3)
			return {Error::BadInput, "sim display: pattern " + std::to_string(img.width) + "x" +
							 std::to_string(img.height) + " does not fit the " +
							 std::to_string(p.width) + "x" + std::to_string(p.height) +
							 " projector"};
		auto copy = std::make_shared<const RgbImage>(img);
		int64_t t = now_ns();
		int64_t period = std::max<int64_t>(1, static_cast<int64_t>(w_->options().display_period_ms * 1e6));
		int64_t k = (t - w_->epoch_ns) / period + 1;
		int64_t vblank = w_->epoch_ns + k * period;
		if (vblank - t > static_cast<int64_t>(timeout_ms) * 1000000)
			return {Error::Timeout, "sim display: no page flip within " + std::to_string(timeout_ms) + " ms"};
		sleep_until_ns(vblank);
		// In pattern mode the DLPC350 shows a frame one frame after it
		// arrives (docs/hardware.md §1.5): the flip completes at vblank,
		// the light (and the trigger edge) comes one display period later.
		int64_t on = vblank + w_->latency_frames * period;
		w_->push_pattern(std::move(copy), on);
		shown_ns = vblank;
		return Status::ok();
	}
	uint32_t width() const override { return w_->scene.projector.width; }
	uint32_t height() const override { return w_->scene.projector.height; }
	std::string name() const override { return "sim-display"; }

private:
	std::shared_ptr<World> w_;
};

struct Held {
	cv::Mat img;
};

class SimCamera : public Camera {
public:
	explicit SimCamera(std::shared_ptr<World> w) : w_(std::move(w)) {}
	Status start(const CameraConfig &cfg) override
	{
		const Radiometry &r = w_->scene.radiometry;
		exposure_us_ = cfg.exposure_us > 0 ? static_cast<double>(cfg.exposure_us) : r.exposure_us;
		gain_ = cfg.analogue_gain > 0 ? cfg.analogue_gain : 1.0;
		double period_us = cfg.frame_duration_us > 0 ? static_cast<double>(cfg.frame_duration_us)
							      : w_->options().frame_period_ms * 1000;
		if (exposure_us_ > period_us)
			return {Error::Usage, "sim camera: exposure " + std::to_string(static_cast<long>(exposure_us_)) +
						      " us is longer than the frame period " +
						      std::to_string(static_cast<long>(period_us)) + " us"};
		period_ns_ = static_cast<int64_t>(period_us * 1000);
		format_ = cfg.format;
		t0_ = now_ns();
		last_k_ = -1;
		last_ts_ = 0;
		started_ = true;
		return Status::ok();
	}

	Status capture(Frame &out, int timeout_ms) override
	{
		if (!started_)
			return {Error::Device, "sim camera: capture before start"};
		const FaultConfig &f = w_->faults;
		int64_t deadline = now_ns() + static_cast<int64_t>(timeout_ms) * 1000000;
		int64_t exp_ns = static_cast<int64_t>(exposure_us_ * 1000);
		int64_t readout = static_cast<int64_t>(w_->options().readout_ms * 1e6);
		for (;;) {
			uint64_t a = attempt_++;
			int64_t t = now_ns();
			int64_t k = std::max<int64_t>(last_k_ + 1, (t - t0_ + period_ns_ - 1) / period_ns_);
			int64_t start = t0_ + k * period_ns_;
			int64_t deliver = start + exp_ns + readout;
			bool late = w_->chance(S_LATE, a, f.late_rate);
			if (late)
				deliver += static_cast<int64_t>(f.late_ms * 1e6);
			if (deliver > deadline) {
				sleep_until_ns(deadline);
				last_k_ = k;
				return {Error::Timeout, "sim camera: no frame within " + std::to_string(timeout_ms) +
								" ms" + (late ? " (late frame, injected)" : "")};
			}
			sleep_until_ns(deliver);
			last_k_ = k;
			if (w_->chance(S_DROP, a, f.drop_rate))
				continue; // lost: its sequence number is skipped
			if (last_.img.data && w_->chance(S_DUP, a, f.duplicate_rate)) {
				fill(out, last_);
				return Status::ok();
			}
			// Which pattern: the one on at mid-exposure, or (stale) the one before the last show.
			int64_t ts = start;
			World::Shown shown = w_->pattern_at(start + exp_ns / 2);
			World::Shown last = w_->last_shown();
			if (last.gen > 0 && w_->chance(S_STALE, a, f.stale_rate)) {
				int64_t stale_ts = last.on_ns - exp_ns / 2 - 1000;
				if (stale_ts > last_ts_) {
					ts = stale_ts;
					shown = w_->pattern_at(stale_ts + exp_ns / 2, true);
				}
			}
			cv::Mat rad;
			Status s = w_->radiance(shown, rad);
			if (!s)
				return s.context("sim camera");
			double g = exposure_us_ / w_->scene.radiometry.exposure_us * gain_ *
				   (1.0 + f.exposure_drift * static_cast<double>(delivered_));
			if (w_->chance(S_SAT, a, f.saturate_rate))
				g *= f.saturate_gain;
			auto held = std::make_shared<Held>();
			s = expose(w_->scene, rad, std::max(0.0, g), w_->seed(), a, held->img);
			if (!s)
				return s.context("sim camera");
			if (format_ == PixelFormat::RGB888)
				swap_rb(held->img);
			last_.img = held->img;
			last_.seq = static_cast<uint64_t>(k);
			last_.ts = ts;
			last_.hold = held;
			last_ts_ = ts;
			delivered_++;
			fill(out, last_);
			return Status::ok();
		}
	}

	void stop() override { started_ = false; }
	uint32_t width() const override { return w_->scene.camera.width; }
	uint32_t height() const override { return w_->scene.camera.height; }
	std::string name() const override { return "sim-camera (" + w_->scene.name + ")"; }

private:
	struct Last {
		cv::Mat img;
		uint64_t seq = 0;
		int64_t ts = 0;
		std::shared_ptr<Held> hold;
	};
	static void swap_rb(cv::Mat &m)
	{
		for (int y = 0; y < m.rows; y++) {
			uint8_t *p = m.ptr<uint8_t>(y);
			for (int x = 0; x < m.cols; x++)
				std::swap(p[3 * x], p[3 * x + 2]);
		}
	}
	void fill(Frame &out, const Last &l) const
	{
		out.data = l.img.data;
		out.width = static_cast<uint32_t>(l.img.cols);
		out.height = static_cast<uint32_t>(l.img.rows);
		out.stride = static_cast<uint32_t>(l.img.step[0]);
		out.format = format_;
		out.sequence = l.seq;
		out.timestamp_ns = l.ts;
		out.exposure_us = static_cast<int64_t>(exposure_us_);
		out.hold = l.hold;
	}

	std::shared_ptr<World> w_;
	bool started_ = false;
	double exposure_us_ = 10000, gain_ = 1;
	int64_t period_ns_ = 33333333, t0_ = 0, last_k_ = -1, last_ts_ = 0;
	PixelFormat format_ = PixelFormat::BGR888;
	uint64_t attempt_ = 0, delivered_ = 0;
	Last last_;
};

class SimTrigger : public Trigger {
public:
	explicit SimTrigger(std::shared_ptr<World> w) : w_(std::move(w)) {}
	~SimTrigger() override
	{
		std::lock_guard<std::mutex> l(w_->mu);
		w_->trigger_open = false;
	}
	Status open(const TriggerConfig &cfg) override
	{
		cfg_ = cfg;
		std::lock_guard<std::mutex> l(w_->mu);
		w_->trigger_open = true;
		w_->edges.clear();
		return Status::ok();
	}
	Status flush() override
	{
		if (!opened())
			return {Error::Device, "sim trigger: not open"};
		int64_t t = now_ns();
		std::lock_guard<std::mutex> l(w_->mu);
		while (!w_->edges.empty() && w_->edges.front() <= t)
			w_->edges.pop_front();
		return Status::ok();
	}
	Status wait_edge(int timeout_ms, int64_t &ts_ns) override
	{
		if (!opened())
			return {Error::Device, "sim trigger: not open"};
		int64_t deadline = now_ns() + static_cast<int64_t>(timeout_ms) * 1000000;
		std::unique_lock<std::mutex> l(w_->mu);
		for (;;) {
			int64_t t = now_ns();
			if (!w_->edges.empty() && w_->edges.front() <= t) {
				ts_ns = w_->edges.front();
				w_->edges.pop_front();
				return Status::ok();
			}
			if (t >= deadline)
				return {Error::Timeout, "sim trigger: no edge within " + std::to_string(timeout_ms) + " ms"};
			int64_t until = deadline;
			if (!w_->edges.empty())
				until = std::min(until, w_->edges.front());
			// The condition variable's clock is steady_clock, which is CLOCK_MONOTONIC on Linux.
			w_->cv_edges.wait_for(l, std::chrono::nanoseconds(std::max<int64_t>(until - t, 1000)));
		}
	}
	Status strobe(int pulse_us) override
	{
		if (!opened())
			return {Error::Device, "sim trigger: not open"};
		if (pulse_us <= 0)
			return {Error::Usage, "sim trigger: strobe pulse must be positive"};
		return Status::ok();
	}
	std::string name() const override { return "sim-trigger"; }

private:
	bool opened()
	{
		std::lock_guard<std::mutex> l(w_->mu);
		return w_->trigger_open;
	}
	std::shared_ptr<World> w_;
	TriggerConfig cfg_;
};

class SimProjector : public ProjectorControl {
public:
	explicit SimProjector(std::shared_ptr<World> w) : w_(std::move(w)) {}
	Status open() override
	{
		if (w_->faults.usb_open_fails)
			return {Error::Device, "sim projector: cannot open the USB device (injected fault)"};
		Status s = usb("open");
		if (s)
			open_ = true;
		return s;
	}
	Status info(ProjectorInfo &out) override
	{
		Status s = ready("info");
		if (!s)
			return s;
		out.name = "sim DLPC350";
		out.firmware = "sim-1";
		out.hw_status = 0x01;   // init done, no errors
		out.sys_status = 0x01;  // internal memory test passed
		out.main_status = w_->standby ? 0x00 : 0x02; // bit 1: sequencer running
		return Status::ok();
	}
	Status configure(const ProjectorSetup &setup) override
	{
		Status s = ready("configure");
		if (!s)
			return s;
		if (setup.frame_period_us == 0)
			return {Error::Usage, "sim projector: frame period must be positive"};
		setup_ = setup;
		w_->latency_frames = setup.pattern_mode ? 1 : 0;
		return Status::ok();
	}
	Status standby(bool on) override
	{
		Status s = ready("standby");
		if (!s)
			return s;
		std::lock_guard<std::mutex> l(w_->mu);
		w_->standby = on;
		return Status::ok();
	}
	std::string name() const override { return "sim-projector"; }

private:
	Status ready(const char *what)
	{
		if (!open_)
			return {Error::Device, std::string("sim projector: ") + what + " before open"};
		return usb(what);
	}
	Status usb(const char *what)
	{
		if (w_->chance(S_USB, calls_++, w_->faults.usb_error_rate))
			return {Error::Device, std::string("sim projector: ") + what + ": USB transfer failed (injected fault)"};
		return Status::ok();
	}
	std::shared_ptr<World> w_;
	bool open_ = false;
	uint64_t calls_ = 0;
	ProjectorSetup setup_;
};

} // namespace

Status make_head(const Scene &scene, const SimOptions &opt, Head &out)
{
	if (!(opt.frame_period_ms > 0) || !(opt.display_period_ms > 0) || !(opt.readout_ms >= 0))
		return {Error::Usage, "sim: frame and display periods must be positive, readout >= 0"};
	auto w = std::make_shared<World>(scene, opt);
	Head h;
	h.camera = std::make_unique<SimCamera>(w);
	h.display = std::make_unique<SimDisplay>(w);
	h.trigger = std::make_unique<SimTrigger>(w);
	h.projector = std::make_unique<SimProjector>(w);
	h.camera_config.id = "sim";
	h.camera_config.width = scene.camera.width;
	h.camera_config.height = scene.camera.height;
	h.camera_config.format = PixelFormat::BGR888;
	h.camera_config.exposure_us = static_cast<int64_t>(scene.radiometry.exposure_us);
	h.camera_config.analogue_gain = 1.0;
	h.trigger_config.chip = "sim";
	h.trigger_config.input_line = 0;
	h.settle_frames = 0;
	h.camera_model = scene.camera;
	out = std::move(h);
	return Status::ok();
}

Status make_head(const std::string &scene_path, const SimOptions &opt, Head &out)
{
	Scene sc;
	Status s = load_scene(scene_path, sc);
	if (!s)
		return s;
	return make_head(sc, opt, out);
}

} // namespace fringe::sim
