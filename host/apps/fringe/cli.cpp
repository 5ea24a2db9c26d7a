#include "cli.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <type_traits>
#include <unistd.h>

namespace fringe::cli {

std::vector<Command> &registry()
{
	static std::vector<Command> commands;
	return commands;
}

std::string Args::str(const std::string &key, const std::string &def) const
{
	auto it = opts_.find(key);
	return it == opts_.end() ? def : it->second;
}

// Parses option key with strto*: a malformed value or one outside [lo, hi]
// is a Usage error naming the option.
template <typename T, typename Parse>
static Status parse_number(const std::map<std::string, std::string> &opts, const std::string &key, T def, T lo, T hi,
			   const char *what, Parse parse, T &out)
{
	auto it = opts.find(key);
	if (it == opts.end()) {
		out = def;
		return Status::ok();
	}
	char *end = nullptr;
	errno = 0;
	T v = parse(it->second.c_str(), &end);
	bool finite = !std::is_floating_point<T>::value || std::isfinite(double(v));
	if (it->second.empty() || *end != '\0' || errno != 0 || !finite)
		return {Error::Usage, "--" + key + ": '" + it->second + "' is not " + what};
	if (v < lo || v > hi)
		return {Error::Usage, "--" + key + ": " + it->second + " is out of range [" + std::to_string(lo) + ", " +
					      std::to_string(hi) + "]"};
	out = v;
	return Status::ok();
}

Status Args::num(const std::string &key, double def, double lo, double hi, double &out) const
{
	return parse_number<double>(opts_, key, def, lo, hi, "a number",
				    [](const char *s, char **e) { return std::strtod(s, e); }, out);
}

Status Args::integer(const std::string &key, long def, long lo, long hi, long &out) const
{
	return parse_number<long>(opts_, key, def, lo, hi, "an integer",
				  [](const char *s, char **e) { return std::strtol(s, e, 10); }, out);
}

Status Args::only(const std::vector<std::string> &known, const std::vector<const std::vector<std::string> *> &also) const
{
	for (const auto &kv : opts_) {
		bool ok = false;
		for (const auto &k : known)
			ok = ok || k == kv.first;
		for (const auto *list : also)
			for (const auto &k : *list)
				ok = ok || k == kv.first;
		if (!ok)
			return {Error::Usage, "unknown option --" + kv.first + " (see fringe " + command + " --help)"};
	}
	return Status::ok();
}

// Options that never take a value.
static bool is_flag(const std::string &key)
{
	static const char *flags[] = {"json", "quiet", "verbose", "help", "ascii", "organised", "stages",
				      "keep-going", "no-compensate", "force", "list", "eval", "latest", "no-repeat", "version",
				      "skip-bad"};
	for (const char *f : flags)
		if (key == f)
			return true;
	return false;
}

Status parse(int argc, char **argv, Args &out)
{
	out = Args{};
	int i = 1;
	if (i < argc && argv[i][0] != '-')
		out.command = argv[i++];
	for (; i < argc; i++) {
		std::string a = argv[i];
		if (a == "--") {
			for (i++; i < argc; i++)
				out.positional.push_back(argv[i]);
			break;
		}
		if (a == "-h") {
			out.help = true;
			continue;
		}
		if (a.size() > 2 && a[0] == '-' && a[1] == '-') {
			std::string key = a.substr(2), value;
			size_t eq = key.find('=');
			bool has_value = false;
			if (eq != std::string::npos) {
				value = key.substr(eq + 1);
				key = key.substr(0, eq);
				has_value = true;
			} else if (!is_flag(key)) {
				if (i + 1 >= argc)
					return {Error::Usage, "option --" + key + " needs a value"};
				value = argv[++i];
				has_value = true;
			}
			if (key == "json")
				out.json = true;
			else if (key == "quiet")
				out.quiet = true;
			else if (key == "verbose")
				out.verbose = true;
			else if (key == "help")
				out.help = true;
			else if (has_value)
				out.opts_[key] = value;
			else {
				out.opts_[key] = "1";
				out.flags_.push_back(key);
			}
			continue;
		}
		if (a.size() > 1 && a[0] == '-')
			return {Error::Usage, "unknown option " + a};
		out.positional.push_back(a);
	}
	return Status::ok();
}

void info(const Args &a, const std::string &msg)
{
	if (!a.quiet)
		std::cerr << msg << "\n";
}

void verbose(const Args &a, const std::string &msg)
{
	if (a.verbose && !a.quiet)
		std::cerr << msg << "\n";
}

void progress(const Args &a, const std::string &msg)
{
	if (a.quiet)
		return;
	static const bool tty = isatty(STDERR_FILENO);
	if (tty)
		std::cerr << "\r\033[K" << msg << std::flush;
	else
		std::cerr << msg << "\n";
}

} // namespace fringe::cli
