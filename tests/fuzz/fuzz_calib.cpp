// Fuzz target: the calibration-file loader (calib::load_from_string), with
// and without an expected camera size. A file it accepts must also give a
// decoder and a height map that cover the stated camera size.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "calib/calibration.hpp"

#include "fuzz/fuzz_check.h"

using namespace fringe;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const std::string bytes(reinterpret_cast<const char *>(data), size);
	calib::Calibration cal;
	Status s = calib::load_from_string(bytes, cal);
	if (!s) {
		// A bad file is a calibration or input error, never a crash or an internal error.
		if (s.code() != Error::Calibration && s.code() != Error::BadInput)
			FUZZ_FAIL("if (s.code() != Error::Calibration && s.code() != Error::BadInput)");
		return 0;
	}
	if (cal.width == 0 || cal.height == 0 || cal.height_px.size() != size_t(cal.width) * cal.height)
		FUZZ_FAIL("if (cal.width == 0 || cal.height == 0 || cal.height_px.size() != size_");
	fringe_height_map m = cal.height_map();
	if (m.width != cal.width || m.height != cal.height || !m.px)
		FUZZ_FAIL("if (m.width != cal.width || m.height != cal.height || !m.px)");
	Decoder dec;
	Status d = calib::make_decoder(cal, dec, 1);
	if (!d && d.code() != Error::Calibration)
		FUZZ_FAIL("if (!d && d.code() != Error::Calibration)");
	// The same bytes for another camera size are refused.
	calib::Calibration other;
	if (calib::load_from_string(bytes, other, cal.width + 1, cal.height).code() != Error::Calibration)
		FUZZ_FAIL("if (calib::load_from_string(bytes, other, cal.width + 1, cal.height).c");
	return 0;
}
