#include "core/status.hpp"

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

} // namespace fringe
