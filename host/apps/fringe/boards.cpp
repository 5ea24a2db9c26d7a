#include "boards.hpp"

#include "platform/rpi/rpi_board.hpp"
#include "platform/sim/board.hpp"
#include "platform/sim/render.hpp"

namespace fringe::cli {

const std::vector<std::string> &board_option_keys()
{
	static const std::vector<std::string> keys = {"board", "scene", "seed", "faults", "config"};
	return keys;
}

const char *board_options_help()
{
	return "  --board sim|rpi          the scanner head (default sim: the simulated head)\n"
	       "  --scene FILE             sim: the scene (default platform/sim/scenes/cuboid_beam.yaml)\n"
	       "  --seed N                 sim: noise and fault seed (default 1)\n"
	       "  --faults FILE            sim: fault injection (YAML, see platform/sim/README.md)\n"
	       "  --config FILE            rpi: the board file (default $FRINGE_RPI_CONFIG or /etc/fringe/rpi.conf)\n";
}

Status open_board(const Args &a, Board &out, const std::string &scene_file, uint64_t seed_offset)
{
	out = Board{};
	out.name = a.str("board", "sim");
	if (out.name == "rpi") {
		if (a.has("scene") || a.has("faults"))
			return {Error::Usage, "--scene and --faults are for --board sim"};
		out.source = a.has("config") ? a.str("config") : rpi::default_config_path();
		return rpi::make_head(out.source, out.head).context("board rpi");
	}
	if (out.name != "sim")
		return {Error::Usage, "--board " + out.name + ": unknown board (sim or rpi)"};
	if (a.has("config"))
		return {Error::Usage, "--config is for --board rpi"};
	out.source = !scene_file.empty() ? scene_file : a.str("scene", "platform/sim/scenes/cuboid_beam.yaml");
	long seed;
	Status s = a.integer("seed", 1, 0, 1L << 62, seed);
	if (!s)
		return s;
	auto scene = std::make_shared<sim::Scene>();
	if (!(s = sim::load_scene(out.source, *scene)))
		return s.context("board sim");
	sim::SimOptions opt;
	opt.seed = uint64_t(seed) + seed_offset;
	if (a.has("faults")) {
		sim::FaultConfig f;
		if (!(s = sim::load_faults(a.str("faults"), f)))
			return s.context("board sim");
		opt.faults = f;
	}
	if (!(s = sim::make_head(*scene, opt, out.head)))
		return s.context("board sim");
	for (size_t i = 0; i < scene->objects.size(); i++)
		out.objects.push_back(scene->objects[i].name.empty() ? "object " + std::to_string(i + 1)
								     : scene->objects[i].name);
	out.truth = [scene](const RgbImage &pattern, cv::Mat &height_mm, cv::Mat &lit_seen, cv::Mat &object) -> Status {
		sim::GroundTruth gt;
		cv::Mat radiance;
		Status st = sim::render_radiance(*scene, pattern, radiance, &gt);
		if (!st)
			return st;
		height_mm = gt.height_mm;
		lit_seen = gt.lit_seen;
		object = gt.object;
		return Status::ok();
	};
	return Status::ok();
}

} // namespace fringe::cli
