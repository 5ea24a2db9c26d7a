/* Row analysis: arccos table, raised cosine, Gaussian kernel, extrema,
 * and the measured phase error of the three demodulation methods. */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../libfringe/src/internal.h"
#include "common/frame.h"
#include "common/ref.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

START_TEST(test_acos_every_input)
{
	uint32_t n, prev = 0, worst_n = 0;
	double worst = 0, worst_end = 0;

	for (n = 0; n <= 32768; n++) {
		uint32_t a = fringe__acos_half_turn16(n);
		double e = a - ref_acos_half_turn16(n / 32768.0);

		ck_assert_uint_ge(a, prev); /* monotonic */
		prev = a;
		if (fabs(e) > worst) {
			worst = fabs(e);
			worst_n = n;
		}
		if ((n < 512 || n > 32768 - 512) && fabs(e) > worst_end)
			worst_end = fabs(e);
	}
	printf("acos: max |error| %.3f turn16 (%.2e rad) at N = %u / 32768; within 1/64 of 0 and 1: %.3f\n", worst,
	       worst * 2 * M_PI / 65536, worst_n, worst_end);
	ck_assert_double_le(worst, 1.25); /* interpolation error peaks just above the fine table */
	for (n = 0; n < FRINGE__ACOS_FINE_N; n++) /* the fine table is exact up to rounding */
		ck_assert_double_le(fabs(fringe__acos_half_turn16(n) - ref_acos_half_turn16(n / 32768.0)), 0.5);
	ck_assert_uint_eq(fringe__acos_half_turn16(0), 0);
	ck_assert_uint_eq(fringe__acos_half_turn16(16384), 16384);
	ck_assert_uint_eq(fringe__acos_half_turn16(32768), 32768);
	ck_assert_uint_eq(fringe__acos_half_turn16(40000), 32768); /* clamped */
	/* first steps: acos(1 - 2N) ~ 2 sqrt(N) */
	ck_assert_uint_eq(fringe__acos_half_turn16(1), (uint32_t)floor(ref_acos_half_turn16(1 / 32768.0) + 0.5));
	ck_assert_uint_eq(fringe__acos_half_turn16(32767),
			  (uint32_t)floor(ref_acos_half_turn16(32767 / 32768.0) + 0.5));
}
END_TEST

START_TEST(test_rcos)
{
	uint32_t t;
	double worst = 0;

	for (t = 0; t < 65536; t++) {
		double e = fringe__rcos_q15_of_turn16(t) - (1 - cos(2 * M_PI * t / 65536.0)) / 2 * 32768;

		worst = fabs(e) > worst ? fabs(e) : worst;
	}
	ck_assert_double_le(worst, 1.05);
}
END_TEST

START_TEST(test_gauss_kernel)
{
	uint16_t k[FRINGE_MAX_TAPS];
	uint32_t sigmas[] = {0, 1 << 13, 1 << 14, 1 << 16, 157286 /* 2.4 px */, 10u << 16, 100u << 16};
	size_t i;

	for (i = 0; i < sizeof(sigmas) / sizeof(sigmas[0]); i++) {
		uint32_t taps = fringe__gauss_kernel(sigmas[i], k), t, sum = 0;
		double sg = sigmas[i] / 65536.0;

		ck_assert_uint_eq(taps & 1, 1);
		ck_assert_uint_le(taps, FRINGE_MAX_TAPS);
		for (t = 0; t < taps; t++) {
			sum += k[t];
			ck_assert_uint_eq(k[t], k[taps - 1 - t]);
			if (t > 0 && t <= taps / 2)
				ck_assert_uint_ge(k[t], k[t - 1]);
		}
		ck_assert_uint_eq(sum, 32768);
		if (taps > 1 && taps < FRINGE_MAX_TAPS) {
			/* against the normalised continuous Gaussian */
			double tot = 0;
			int r = (int)taps / 2, u;

			for (u = -r; u <= r; u++) /* the table ends at 4 sigma */
				tot += abs(u) < 4 * sg ? exp(-0.5 * u * u / (sg * sg)) : 0;
			for (u = -r; u <= r; u++) {
				double want = 32768 * exp(-0.5 * u * u / (sg * sg)) / tot;

				if (abs(u) >= 4 * sg)
					want = 0;
				ck_assert_double_le(fabs(k[u + r] - want), 4.0);
			}
		}
	}
}
END_TEST

