// fringe pattern: make the projected pattern image and its description.
#include <cmath>
#include <cstdio>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "core/json.hpp"
#include "io/atomic_file.hpp"
#include "io/image_file.hpp"
#include "io/pattern_file.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"(usage: fringe pattern [options] --out DIR

Writes DIR/pattern.png (the image to project) and DIR/pattern.yaml (its
description: size, period, colours and the De Bruijn sequence; every decode
reads it).

options:
  --width PX --height PX   projector size (default 1024 x 768)
  --period PX              fringe period in projector pixels, real-valued (default 16)
  --k N                    colours, 2..6 (default 3: red, green, blue)
  --n N                    De Bruijn window length, 2..5 (default 4)
  --no-repeat              forbid equal neighbouring colours
  --orientation vertical|horizontal   stripe direction (default vertical)
  --v-lo DN --v-hi DN      value range of the raised cosine (default 0..255)
  --out DIR                output folder (created if missing)

example:
  fringe pattern --period 16 --k 3 --n 4 --out out/pattern
)";

Status run(const Args &a)
{
	Status s = a.only({"width", "height", "period", "k", "n", "no-repeat", "orientation", "v-lo", "v-hi", "out"});
	if (!s)
		return s;
	long w, h, k, n, lo, hi;
	double period;
	if (!(s = a.integer("width", 1024, 8, 16384, w)) || !(s = a.integer("height", 768, 8, 16384, h)) ||
	    !(s = a.integer("k", 3, FRINGE_MIN_K, FRINGE_MAX_K, k)) ||
	    !(s = a.integer("n", 4, FRINGE_MIN_N, FRINGE_MAX_N, n)) || !(s = a.integer("v-lo", 0, 0, 254, lo)) ||
	    !(s = a.integer("v-hi", 255, 1, 255, hi)) || !(s = a.num("period", 16, 4, 4096, period)))
		return s;
	std::string orient = a.str("orientation", "vertical");
	if (orient != "vertical" && orient != "horizontal")
		return {Error::Usage, "--orientation must be vertical or horizontal"};
	if (!a.has("out"))
		return {Error::Usage, "--out DIR is required (see fringe pattern --help)"};
	std::string dir = a.str("out");

	fringe_pattern_config cfg{};
	cfg.width = uint32_t(w);
	cfg.height = uint32_t(h);
	cfg.orientation = orient == "horizontal" ? FRINGE_HORIZONTAL : FRINGE_VERTICAL;
	cfg.period_q16 = uint32_t(std::lround(period * 65536.0));
	cfg.k = uint8_t(k);
	cfg.n = uint8_t(n);
	cfg.no_repeat = a.has("no-repeat");
	cfg.v_lo = uint8_t(lo);
	cfg.v_hi = uint8_t(hi);
	auto pat = std::make_unique<fringe_pattern>();
	int r = fringe_pattern_init(pat.get(), &cfg);
	if (r < 0)
		return {Error::Usage, std::string("pattern: ") + fringe_strerror(r) +
					      (r == FRINGE_ERR_RANGE ? " (more fringes than the sequence can address: "
								       "raise --k or --n, or lengthen --period)"
							 : r == FRINGE_ERR_INVAL ? " (--period longer than the image's coding "
										   "direction, or --v-lo not below --v-hi)"
								     : "")};
	RgbImage img;
	if (!(s = render_pattern(*pat, nullptr, img)) || !(s = ensure_dir(dir)))
		return s;
	cv::Mat rgb(int(img.height), int(img.width), CV_8UC3, img.rgb.data()), bgr;
	cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
	std::string png = dir + "/pattern.png", yaml = dir + "/pattern.yaml";
	s = write_image(png, bgr);
	if (!s || !(s = save_pattern(yaml, *pat)))
		return s;
	if (a.json) {
		Json j;
		j.begin_object().str("image", png).str("description", yaml).integer("width", w).integer("height", h);
		j.num("period_px", period).integer("k", k).integer("n", n).integer("fringes", pat->count).end_object();
		std::printf("%s\n", j.text().c_str());
	}
	info(a, "pattern: " + std::to_string(pat->count) + " fringes, wrote " + png + " and " + yaml);
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("pattern", "make the projected pattern image and its description", kUsage, run);

} // namespace fringe::cli
