/* Double-precision references for the core's fixed-point kernels (tests only). */
#ifndef TESTS_COMMON_REF_H
#define TESTS_COMMON_REF_H

#include <stdint.h>

/* RGB -> HSV, exact: hue in turn16 (real-valued, in [0, 65536)), saturation
 * 255 (max - min) / max, value max. Grey: hue 0, saturation 0. */
void ref_rgb_to_hsv(int r, int g, int b, double *hue_turn16, double *sat, double *val);

/* acos(1 - 2 N) in turn16 (0..32768) for N in [0, 1]. */
double ref_acos_half_turn16(double n);

/* g(x) = x / (1 + x) */
double ref_height_g(double x);

#endif
