// The fringe command's shared pieces: parsed arguments, sub-command
// registration, messages. Each sub-command lives in its own cmd_<name>.cpp and
// registers itself with FRINGE_COMMAND; main.cpp dispatches.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace fringe::cli {

// "--key value", "--key=value" and bare "--flag" options, and positionals.
// Options common to every sub-command: --json, --quiet, --verbose, --help.
class Args {
public:
	std::string command;
	std::vector<std::string> positional;
	bool json = false, quiet = false, verbose = false, help = false;
	// Set by a command that printed its own --json summary of a failure (with
	// ok, error and exit), so that main prints no second object.
	mutable bool json_written = false;

	bool has(const std::string &key) const { return opts_.count(key) != 0; }
	std::string str(const std::string &key, const std::string &def = "") const;
	// Numeric options; a malformed or out-of-range value is a Usage error.
	Status num(const std::string &key, double def, double lo, double hi, double &out) const;
	Status integer(const std::string &key, long def, long lo, long hi, long &out) const;
	// Fails with a Usage error naming any option not in `known` or in one of
	// the shared lists `also` (e.g. board_option_keys(), output_option_keys()).
	Status only(const std::vector<std::string> &known,
		    const std::vector<const std::vector<std::string> *> &also = {}) const;

	std::map<std::string, std::string> opts_;
	std::vector<std::string> flags_; // options given without a value
};

// Parses argv[1..]; "fringe <command> [options] [positionals]". Short
// options: -h (--help), -q (--quiet), -v (--verbose), -o DIR (--out), -j N
// (--threads).
Status parse(int argc, char **argv, Args &out);

// The name in names nearest to word (a prefix, or a few edits away), or ""
// when none is near: for "did you mean".
std::string closest(const std::string &word, const std::vector<std::string> &names);

struct Command {
	const char *name;
	const char *summary;     // one line, for `fringe --help`
	std::string usage;       // the full --help text: usage, options, an example
	std::function<Status(const Args &)> run;
};

// Registry (auto-registration is the one global we allow, as libcamera does).
std::vector<Command> &registry();
struct Register {
	explicit Register(Command c) { registry().push_back(std::move(c)); }
};
#define FRINGE_COMMAND_CAT2(a, b) a##b
#define FRINGE_COMMAND_CAT(a, b) FRINGE_COMMAND_CAT2(a, b)
#define FRINGE_COMMAND(...) \
	static ::fringe::cli::Register FRINGE_COMMAND_CAT(fringe_cmd_, __LINE__)(::fringe::cli::Command{__VA_ARGS__})

// Messages: progress and information go to stderr (stdout is kept for --json
// and for results); both are silenced by --quiet; verbose() only with --verbose.
void info(const Args &a, const std::string &msg);
void verbose(const Args &a, const std::string &msg);
// A progress line that rewrites itself on a terminal ("\r"), or one line per
// call otherwise.
void progress(const Args &a, const std::string &msg);

} // namespace fringe::cli
