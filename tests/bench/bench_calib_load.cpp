// Load time of calibration files (calib::load, either form): for each file
// its camera size, bytes, bytes per pixel, and the median wall and CPU time
// of --runs loads (default 5). Run by `make bench-calib`
// (tests/bench/calib_files.sh), which makes the files with `fringe calibrate`.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
#include <sys/stat.h>
#include <time.h>

#include "calib/calibration.hpp"

using namespace fringe;

static double cpu_s()
{
	timespec t;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
	return t.tv_sec + t.tv_nsec * 1e-9;
}

static double median(std::vector<double> v)
{
	std::sort(v.begin(), v.end());
	return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

int main(int argc, char **argv)
{
	int runs = 5, first = 1;
	if (argc > 2 && std::strcmp(argv[1], "--runs") == 0) {
		runs = std::atoi(argv[2]);
		first = 3;
	}
	if (first >= argc || runs < 1) {
		std::fprintf(stderr, "usage: bench_calib_load [--runs N] FILE...\n");
		return 2;
	}
	std::printf("%-40s %11s %12s %6s %9s %9s\n", "file", "camera", "bytes", "B/px", "wall s", "CPU s");
	for (int f = first; f < argc; f++) {
		struct stat st;
		if (stat(argv[f], &st) != 0) {
			std::fprintf(stderr, "%s: cannot stat\n", argv[f]);
			return 3;
		}
		std::vector<double> wall, cpu;
		calib::Calibration cal;
		for (int r = 0; r < runs; r++) {
			calib::Calibration c;
			auto w0 = std::chrono::steady_clock::now();
			double c0 = cpu_s();
			Status s = calib::load(argv[f], c);
			cpu.push_back(cpu_s() - c0);
			wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
			if (!s) {
				std::fprintf(stderr, "%s\n", s.message().c_str());
				return 6;
			}
			cal = std::move(c);
		}
		const double px = double(cal.width) * cal.height;
		std::printf("%-40s %5ux%-5u %12lld %6.2f %9.3f %9.3f\n", argv[f], cal.width, cal.height,
			    static_cast<long long>(st.st_size), st.st_size / px, median(wall), median(cpu));
	}
	return 0;
}
