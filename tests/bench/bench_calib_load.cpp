// Load time of calibration files (calib::load, either form): for each file
// its camera size, bytes, bytes per pixel, and the median wall and CPU time
// of --runs loads (default 5). Then, per file, the parts that changed in
// one run, before and after: the s_q30 map by coding 1 and 2
// (io/plane_codec.hpp), and the camera rays exact per pixel and
// interpolated in cells (median CPU and wall time, and the largest lateral
// difference over the volume). Run by `make bench-calib`
// (tests/bench/calib_files.sh), which makes the files with `fringe calibrate`.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
#include <sys/stat.h>
#include <time.h>

#include "calib/calibration.hpp"
#include "io/plane_codec.hpp"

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
	std::vector<calib::Calibration> cals;
	std::vector<std::string> names;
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
		if (cal.a.empty()) { // a compact file (the YAML file's maps are the same)
			cals.push_back(std::move(cal));
			names.push_back(argv[f]);
		}
	}
	std::printf("\n%-40s %9s %9s %9s %9s %9s %9s %9s\n", "file", "s c1 B/px", "s c2 B/px", "exact s", "CPU s",
		    "cells s", "CPU s", "max um");
	for (size_t f = 0; f < cals.size(); f++) {
		calib::Calibration &cal = cals[f];
		const size_t n = size_t(cal.width) * cal.height;
		std::vector<uint32_t> sq(n), mu(n);
		for (size_t i = 0; i < n; i++) {
			sq[i] = static_cast<uint32_t>(cal.height_px[i].s_q30);
			mu[i] = static_cast<uint32_t>(cal.height_px[i].m_um);
		}
		std::string c1, c2;
		if (!encode_plane(sq.data(), cal.width, cal.height, c1) ||
		    !encode_plane(sq.data(), cal.width, cal.height, c2, mu.data()))
			return 7;
		std::vector<double> t[2][2]; // exact, cells; wall, CPU
		std::vector<float> ray[2];
		for (int r = 0; r < runs; r++)
			for (int k = 0; k < 2; k++) {
				auto w0 = std::chrono::steady_clock::now();
				double c0 = cpu_s();
				cal.build_rays(k == 0);
				t[k][1].push_back(cpu_s() - c0);
				t[k][0].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
				ray[k] = cal.ray_xy;
			}
		const double reach = std::max(std::abs(cal.volume_mm[0] - cal.camera.C.z()),
					      std::abs(cal.volume_mm[1] - cal.camera.C.z()));
		double worst = 0;
		for (size_t i = 0; i + 1 < ray[0].size(); i += 2)
			if (std::isfinite(ray[0][i]))
				worst = std::max(worst, std::hypot(double(ray[0][i]) - ray[1][i],
								   double(ray[0][i + 1]) - ray[1][i + 1]) * reach);
		std::printf("%-40s %9.2f %9.2f %9.3f %9.3f %9.3f %9.3f %9.3f\n", names[f].c_str(), c1.size() / double(n),
			    c2.size() / double(n), median(t[0][0]), median(t[0][1]), median(t[1][0]), median(t[1][1]),
			    1000 * worst);
	}
	return 0;
}
