#include "cli.hpp"

#include <algorithm>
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
		return {Error::Usage, "--" + key + ": " + it->second + " is out of range [" + show(double(lo)) + ", " +
					      show(double(hi)) + "]"};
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

// Edit distance (insertions, deletions, substitutions, adjacent swaps).
static size_t distance(const std::string &a, const std::string &b)
{
	std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
	for (size_t i = 0; i <= a.size(); i++)
		d[i][0] = i;
	for (size_t j = 0; j <= b.size(); j++)
		d[0][j] = j;
	for (size_t i = 1; i <= a.size(); i++)
		for (size_t j = 1; j <= b.size(); j++) {
			d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
			if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
				d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
		}
	return d[a.size()][b.size()];
}

std::string closest(const std::string &word, const std::vector<std::string> &names)
{
	std::string best;
	size_t best_d = std::max<size_t>(1, std::min<size_t>(3, word.size() / 3)) + 1; // at most 1..3 edits
	for (const auto &n : names) {
		size_t d = n.compare(0, word.size(), word) == 0 && word.size() >= 3 ? 1 : distance(word, n);
		if (d < best_d) {
			best_d = d;
			best = n;
		}
	}
	return best;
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
		if (!ok) {
			std::vector<std::string> names = known;
			for (const auto *list : also)
				names.insert(names.end(), list->begin(), list->end());
			std::string near = closest(kv.first, names);
			return {Error::Usage, "unknown option --" + kv.first +
						      (near.empty() ? "" : " (did you mean --" + near + "?)") + " (see fringe " +
						      command + " --help)"};
		}
	}
	return Status::ok();
}

// Options that never take a value.
static bool is_flag(const std::string &key)
{
	static const char *flags[] = {"json", "quiet", "verbose", "help", "ascii", "organised", "stages",
				      "keep-going", "no-compensate", "force", "list", "eval", "latest", "no-repeat", "version",
				      "png-strict", "strict", "skip-bad"};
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
		// Short options: -q, -v (flags), -o DIR, -j N (--threads); "-oDIR" and "-j4" too.
		if (a.size() >= 2 && a[0] == '-' && a[1] != '-') {
			const char c = a[1];
			if ((c == 'q' || c == 'v') && a.size() == 2) {
				(c == 'q' ? out.quiet : out.verbose) = true;
				continue;
			}
			if (c == 'o' || c == 'j') {
				const std::string key = c == 'o' ? "out" : "threads";
				if (a.size() > 2) {
					out.opts_[key] = a.substr(2);
				} else if (i + 1 < argc) {
					out.opts_[key] = argv[++i];
				} else {
					return {Error::Usage, "option -" + std::string(1, c) + " (--" + key + ") needs a value"};
				}
				continue;
			}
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
			return {Error::Usage, "unknown option " + a + " (short options: -h -q -v -o DIR -j N)"};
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
