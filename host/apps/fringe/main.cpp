// The fringe command: dispatches to the sub-commands (cmd_*.cpp), turns a
// Status into a message on stderr and an exit code (README.md "Exit codes"),
// and with --json also into {"ok": false, "error": ..., "exit": N} on stdout.
// Exceptions stop here and nowhere else.
#include <algorithm>
#include <csignal>
#include <cstring>
#include <exception>
#include <iostream>

#include <opencv2/core/utils/logger.hpp>

#include "cli.hpp"
#include "core/interrupt.hpp"
#include "core/json.hpp"
#include "fringe/fringe.h"

using namespace fringe;

static std::vector<cli::Command> sorted_commands()
{
	auto cmds = cli::registry();
	std::sort(cmds.begin(), cmds.end(),
		  [](const cli::Command &a, const cli::Command &b) { return std::string(a.name) < b.name; });
	return cmds;
}

static void usage()
{
	std::cout << "fringe " << FRINGE_VERSION_MAJOR << "." << FRINGE_VERSION_MINOR << "."
		  << FRINGE_VERSION_PATCH
		  << ": single-frame colour fringe 3D scanner\n\n"
		     "usage: fringe <command> [options]    (fringe help <command> for its options)\n\n"
		     "commands:\n";
	for (const auto &c : sorted_commands())
		std::cout << "  " << c.name << std::string(12 - std::min<size_t>(11, std::string(c.name).size()), ' ')
			  << c.summary << "\n";
	std::cout << "\noptions of every command: --json (summary on stdout), -q/--quiet, -v/--verbose, -h/--help\n"
		     "exit codes: 0 ok, 2 usage, 3 not found, 4 bad input, 5 no fringes, 6 calibration,\n"
		     "            7 device, 8 timeout, 9 permission, 10 output, 70 internal error\n";
}

// The error on stderr, and with --json as an object on stdout.
static int fail(bool json, const std::string &prefix, const Status &s)
{
	std::cerr << prefix << s.message() << "\n";
	if (json) {
		Json j;
		j.begin_object().boolean("ok", false).str("error", s.message()).integer("exit", s.exit_code()).end_object();
		std::cout << j.text() << "\n";
	}
	return s.exit_code();
}

static const cli::Command *find(const std::string &name)
{
	for (const auto &c : cli::registry())
		if (name == c.name)
			return &c;
	return nullptr;
}

static Status unknown_command(const std::string &name)
{
	std::vector<std::string> names{"help", "version"};
	for (const auto &c : cli::registry())
		names.push_back(c.name);
	std::string near = cli::closest(name, names);
	return {Error::Usage, "unknown command '" + name + "'" + (near.empty() ? "" : " (did you mean " + near + "?)") +
				      " (fringe --help lists them)"};
}

int main(int argc, char **argv)
{
	// A file-size limit (ulimit -f) or a full quota must fail the write with
	// EFBIG (Error::Output, temporary file removed), not kill the process
	// with SIGXFSZ and leave a partial temporary file behind.
	std::signal(SIGXFSZ, SIG_IGN);
	// OpenCV's own log lines (decoder warnings) would repeat our errors in
	// another voice; every failure is reported through Status.
	cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
	cli::Args args;
	Status s = cli::parse(argc, argv, args);
	if (!s) {
		bool json = false;
		for (int i = 1; i < argc; i++)
			json = json || std::strcmp(argv[i], "--json") == 0;
		return fail(json, "fringe: ", s);
	}
	if (args.command == "version" || (args.command.empty() && args.has("version"))) {
		std::string simd = fringe_simd_arch();
		std::cout << "fringe " << FRINGE_VERSION_MAJOR << "." << FRINGE_VERSION_MINOR << "." << FRINGE_VERSION_PATCH
			  << " (simd: " << (simd == "c" ? "none, portable C" : simd) << ")\n";
		return 0;
	}
	if (args.command == "help" && !args.positional.empty()) {
		const cli::Command *c = find(args.positional[0]);
		if (!c)
			return fail(args.json, "fringe: ", unknown_command(args.positional[0]));
		std::cout << c->usage;
		return 0;
	}
	if (args.command.empty() || args.command == "help") {
		usage();
		return args.command.empty() && !args.help ? int(Error::Usage) : 0;
	}
	const cli::Command *c = find(args.command);
	if (!c)
		return fail(args.json, "fringe: ", unknown_command(args.command));
	if (args.help) {
		std::cout << c->usage;
		return 0;
	}
	// SIGINT/SIGTERM: a command that writes files stops at its next safe
	// point, its unfinished result is removed, and the exit code is 128 +
	// the signal. The others keep the default (end at once).
	static const std::string writers[] = {"decode", "scan", "stream", "calibrate", "compensate", "sim",
					      "pattern", "profile", "calibrate-camera"};
	if (std::find(std::begin(writers), std::end(writers), args.command) != std::end(writers))
		install_stop_handlers();
	try {
		s = c->run(args);
	} catch (const std::exception &e) {
		s = {Error::Internal, std::string("internal error: ") + e.what()};
		return fail(args.json, std::string("fringe ") + c->name + ": ", s);
	}
	if (stop_signal()) {
		std::cerr << "fringe " << c->name << ": stopped by " << (stop_signal() == SIGTERM ? "SIGTERM" : "SIGINT")
			  << (s.code() == Error::Interrupted ? " (" + s.message() + ")" : std::string())
			  << ": results published before it are complete, the unfinished one was removed\n";
		return 128 + stop_signal();
	}
	if (!s)
		return fail(args.json && !args.json_written, std::string("fringe ") + c->name + ": error: ", s);
	return 0;
}
