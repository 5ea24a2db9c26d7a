// fringe bench: the product's per-frame work (decode on row bands, then
// heights and points) on simulated frames, timed as ratios measured in the
// same run. `make bench` also runs the core-only benchmark
// (tests/bench/bench_decode.c), which times libfringe without the host.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "calib/calibration.hpp"
#include "io/image_file.hpp"
#include "platform/sim/render.hpp"
#include "platform/sim/scene.hpp"
#include "result_common.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"(usage: fringe bench --calib FILE [--scene FILE] [--sizes WxH,...] [--repeat N] [--json]

Renders one frame of the scene on the simulated head with the calibration's
pattern, scales it to each size (fringes included) and times, per size, the
decode (libfringe on row bands) on one thread and on every core, and the
heights and points (calibration applied, at the calibration's size only).
Reports ns per pixel, frames per second, and ratios measured in the same run
against a memcpy of the frame and one plain RGB->HSV pass, and the decode's
time over the same decode without the 2-D order check (medians of the
repeats; the machine's load moves absolute times, the ratios much less).

options:
  --calib FILE      calibration file (its pattern and decode settings are used)
  --scene FILE      scene to render (default platform/sim/scenes/cuboid_beam.yaml)
  --sizes LIST      frame sizes (default 1024x768,1280x960,1920x1080,4056x3040)
  --repeat N        timed repeats per measurement (default 5)

example:
  fringe bench --calib out/demo/calib.yaml --json
)";

using clk = std::chrono::steady_clock;

double median_seconds(int repeat, const std::function<void()> &f)
{
	std::vector<double> t;
	f(); // warm caches and pages
	for (int i = 0; i < repeat; i++) {
		auto t0 = clk::now();
		f();
		t.push_back(std::chrono::duration<double>(clk::now() - t0).count());
	}
	std::sort(t.begin(), t.end());
	return t[t.size() / 2];
}

Status run(const Args &a)
{
	Status s = a.only({"calib", "scene", "sizes", "repeat", "threads"});
	if (!s)
		return s;
	long repeat;
	if (!(s = a.integer("repeat", 5, 1, 1000, repeat)))
		return s;
	std::vector<cv::Size> sizes;
	std::string list = a.str("sizes", "1024x768,1280x960,1920x1080,4056x3040");
	for (size_t p = 0; p <= list.size();) {
		size_t c = std::min(list.find(',', p), list.size());
		int w = 0, h = 0;
		if (std::sscanf(list.substr(p, c - p).c_str(), "%dx%d", &w, &h) != 2 || w < 16 || h < 16 || w > 16384 ||
		    h > 16384)
			return {Error::Usage, "--sizes: '" + list.substr(p, c - p) + "' is not WxH (16..16384)"};
		sizes.emplace_back(w, h);
		p = c + 1;
	}
	Calibrated c;
	if (!(s = load_calibrated(a, 0, 0, c)))
		return s;
	sim::Scene scene;
	if (!(s = sim::load_scene(a.str("scene", "platform/sim/scenes/cuboid_beam.yaml"), scene)))
		return s;
	RgbImage pattern;
	if (!(s = calib::render_pattern(c.cal->pattern, c.cal->profile, pattern)))
		return s;
	cv::Mat base;
	if (!(s = sim::render(scene, pattern, 1, base, nullptr)))
		return s;
	if (uint32_t(base.cols) != c.cal->width || uint32_t(base.rows) != c.cal->height)
		return {Error::Usage, "the scene's camera does not match the calibration's camera size"};

	const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
	Json j;
	j.begin_object().integer("cores", cores).str("simd", fringe_simd_arch()).begin_array("results");
	info(a, "    size     threads  ns/px    fps   x memcpy  x hsv   heights ns/px  2-D check x");
	for (const cv::Size &sz : sizes) {
		cv::Mat frame;
		cv::resize(base, frame, sz, 0, 0, cv::INTER_LINEAR);
		fringe_decode_config dc = calib::decode_config(*c.cal);
		dc.width = uint32_t(sz.width);
		dc.height = uint32_t(sz.height);
		dc.period_q16 = uint32_t(uint64_t(dc.period_q16) * uint64_t(sz.width) / c.cal->width);
		const size_t bytes = frame.total() * frame.elemSize();
		std::vector<uint8_t> copy(bytes);
		double t_copy = median_seconds(int(repeat), [&] { std::memcpy(copy.data(), frame.data, bytes); });
		std::vector<uint16_t> hue(size_t(sz.width));
		std::vector<uint8_t> sat(size_t(sz.width)), val(size_t(sz.width));
		double t_hsv = median_seconds(int(repeat), [&] {
			for (int y = 0; y < frame.rows; y++)
				fringe_rgb_to_hsv_row(frame.ptr<uint8_t>(y), FRINGE_FMT_BGR888, uint32_t(sz.width), hue.data(),
						      sat.data(), val.data());
		});
		for (unsigned threads : {1u, cores}) {
			Decoder dec;
			if (!(s = dec.init(dc, threads)))
				return s;
			ScanResult r;
			double t_dec = median_seconds(int(repeat), [&] { (void)dec.decode(frame, r.decode); });
			// the 2-D order check's share: the same decode without it, in the same run
			dec.check_orders = false;
			double t_no2d = median_seconds(int(repeat), [&] { (void)dec.decode(frame, r.decode); });
			dec.check_orders = true;
			(void)dec.decode(frame, r.decode);
			double t_h = -1;
			if (sz.width == int(c.cal->width) && sz.height == int(c.cal->height))
				t_h = median_seconds(int(repeat), [&] { (void)calib::apply(*c.cal, r); });
			const double px = double(sz.area());
			char line[200];
			std::snprintf(line, sizeof line, "%5dx%-5d %4u   %6.2f %6.1f %8.1f %7.2f   %-13s  %.3f", sz.width,
				      sz.height, threads, t_dec / px * 1e9, 1 / t_dec, t_dec / t_copy, t_dec / t_hsv,
				      t_h < 0 ? "-" : std::to_string(t_h / px * 1e9).substr(0, 5).c_str(), t_dec / t_no2d);
			info(a, line);
			j.begin_object().integer("width", sz.width).integer("height", sz.height).integer("threads", threads);
			j.num("ns_per_pixel", t_dec / px * 1e9).num("fps", 1 / t_dec).num("ratio_memcpy", t_dec / t_copy);
			j.num("ratio_hsv", t_dec / t_hsv).integer("valid_pixels", r.decode.valid);
			j.num("ratio_without_order_check", t_dec / t_no2d);
			if (t_h >= 0)
				j.num("heights_ns_per_pixel", t_h / px * 1e9);
			j.end_object();
			if (cores == 1)
				break;
		}
	}
	j.end_array().end_object();
	if (a.json)
		std::printf("%s\n", j.text().c_str());
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("bench", "time decode and heights on simulated frames (ratios to memcpy and HSV)", kUsage, run);

} // namespace fringe::cli
