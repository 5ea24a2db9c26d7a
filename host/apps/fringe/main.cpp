// The fringe command: dispatches to the sub-commands (cmd_*.cpp), turns a
// Status into a message on stderr and an exit code (README.md "Exit codes").
// Exceptions stop here and nowhere else.
#include <algorithm>
#include <csignal>
#include <exception>
#include <iostream>

#include "cli.hpp"
#include "core/interrupt.hpp"
#include "fringe/fringe.h"

using namespace fringe;

static void usage()
{
	auto cmds = cli::registry();
	std::sort(cmds.begin(), cmds.end(),
		  [](const cli::Command &a, const cli::Command &b) { return std::string(a.name) < b.name; });
	std::cout << "fringe " << FRINGE_VERSION_MAJOR << "." << FRINGE_VERSION_MINOR << "."
		  << FRINGE_VERSION_PATCH
		  << ": single-frame colour fringe 3D scanner\n\n"
		     "usage: fringe <command> [options]    (fringe <command> --help for its options)\n\n"
		     "commands:\n";
	for (const auto &c : cmds)
		std::cout << "  " << c.name << std::string(12 - std::min<size_t>(11, std::string(c.name).size()), ' ')
			  << c.summary << "\n";
	std::cout << "\noptions of every command: --json (summary on stdout), --quiet, --verbose, --help\n"
		     "exit codes: 0 ok, 2 usage, 3 not found, 4 bad input, 5 no fringes, 6 calibration,\n"
		     "            7 device, 8 timeout, 9 permission, 10 output, 70 internal error\n";
}

int main(int argc, char **argv)
{
	// A file-size limit (ulimit -f) or a full quota must fail the write with
	// EFBIG (Error::Output, temporary file removed), not kill the process
	// with SIGXFSZ and leave a partial temporary file behind.
	std::signal(SIGXFSZ, SIG_IGN);
	cli::Args args;
	Status s = cli::parse(argc, argv, args);
	if (!s) {
		std::cerr << "fringe: " << s.message() << "\n";
		return s.exit_code();
	}
	if (args.command == "version" || (args.command.empty() && args.has("version"))) {
		std::cout << FRINGE_VERSION_MAJOR << "." << FRINGE_VERSION_MINOR << "." << FRINGE_VERSION_PATCH << " ("
			  << fringe_simd_arch() << ")\n";
		return 0;
	}
	if (args.command.empty() || args.command == "help") {
		usage();
		return args.command.empty() && !args.help ? int(Error::Usage) : 0;
	}
	for (const auto &c : cli::registry()) {
		if (args.command != c.name)
			continue;
		if (args.help) {
			std::cout << c.usage;
			return 0;
		}
		// SIGINT/SIGTERM: a command that writes files stops at its next
		// safe point, its unfinished result is removed, and the exit code
		// is 128 + the signal. The others keep the default (end at once).
		static const std::string writers[] = {"decode", "scan", "stream", "calibrate", "compensate", "sim",
						      "pattern", "profile"};
		if (std::find(std::begin(writers), std::end(writers), args.command) != std::end(writers))
			install_stop_handlers();
		try {
			s = c.run(args);
		} catch (const std::exception &e) {
			std::cerr << "fringe " << c.name << ": internal error: " << e.what() << "\n";
			return int(Error::Internal);
		}
		if (stop_signal()) {
			std::cerr << "fringe " << c.name << ": stopped by " << (stop_signal() == SIGTERM ? "SIGTERM" : "SIGINT")
				  << (s.code() == Error::Interrupted ? " (" + s.message() + ")" : std::string())
				  << ": results published before it are complete, the unfinished one was removed\n";
			return 128 + stop_signal();
		}
		if (!s) {
			std::cerr << "fringe " << c.name << ": error: " << s.message() << "\n";
			return s.exit_code();
		}
		return 0;
	}
	std::cerr << "fringe: unknown command '" << args.command << "' (fringe --help lists them)\n";
	return int(Error::Usage);
}
