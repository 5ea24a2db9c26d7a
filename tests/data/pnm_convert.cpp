// Converts `fringe sim` output to the plain formats the core's C tests read
// without OpenCV (tests/common/pnm.h): the 8-bit colour frame to binary PPM
// (P6, RGB) and a 32-bit float truth plane (TIFF) to PFM (Pf, little-endian,
// rows bottom to top as the format says, NaN kept). Built and run only by
// tests/data/record.sh (with OpenCV, on the host).
//
//   pnm_convert frame.png frame.ppm
//   pnm_convert proj_col.tiff proj_col.pfm
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

static bool ends_with(const std::string &s, const char *e)
{
	size_t n = std::strlen(e);
	return s.size() >= n && s.compare(s.size() - n, n, e) == 0;
}

int main(int argc, char **argv)
{
	if (argc != 3) {
		std::fprintf(stderr, "usage: pnm_convert IN.png|IN.tiff OUT.ppm|OUT.pfm\n");
		return 2;
	}
	std::string in = argv[1], out = argv[2];
	cv::Mat m = cv::imread(in, cv::IMREAD_UNCHANGED);
	if (m.empty()) {
		std::fprintf(stderr, "pnm_convert: cannot read %s\n", in.c_str());
		return 1;
	}
	FILE *f = std::fopen(out.c_str(), "wb");
	if (!f) {
		std::fprintf(stderr, "pnm_convert: cannot write %s\n", out.c_str());
		return 1;
	}
	bool ok = true;
	if (ends_with(out, ".ppm")) {
		if (m.type() != CV_8UC3) {
			std::fprintf(stderr, "pnm_convert: %s is not 8-bit colour\n", in.c_str());
			ok = false;
		} else {
			cv::Mat rgb;
			cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
			std::fprintf(f, "P6\n%d %d\n255\n", rgb.cols, rgb.rows);
			for (int y = 0; y < rgb.rows && ok; y++)
				ok = std::fwrite(rgb.ptr<uint8_t>(y), 3, rgb.cols, f) == static_cast<size_t>(rgb.cols);
		}
	} else if (ends_with(out, ".pfm")) {
		if (m.type() != CV_32FC1) {
			std::fprintf(stderr, "pnm_convert: %s is not a 32-bit float plane\n", in.c_str());
			ok = false;
		} else {
			// This tool runs on little-endian hosts only; PFM scale -1 says so.
			uint16_t probe = 1;
			uint8_t lo;
			std::memcpy(&lo, &probe, 1);
			if (lo != 1) {
				std::fprintf(stderr, "pnm_convert: big-endian host\n");
				ok = false;
			}
			std::fprintf(f, "Pf\n%d %d\n-1.0\n", m.cols, m.rows);
			for (int y = m.rows - 1; y >= 0 && ok; y--)
				ok = std::fwrite(m.ptr<float>(y), 4, m.cols, f) == static_cast<size_t>(m.cols);
		}
	} else {
		std::fprintf(stderr, "pnm_convert: output must end in .ppm or .pfm\n");
		ok = false;
	}
	if (std::fclose(f) != 0)
		ok = false;
	if (!ok)
		std::remove(out.c_str());
	return ok ? 0 : 1;
}