START_TEST(test_filter_constant_and_extrema)
{
	uint16_t k[FRINGE_MAX_TAPS], vf[400];
	uint32_t acc[400];
	uint8_t pad[400 + FRINGE_MAX_TAPS];
	int32_t pos[401];
	uint16_t val[401];
	uint8_t mx[401];
	uint32_t taps = fringe__gauss_kernel(157286, k), r = taps / 2, j, n, i;

	memset(pad, 77, sizeof(pad));
	fringe__filter_q8(pad, 300, k, taps, acc, vf);
	for (j = 0; j < 300; j++)
		ck_assert_uint_eq(vf[j], 77 << 8);
	ck_assert_uint_eq(fringe__extrema(vf, 300, 8 << 8, 20 << 16, pos, val, mx), 0); /* flat: none */
	/* a sinusoid of period 20 px with peaks at 10.3 + 20 i: extrema within 0.05 px and 0.3 DN */
	for (j = 0; j < 400; j++)
		pad[r + j] = (uint8_t)floor(120 + 80 * cos(2 * M_PI * (j - 10.3) / 20.0) + 0.5);
	for (j = 0; j < r; j++) {
		pad[j] = pad[r];
		pad[r + 400 + j] = pad[r + 399];
	}
	fringe__filter_q8(pad, 400, k, taps, acc, vf);
	n = fringe__extrema(vf, 400, 8 << 8, 20 << 16, pos, val, mx);
	ck_assert_uint_ge(n, 38);
	for (i = 0; i < n; i++) {
		double want = 10.3 + (mx[i] ? 0 : 10), p = pos[i] / 256.0;

		ck_assert_uint_eq(mx[i], (i & 1) == (mx[0] ? 0u : 1u)); /* alternating */
		ck_assert_double_le(fabs(fmod(p - want + 100, 20.0) < 10 ? fmod(p - want + 100, 20.0)
									  : 20 - fmod(p - want + 100, 20.0)),
				    0.05);
	}
	/* a plateau (clipped peak) is located at its middle */
	memset(vf, 0, sizeof(vf));
	for (j = 0; j < 100; j++)
		vf[j] = (uint16_t)(j < 40 ? j * 400 : j < 50 ? 16000 : j < 90 ? 16000 - (j - 49) * 400 : 0);
	n = fringe__extrema(vf, 100, 8 << 8, 0, pos, val, mx);
	ck_assert_uint_ge(n, 1);
	ck_assert(mx[0] == 1 && pos[0] == (int32_t)((40 + 49) * 128));
}
END_TEST

/* --- measurement ------------------------------------------------------- */

enum scene { PLANE, CURVED, WAVY };

static void wavy(uint32_t row, uint32_t len, double *edge, double *al, double (*ov)[3], void *u)
{
	uint32_t i;

	(void)row, (void)al, (void)ov, (void)u;
	for (i = 0; i <= len; i++)
		edge[i] += 2.0 * sin(2 * M_PI * i / 60.0); /* local scale 0.8 +- 0.21 */
}

struct meas {
	double rms, max, cover;
	double nbin_rms[5]; /* by N: [0, .05) [.05, .25) [.25, .75) [.75, .95) [.95, 1] */
	uint32_t wrong;
};

static const struct fringe_pattern *pattern_1024(void)
{
	static struct fringe_pattern pat;
	struct fringe_pattern_config pc = {0};

	if (pat.count == 0) {
		pc.width = 1024;
		pc.height = 768;
		ck_assert_int_eq(fringe_pattern_init(&pat, &pc), 0);
	}
	return &pat;
}

