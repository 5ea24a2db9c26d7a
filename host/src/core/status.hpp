// Status: the error value every host device and file function returns.
// Exceptions are used only at the top of main() (the CLI); everything below
// returns a Status, whose code maps one-to-one onto the CLI's exit codes.
#pragma once

#include <string>
#include <utility>

namespace fringe {

// Error classes. The numbers are the `fringe` command's exit codes
// (documented in README.md); keep them stable.
enum class Error : int {
	None = 0,
	Usage = 2,        // bad command line or absurd parameter
	NotFound = 3,     // a file or device that does not exist
	BadInput = 4,     // a malformed, truncated or wrong-size file or frame
	NoFringes = 5,    // a frame with nothing to decode (black, saturated, fringe-less)
	Calibration = 6,  // a calibration file that fails its checks, or a calibration that fails
	Device = 7,       // a device error (I/O, protocol, NACK, vanished)
	Timeout = 8,      // a device wait that timed out
	Permission = 9,   // no permission to open a file or device
	Output = 10,      // an output file that could not be written
	Interrupted = 130, // stopped by SIGINT or SIGTERM (main exits 128 + the signal)
	Internal = 70,    // a bug
};

const char *error_name(Error e);

class [[nodiscard]] Status {
public:
	Status() = default;
	Status(Error code, std::string message) : code_(code), message_(std::move(message)) {}
	static Status ok() { return {}; }

	bool is_ok() const { return code_ == Error::None; }
	explicit operator bool() const { return is_ok(); }
	Error code() const { return code_; }
	const std::string &message() const { return message_; }
	int exit_code() const { return static_cast<int>(code_); }

	// Prefixes context ("calibrate: " + message), keeping the code.
	Status context(const std::string &what) const
	{
		return is_ok() ? *this : Status(code_, what + ": " + message_);
	}

private:
	Error code_ = Error::None;
	std::string message_;
};

// A number for a message: at most 6 significant digits, no trailing zeros
// ("10", "0.25", "1280.5"), where std::to_string gives "10.000000".
std::string show(double v);

} // namespace fringe
