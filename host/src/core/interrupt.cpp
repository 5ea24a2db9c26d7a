#include "core/interrupt.hpp"

#include <csignal>
#include <string>

namespace fringe {

namespace {
volatile std::sig_atomic_t g_signal = 0;
// The first signal is recorded; a second one ends the process at once (its
// temporary names are removed by the next run, remove_stale_temps).
extern "C" void on_stop(int sig)
{
	if (g_signal) {
		signal(sig, SIG_DFL);
		raise(sig);
	}
	g_signal = sig;
}
} // namespace

void install_stop_handlers()
{
	struct sigaction sa = {};
	sa.sa_handler = on_stop;
	sigemptyset(&sa.sa_mask);
	sa.sa_flags = SA_RESTART; // blocking calls go on; the loops ask stop_signal()
	// A SIGINT ignored by the parent (a shell's background job) stays
	// ignored, as the shell meant; SIGTERM is always caught.
	struct sigaction old = {};
	if (sigaction(SIGINT, nullptr, &old) == 0 && old.sa_handler != SIG_IGN)
		sigaction(SIGINT, &sa, nullptr);
	sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal() { return int(g_signal); }

Status check_stop(const char *what)
{
	int s = stop_signal();
	if (!s)
		return Status::ok();
	return {Error::Interrupted, std::string(s == SIGTERM ? "SIGTERM" : "SIGINT") + " received " + what};
}

} // namespace fringe
