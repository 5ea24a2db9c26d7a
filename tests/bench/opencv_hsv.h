/* The benchmark's OpenCV reference (opencv_hsv.cpp), callable from C. */
#ifndef TESTS_BENCH_OPENCV_HSV_H
#define TESTS_BENCH_OPENCV_HSV_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Seconds one cvtColor(BGR2HSV) of the frame takes on one thread. */
double bench_opencv_hsv(const uint8_t *bgr, uint32_t width, uint32_t height, uint32_t stride);

#ifdef __cplusplus
}
#endif

#endif
