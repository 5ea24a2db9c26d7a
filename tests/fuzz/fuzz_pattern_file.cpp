// Fuzz target: the pattern description loader (load_pattern) the CLI reads
// beside every pattern image. A description it accepts passes
// fringe_pattern_check and renders.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_common.hpp"
#include "io/pattern_file.hpp"

#include "fuzz/fuzz_check.h"

using namespace fringe;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const std::string path = fuzz::write_tmp("pattern.yaml", data, size);
	static fringe_pattern pat;
	Status s = load_pattern(path, pat);
	if (!s) {
		if (s.code() != Error::BadInput)
			FUZZ_FAIL("if (s.code() != Error::BadInput)");
		return 0;
	}
	if (fringe_pattern_check(&pat) != 0)
		FUZZ_FAIL("if (fringe_pattern_check(&pat) != 0)");
	if (uint64_t(pat.width) * pat.height <= (1u << 20)) {
		RgbImage img;
		if (!render_pattern(pat, nullptr, img))
			FUZZ_FAIL("if (!render_pattern(pat, nullptr, img))");
	}
	return 0;
}
