// fringe eval: compare measured height maps with the simulator's ground truth.
#include <cstdio>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli.hpp"
#include "core/json.hpp"
#include "core/metrics.hpp"
#include "io/image_file.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"(usage: fringe eval --height H.tiff --truth DIR [options]
       fringe eval [options] H1.tiff=DIR1 H2.tiff=DIR2 ...

Compares a height map (mm, 32-bit float TIFF, NaN where invalid) with the
ground truth that `fringe sim` wrote to DIR (height.tiff, lit_seen.png,
truth.yaml), over the pixels that are lit and seen. Reports per scene: mean,
mean-abs, RMS, 95th percentile and max error (mm), coverage (valid pixels over
lit-and-seen pixels) and the gross-error rate (|error| > 1 mm).

options:
  --height FILE   measured heights
  --truth DIR     ground truth folder from fringe sim
  --mask FILE     only pixels where this 8-bit image is nonzero count (one scene only)
  --gross MM      gross-error threshold (default 1)
  --phase FILE    also the fringe-order errors: FILE is the decode's phase.tiff (--outputs
                  phase), compared with DIR/proj_col.tiff (vertical fringes; one scene only)
  --period PX     the pattern's period in projector px (default 16, the default pattern)
  --json          one JSON object per scene and line: scene, mean_mm, mean_abs_mm,
                  rms_mm, p95_mm, max_mm, coverage, gross_rate, valid, lit_seen, outside
                  (with --phase: order_compared, order_wrong, wrong_order_rate, order_worst_px)

example:
  fringe eval --height out/scan/height.tiff --truth out/cuboid --json
)";

Status read_float(const std::string &path, cv::Mat &out)
{
	cv::Mat m;
	Status s = read_image_file(path, cv::IMREAD_UNCHANGED, m);
	if (!s)
		return s;
	if (m.type() != CV_32FC1)
		return {Error::BadInput, path + ": expected a one-channel 32-bit float image (heights in mm)"};
	out = m;
	return Status::ok();
}

Status read_mask(const std::string &path, cv::Mat &out)
{
	cv::Mat m;
	Status s = read_image_file(path, cv::IMREAD_GRAYSCALE, m);
	if (!s)
		return s;
	out = m;
	return Status::ok();
}

std::string scene_name(const std::string &dir)
{
	try {
		cv::FileStorage fs(dir + "/truth.yaml", cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
		if (fs.isOpened() && fs["scene"].isString())
			return static_cast<std::string>(fs["scene"]);
	} catch (const cv::Exception &) {
	}
	std::string d = dir;
	while (d.size() > 1 && d.back() == '/')
		d.pop_back();
	size_t s = d.rfind('/');
	return s == std::string::npos ? d : d.substr(s + 1);
}

Status run(const Args &a)
{
	Status s = a.only({"height", "truth", "mask", "gross", "phase", "period"});
	if (!s)
		return s;
	double gross, period;
	if (!(s = a.num("gross", 1.0, 1e-6, 1e6, gross)) || !(s = a.num("period", 16.0, 1.0, 65535.0, period)))
		return s;
	std::vector<std::pair<std::string, std::string>> jobs;
	if (a.has("height") || a.has("truth")) {
		if (!a.has("height") || !a.has("truth"))
			return {Error::Usage, "--height and --truth go together (see fringe eval --help)"};
		jobs.emplace_back(a.str("height"), a.str("truth"));
	}
	for (const auto &p : a.positional) {
		size_t eq = p.find('=');
		if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
			return {Error::Usage, "expected HEIGHT.tiff=TRUTH_DIR, got '" + p + "'"};
		jobs.emplace_back(p.substr(0, eq), p.substr(eq + 1));
	}
	if (jobs.empty())
		return {Error::Usage, "nothing to evaluate: give --height FILE --truth DIR (see fringe eval --help)"};
	cv::Mat mask;
	if (a.has("mask")) {
		if (jobs.size() != 1)
			return {Error::Usage, "--mask applies to one scene only"};
		if (!(s = read_mask(a.str("mask"), mask)))
			return s;
	}
	OrderErrors oe;
	const bool orders = a.has("phase");
	if (orders) {
		if (jobs.size() != 1)
			return {Error::Usage, "--phase applies to one scene only"};
		cv::Mat pos, col;
		if (!(s = read_float(a.str("phase"), pos)) || !(s = read_float(jobs[0].second + "/proj_col.tiff", col)) ||
		    !(s = order_errors(pos, col, period, oe)))
			return s;
	}
	if (!a.json && !a.quiet)
		std::printf("%-16s %9s %9s %9s %9s %9s %8s %8s\n", "scene", "mean_mm", "mabs_mm", "rms_mm", "p95_mm",
			    "max_mm", "cover", "gross");
	for (const auto &job : jobs) {
		cv::Mat h, t, ls;
		if (!(s = read_float(job.first, h)) || !(s = read_float(job.second + "/height.tiff", t)) ||
		    !(s = read_mask(job.second + "/lit_seen.png", ls)))
			return s;
		HeightErrors e;
		if (!(s = height_errors(h, t, ls, e, mask, gross)))
			return s.context(job.first);
		std::string name = scene_name(job.second);
		if (a.json) {
			Json j;
			j.begin_object().str("scene", name).num("mean_mm", e.mean_mm).num("mean_abs_mm", e.mean_abs_mm);
			j.num("rms_mm", e.rms_mm).num("p95_mm", e.p95_mm).num("max_mm", e.max_mm);
			j.num("coverage", e.coverage).num("gross_rate", e.gross_rate).integer("valid", e.valid);
			j.integer("lit_seen", e.lit_seen).integer("outside", e.outside);
			if (orders)
				j.integer("order_compared", oe.compared).integer("order_wrong", oe.wrong)
					.num("wrong_order_rate", oe.rate).num("order_worst_px", oe.worst_px);
			j.end_object();
			std::printf("%s\n", j.text().c_str());
		} else if (!a.quiet) {
			std::printf("%-16s %9.4f %9.4f %9.4f %9.4f %9.4f %7.2f%% %7.3f%%\n", name.c_str(), e.mean_mm,
				    e.mean_abs_mm, e.rms_mm, e.p95_mm, e.max_mm, 100 * e.coverage, 100 * e.gross_rate);
			if (orders)
				std::printf("%-16s wrong fringe order: %ld of %ld pixels (%.4f %%), worst %.1f projector px\n",
					    "", oe.wrong, oe.compared, 100 * oe.rate, oe.worst_px);
		}
	}
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("eval", "compare height maps with simulator ground truth", kUsage, run);

} // namespace fringe::cli
