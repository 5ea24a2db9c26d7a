// fringe sim: render a scene of the simulated head under a pattern, with its
// ground truth (this is how recorded frames for tests and users are made).
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "core/json.hpp"
#include "io/atomic_file.hpp"
#include "io/image_file.hpp"
#include "platform/sim/render.hpp"

namespace fringe::cli {
namespace {

const char *kUsage = R"(usage: fringe sim --scene FILE --pattern IMAGE --out DIR [options]

Renders what the simulated head's camera records when the projector shows
IMAGE (its size must be the projector's) on the scene, and writes to DIR:
  frame.png      the camera frame (8-bit colour)
  height.tiff    true height above the reference plane, mm, 32-bit float, NaN where no surface
  lit_seen.png   255 where the surface seen is lit by the projector, else 0
  proj_col.tiff  true projector column, 32-bit float, NaN where not lit; projector pixel x
                 has its centre at column x (OpenCV), so a decoded absolute phase Phi in
                 fringes of period P should equal (proj_col + 0.5) / P
  proj_row.tiff  true projector row (for horizontal fringes), same convention
  object.png     1 + index of the object seen, 0 where none
  truth.yaml     scene, seed, pattern, crop, render time
Scenes are YAML files (platform/sim/README.md; shipped ones in platform/sim/scenes/).

options:
  --scene FILE         scene file
  --pattern IMAGE      pattern image (PNG or any 8-bit colour image)
  --out DIR            output folder (created if missing)
  --seed N             noise seed (default 1); the same seed gives identical bytes
  --crop X,Y,W,H       write only this camera rectangle (small recorded frames)
  --threads N          render threads (default: every core)

example:
  fringe pattern --out out/pat
  fringe sim --scene platform/sim/scenes/cuboid_beam.yaml --pattern out/pat/pattern.png --out out/cuboid
)";

Status run(const Args &a)
{
	Status s = a.only({"scene", "pattern", "out", "seed", "crop", "threads"});
	if (!s)
		return s;
	for (const char *k : {"scene", "pattern", "out"})
		if (!a.has(k) || a.str(k).empty())
			return {Error::Usage, std::string("--") + k + " is required (see fringe sim --help)"};
	long seed, threads;
	if (!(s = a.integer("seed", 1, 0, 0x7FFFFFFFFFFFFFFFL, seed)) || !(s = a.integer("threads", 0, 0, 64, threads)))
		return s;
	sim::Scene sc;
	if (!(s = sim::load_scene(a.str("scene"), sc)))
		return s;
	if (threads > 0)
		sc.render.threads = static_cast<unsigned>(threads);
	cv::Mat bgr;
	if (!(s = read_image_file(a.str("pattern"), cv::IMREAD_COLOR, bgr)))
		return s.context("pattern image");
	RgbImage pat;
	pat.width = static_cast<uint32_t>(bgr.cols);
	pat.height = static_cast<uint32_t>(bgr.rows);
	pat.rgb.resize(static_cast<size_t>(bgr.cols) * bgr.rows * 3);
	cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, pat.rgb.data());
	cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);

	cv::Rect crop(0, 0, static_cast<int>(sc.camera.width), static_cast<int>(sc.camera.height));
	if (a.has("crop")) {
		int x, y, w, h;
		char tail;
		if (std::sscanf(a.str("crop").c_str(), "%d,%d,%d,%d%c", &x, &y, &w, &h, &tail) != 4 || w <= 0 || h <= 0 ||
		    x < 0 || y < 0 || x + w > crop.width || y + h > crop.height)
			return {Error::Usage, "--crop X,Y,W,H must lie inside the " + std::to_string(crop.width) + "x" +
						      std::to_string(crop.height) + " camera"};
		crop = cv::Rect(x, y, w, h);
	}
	cv::Mat frame;
	sim::GroundTruth gt;
	sim::RenderStats st;
	progress(a, "sim: rendering " + sc.name + " ...");
	if (!(s = sim::render(sc, pat, static_cast<uint64_t>(seed), frame, &gt, &st)))
		return s;
	std::string dir = a.str("out");
	if (!(s = ensure_dir(dir)))
		return s;
	struct Out {
		const char *name;
		cv::Mat m;
	} outs[] = {{"frame.png", frame(crop)},         {"height.tiff", gt.height_mm(crop)},
		    {"lit_seen.png", gt.lit_seen(crop)}, {"proj_col.tiff", gt.proj_col(crop)},
		    {"proj_row.tiff", gt.proj_row(crop)}, {"object.png", gt.object(crop)}};
	for (auto &o : outs)
		if (!(s = write_image(dir + "/" + o.name, o.m.clone())))
			return s;
	double lit = static_cast<double>(cv::countNonZero(gt.lit_seen(crop))) / crop.area();
	std::ostringstream y;
	y << "%YAML:1.0\n---\n# fringe sim: how this frame and its ground truth were made\n"
	  << "scene: \"" << sc.name << "\"\nscene_file: \"" << a.str("scene") << "\"\npattern: \"" << a.str("pattern")
	  << "\"\nseed: " << seed << "\ncrop: [" << crop.x << ", " << crop.y << ", " << crop.width << ", "
	  << crop.height << "]\ncamera_size: [" << sc.camera.width << ", " << sc.camera.height
	  << "]\nprojector_size: [" << sc.projector.width << ", " << sc.projector.height << "]\nlit_seen_fraction: "
	  << lit << "\nproj_col_convention: \"opencv: projector pixel x has its centre at column x; Phi = (col + 0.5) / P\"\n";
	if (!(s = write_atomic_bytes(dir + "/truth.yaml", y.str())))
		return s;
	if (a.json) {
		Json j;
		j.begin_object().str("scene", sc.name).str("out", dir).integer("seed", seed);
		j.integer("width", crop.width).integer("height", crop.height).num("render_s", st.seconds);
		j.integer("supersampled", st.supersampled).num("lit_seen", lit).end_object();
		std::printf("%s\n", j.text().c_str());
	}
	char msg[160];
	std::snprintf(msg, sizeof msg, "sim: %s rendered in %.2f s (%u threads), %.1f %% lit and seen, wrote %s",
		      sc.name.c_str(), st.seconds, st.threads, 100 * lit, dir.c_str());
	info(a, msg);
	return Status::ok();
}

} // namespace

FRINGE_COMMAND("sim", "render a simulated scene under a pattern, with ground truth", kUsage, run);

} // namespace fringe::cli