static void measure(uint32_t method, enum scene sc, double noise, double gamma, uint32_t rows, struct meas *m)
{
	struct frame_spec sp = {0};
	struct frame f;
	struct frame_out fo;
	struct fringe_decode_config cfg;
	struct fringe_decoder dec;
	struct synth_score s;
	double s2[5] = {0};
	uint32_t c2[5] = {0}, i;

	sp.pat = pattern_1024();
	sp.width = 1280;
	sp.height = rows;
	sp.cam.blur = 0.7;
	sp.cam.noise = noise;
	sp.cam.gamma = gamma;
	if (sc == CURVED) {
		sp.scale = 0.94; /* camera period chirps from 17 to 24 px */
		sp.chirp = -0.0001066;
	} else if (sc == WAVY) {
		sp.damage = wavy;
	}
	frame_make(&f, &sp);
	frame_out_alloc(&fo, (size_t)f.width * f.height);
	frame_decode_config(&sp, &cfg);
	if (sc == CURVED)
		cfg.period_q16 = 20 << 16;
	cfg.demod = method;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ck_assert_int_ge(frame_decode(&dec, &f, &fo), 0);
	ck_assert(frame_out_guards_ok(&fo));
	frame_score(&f, &fo, 0, f.height, &s);
	m->rms = s.rms_rad;
	m->max = s.max_rad;
	m->cover = (double)s.valid / s.pixels;
	m->wrong = s.wrong;
	for (i = 0; i < f.width * f.height; i++) {
		double t = f.truth[i], e, n;
		int b;

		if (isnan(t) || !(fo.o.flags[i] & FRINGE_PX_VALID))
			continue;
		e = (fo.o.phase_q16[i] / 65536.0 - t) * 2 * M_PI;
		n = fo.o.norm_q15[i] / 32768.0;
		b = n < 0.05 ? 0 : n < 0.25 ? 1 : n < 0.75 ? 2 : n < 0.95 ? 3 : 4;
		s2[b] += e * e;
		c2[b]++;
	}
	for (i = 0; i < 5; i++)
		m->nbin_rms[i] = c2[i] ? sqrt(s2[i] / c2[i]) : 0;
	frame_out_free(&fo);
	frame_free(&f);
}

static const char *method_name[] = {"default", "acos", "extrema", "linear", "thesis"};

