#define _POSIX_C_SOURCE 200809L
#include "common/ref.h"

#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void ref_rgb_to_hsv(int r, int g, int b, double *hue_turn16, double *sat, double *val)
{
	int mx = r > g ? (r > b ? r : b) : (g > b ? g : b);
	int mn = r < g ? (r < b ? r : b) : (g < b ? g : b);
	double d = mx - mn, h;

	*val = mx;
	*sat = mx ? 255.0 * d / mx : 0.0;
	if (d == 0) {
		*hue_turn16 = 0;
		return;
	}
	if (mx == r)
		h = (g - b) / d;
	else if (mx == g)
		h = 2.0 + (b - r) / d;
	else
		h = 4.0 + (r - g) / d;
	h = h / 6.0 * 65536.0;
	if (h < 0)
		h += 65536.0;
	*hue_turn16 = h;
}

double ref_acos_half_turn16(double n)
{
	return acos(1.0 - 2.0 * n) / (2.0 * M_PI) * 65536.0;
}

double ref_height_g(double x)
{
	return x / (1.0 + x);
}
