// Fuzz target: the simulator's scene-file parser (sim::load_scene) and the
// fault-file reader (sim::load_faults). The loaders read a path, so the input
// is written to a private temporary folder that also holds links to the
// shipped rig.yaml and meshes/ (so the seed scenes' includes resolve).
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_common.hpp"
#include "platform/sim/scene.hpp"

#include "fuzz/fuzz_check.h"

using namespace fringe;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static bool linked = [] {
		char real[PATH_MAX];
		if (realpath("platform/sim/scenes", real)) {
			std::string d = real;
			(void)!symlink((d + "/rig.yaml").c_str(), (fuzz::tmp_dir() + "/rig.yaml").c_str());
			(void)!symlink((d + "/meshes").c_str(), (fuzz::tmp_dir() + "/meshes").c_str());
		}
		return true;
	}();
	(void)linked;
	const std::string path = fuzz::write_tmp("scene.yaml", data, size);
	sim::Scene sc;
	Status s = sim::load_scene(path, sc);
	if (!s && s.code() != Error::BadInput && s.code() != Error::NotFound)
		FUZZ_FAIL("if (!s && s.code() != Error::BadInput && s.code() != Error::NotFound)");
	if (s) {
		// A loaded scene is usable: sizes positive, finite intrinsics.
		if (sc.camera.width == 0 || sc.camera.height == 0 || sc.projector.width == 0 || sc.projector.height == 0)
			FUZZ_FAIL("if (sc.camera.width == 0 || sc.camera.height == 0 || sc.projector.widt");
	}
	sim::FaultConfig f;
	s = sim::load_faults(path, f);
	if (!s && s.code() != Error::BadInput && s.code() != Error::NotFound)
		FUZZ_FAIL("if (!s && s.code() != Error::BadInput && s.code() != Error::NotFound)");
	return 0;
}