START_TEST(test_measure_methods)
{
	static const double noises[] = {0, 1, 2, 5}, gammas[] = {1.0, 2.2};
	static const char *scene_name[] = {"plane", "curved", "wavy"};
	const char *env = getenv("FRINGE_MEASURE");
	int full = env && *env && strcmp(env, "0");
	uint32_t rows = full ? 64 : 12, meth, sc, ni, gi;
	struct meas m[5];

	printf("demod measurement (%u rows x 1280 px; rms/max rad; FRINGE_MEASURE=1 for all scenes and 64 rows)\n",
	       rows);
	for (sc = PLANE; sc <= (full ? WAVY : PLANE); sc++)
		for (gi = 0; gi < 2; gi++)
			for (ni = 0; ni < 4; ni++) {
				if (!full && (ni == 1 || ni == 3))
					continue;
				printf("  %-6s gamma %.1f sigma %.0f DN:", scene_name[sc], gammas[gi], noises[ni]);
				for (meth = FRINGE_DEMOD_ACOS; meth <= FRINGE_DEMOD_THESIS; meth++) {
					measure(meth, (enum scene)sc, noises[ni], gammas[gi], rows, &m[meth]);
					printf("  %s %.4f/%.3f", method_name[meth], m[meth].rms, m[meth].max);
					ck_assert_uint_eq(m[meth].wrong, 0);
					ck_assert_double_ge(m[meth].cover, 0.97);
				}
				printf("\n");
				if (sc != PLANE || full)
					continue; /* the bounds below are for the 12-row default run */
				/* measured bounds (12 rows; about 1.4x the measured values, to catch regressions) */
				if (gi == 0 && ni == 0) {
					ck_assert_double_le(m[FRINGE_DEMOD_ACOS].rms, 0.0032);
					ck_assert_double_le(m[FRINGE_DEMOD_ACOS].max, 0.028);
					ck_assert_double_le(m[FRINGE_DEMOD_EXTREMA].rms, 0.0057);
					ck_assert_double_le(m[FRINGE_DEMOD_EXTREMA].max, 0.04);
					ck_assert_double_le(m[FRINGE_DEMOD_LINEAR].rms, 0.0056);
					ck_assert_double_le(m[FRINGE_DEMOD_LINEAR].max, 0.042);
					/* the default's fitted extremum values against the thesis's
					   sampled ones: the gain near the extrema (docs/method.md §3.6) */
					ck_assert_double_le(m[FRINGE_DEMOD_ACOS].rms, m[FRINGE_DEMOD_THESIS].rms);
				}
				if (gi == 0 && ni == 2) {
					ck_assert_double_le(m[FRINGE_DEMOD_ACOS].rms, 0.0135);
					ck_assert_double_le(m[FRINGE_DEMOD_ACOS].max, 0.06);
					ck_assert_double_le(m[FRINGE_DEMOD_EXTREMA].rms, 0.014);
					ck_assert_double_le(m[FRINGE_DEMOD_EXTREMA].max, 0.068);
					ck_assert_double_le(m[FRINGE_DEMOD_LINEAR].rms, 0.0126);
					ck_assert_double_le(m[FRINGE_DEMOD_LINEAR].max, 0.072);
				}
				if (gi == 1) {
					/* uncompensated gamma bends arccos, not the position-only phase */
					ck_assert_double_ge(m[FRINGE_DEMOD_ACOS].rms, 0.1);
					ck_assert_double_le(m[FRINGE_DEMOD_LINEAR].rms, ni ? 0.015 : 0.0042);
				}
			}
	/* error against N at sigma 2 DN, plane, no gamma */
	printf("  rms by N (plane, sigma 2): N in [0,.05) [.05,.25) [.25,.75) [.75,.95) [.95,1]\n");
	for (meth = FRINGE_DEMOD_ACOS; meth <= FRINGE_DEMOD_LINEAR; meth++) {
		measure(meth, PLANE, 2, 1, rows, &m[meth]);
		printf("    %-8s %.4f %.4f %.4f %.4f %.4f\n", method_name[meth], m[meth].nbin_rms[0],
		       m[meth].nbin_rms[1], m[meth].nbin_rms[2], m[meth].nbin_rms[3], m[meth].nbin_rms[4]);
	}
	/* with sinusoid-fitted extremum values and the low-pass filter, arccos's
	 * error stays flat up to the extrema (a regression there shows here) */
	ck_assert_double_le(m[FRINGE_DEMOD_ACOS].nbin_rms[4], 1.3 * m[FRINGE_DEMOD_ACOS].nbin_rms[2]);
	ck_assert_double_le(m[FRINGE_DEMOD_ACOS].nbin_rms[0], 1.3 * m[FRINGE_DEMOD_ACOS].nbin_rms[2]);
	/* on a curved (wavy) surface the position-only phase fails, arccos holds */
	measure(FRINGE_DEMOD_ACOS, WAVY, 2, 1, rows, &m[1]);
	measure(FRINGE_DEMOD_LINEAR, WAVY, 2, 1, rows, &m[3]);
	printf("  wavy, sigma 2: acos %.4f/%.3f  linear %.4f/%.3f\n", m[1].rms, m[1].max, m[3].rms, m[3].max);
	ck_assert_double_lt(m[1].rms, 0.75 * m[3].rms);
	ck_assert_double_le(m[1].rms, 0.075);
	/* DEFAULT is the measured choice */
	measure(FRINGE_DEMOD_DEFAULT, PLANE, 2, 1, rows, &m[0]);
	measure(fringe__demod_default(), PLANE, 2, 1, rows, &m[2]);
	ck_assert_double_eq(m[0].rms, m[2].rms);
	ck_assert_uint_eq(fringe__demod_default(), FRINGE_DEMOD_ACOS);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("demod");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, test_acos_every_input);
	tcase_add_test(tc, test_rcos);
	tcase_add_test(tc, test_gauss_kernel);
	tcase_add_test(tc, test_filter_constant_and_extrema);
	tcase_add_test(tc, test_measure_methods);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
