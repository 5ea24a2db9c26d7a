#define _POSIX_C_SOURCE 200809L
#include "common/synth.h"

#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdlib.h>
#include <string.h>

void synth_rng_seed(struct synth_rng *r, uint64_t seed)
{
	r->s = seed * 0x9E3779B97F4A7C15ull + 1;
}

uint64_t synth_rng_u64(struct synth_rng *r)
{
	/* splitmix64 */
	uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);

	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	return z ^ (z >> 31);
}

double synth_rng_uniform(struct synth_rng *r)
{
	return (double)(synth_rng_u64(r) >> 11) / 9007199254740992.0;
}

double synth_rng_normal(struct synth_rng *r)
{
	double u = synth_rng_uniform(r), v = synth_rng_uniform(r);

	return sqrt(-2.0 * log(1.0 - u)) * cos(2.0 * M_PI * v);
}

void synth_edges(double *edge, uint32_t len, double offset, double scale, double chirp)
{
	uint32_t u;

	for (u = 0; u <= len; u++)
		edge[u] = offset + scale * u + chirp * (double)u * u;
}

void synth_truth(const double *edge, uint32_t len, double period, double *truth)
{
	uint32_t u;

	for (u = 0; u < len; u++)
		truth[u] = (isnan(edge[u]) || isnan(edge[u + 1])) ? NAN : (edge[u] + edge[u + 1]) / 2.0 / period;
}

void synth_line(const struct synth_cam *cam, const uint8_t *profile, uint32_t plen, const double *edge,
		const double *albedo, const double (*colour_override)[3], uint32_t len, struct synth_rng *rng,
		uint8_t *out, size_t step, uint32_t format)
{
	double *I = calloc(3u * len, sizeof(double)), *B = calloc(3u * len, sizeof(double));
	double gamma = cam->gamma > 0 ? cam->gamma : 1.0, gain = cam->gain > 0 ? cam->gain : 180.0;
	double ambient = cam->ambient == 0 ? 30.0 : cam->ambient < 0 ? 0.0 : cam->ambient;
	double lut[256];
	int ss = 1, identity = 1, c, p, t, rad;
	uint32_t u;

	for (c = 0; c < 3; c++)
		for (p = 0; p < 3; p++)
			if (cam->crosstalk[c][p] != 0)
				identity = 0;
	for (u = 0; u < 256; u++)
		lut[u] = pow(u / 255.0, gamma);
	for (u = 0; u < len; u++) {
		double acc[3] = {0, 0, 0};

		if (isnan(edge[u]) || isnan(edge[u + 1]))
			continue;
		/* exact box integral of the projector's staircase over the footprint */
		{
			double e0 = edge[u] < edge[u + 1] ? edge[u] : edge[u + 1];
			double e1 = edge[u] < edge[u + 1] ? edge[u + 1] : edge[u];
			long x0 = (long)floor(e0), x1 = (long)floor(e1), x;

			for (x = x0; x <= x1; x++) {
				double lo = x > e0 ? (double)x : e0, hi = x + 1 < e1 ? (double)(x + 1) : e1, v[3];

				if (hi <= lo || x < 0 || x >= (long)plen)
					continue;
				for (p = 0; p < 3; p++)
					v[p] = lut[profile[3 * x + p]] * (hi - lo);
				for (c = 0; c < 3; c++) {
					if (identity) {
						acc[c] += v[c];
					} else {
						for (p = 0; p < 3; p++)
							acc[c] += cam->crosstalk[c][p] * v[p];
					}
				}
			}
			ss = 1;
			if (e1 > e0)
				for (c = 0; c < 3; c++)
					acc[c] /= (e1 - e0);
		}
		for (c = 0; c < 3; c++)
			I[3 * u + c] = acc[c] / ss;
	}
	if (cam->blur > 0) {
		rad = (int)ceil(3 * cam->blur);
		for (u = 0; u < len; u++)
			for (c = 0; c < 3; c++) {
				double acc = 0, wsum = 0;

				for (t = -rad; t <= rad; t++) {
					long q = (long)u + t;
					double w = exp(-0.5 * t * t / (cam->blur * cam->blur));

					q = q < 0 ? 0 : q >= (long)len ? (long)len - 1 : q;
					acc += w * I[3 * q + c];
					wsum += w;
				}
				B[3 * u + c] = acc / wsum;
			}
	} else {
		memcpy(B, I, 3u * len * sizeof(double));
	}
	for (u = 0; u < len; u++) {
		uint8_t *o = out + u * step;

		for (c = 0; c < 3; c++) {
			double a = albedo ? albedo[u] : 1.0, f = colour_override ? colour_override[u][c] : 1.0;
			double dn = gain * a * f * B[3 * u + c] + ambient;
			int q;

			if (cam->noise > 0)
				dn += cam->noise * synth_rng_normal(rng);
			q = (int)floor(dn + 0.5);
			q = q < 0 ? 0 : q > 255 ? 255 : q;
			o[format == FRINGE_FMT_BGR888 ? 2 - c : c] = (uint8_t)q;
		}
	}
	free(I);
	free(B);
}

void synth_score_add(struct synth_score *s, const uint32_t *phase_q16, const uint8_t *flags, const double *truth,
		     uint32_t len, size_t step, double *sum2)
{
	uint32_t u;

	for (u = 0; u < len; u++) {
		double t = truth[u], e;

		if (isnan(t))
			continue;
		s->pixels++;
		if (!(flags[u * step] & FRINGE_PX_VALID))
			continue;
		s->valid++;
		e = phase_q16[u * step] / 65536.0 - t;
		if (fabs(e) > 0.5) {
			s->wrong++;
			continue;
		}
		e *= 2 * M_PI;
		*sum2 += e * e;
		s->mean_rad += e;
		if (fabs(e) > s->max_rad)
			s->max_rad = fabs(e);
	}
}

void synth_score_finish(struct synth_score *s, double sum2, double sum)
{
	uint32_t n = s->valid - s->wrong;

	(void)sum;
	s->rms_rad = n ? sqrt(sum2 / n) : 0;
	s->mean_rad = n ? s->mean_rad / n : 0;
}
