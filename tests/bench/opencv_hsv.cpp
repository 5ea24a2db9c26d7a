// The benchmark's outside reference (make bench): one OpenCV cvtColor BGR -> HSV
// pass over a frame, on one thread. OpenCV is linked into the benchmark only.
#include "bench/opencv_hsv.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>

extern "C" double bench_opencv_hsv(const uint8_t *bgr, uint32_t width, uint32_t height, uint32_t stride)
{
	static cv::Mat hsv; // kept between calls: time the conversion, not the allocation
	cv::setNumThreads(1);
	const cv::Mat src(int(height), int(width), CV_8UC3, const_cast<uint8_t *>(bgr), stride);
	hsv.create(src.size(), CV_8UC3);
	const auto t0 = std::chrono::steady_clock::now();
	cv::cvtColor(src, hsv, cv::COLOR_BGR2HSV);
	return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
