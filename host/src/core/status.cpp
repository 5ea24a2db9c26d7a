#include "core/status.hpp"

#include <cstdio>

namespace fringe {

const char *error_name(Error e)
{
	switch (e) {
	case Error::None: return "ok";
	case Error::Usage: return "usage";
	case Error::NotFound: return "not found";
	case Error::BadInput: return "bad input";
	case Error::NoFringes: return "no fringes";
	case Error::Calibration: return "calibration";
	case Error::Device: return "device";
	case Error::Timeout: return "timeout";
	case Error::Permission: return "permission";
	case Error::Output: return "output";
	case Error::Interrupted: return "interrupted";
	case Error::Internal: return "internal";
	}
	return "unknown";
}

std::string show(double v)
{
	char b[32];
	std::snprintf(b, sizeof b, "%.6g", v);
	return b;
}

} // namespace fringe
