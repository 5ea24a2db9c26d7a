/* Phase to height: the g table, the model -> pixel parameters, rows. */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../libfringe/src/internal.h"
#include "common/ref.h"

START_TEST(test_g_table)
{
	int64_t x;
	double worst = 0;

	for (x = -(1 << 29); x < ((int64_t)3 << 29); x += 4099) {
		double e = fringe_height_g_q30((int32_t)x) / 1073741824.0 - ref_height_g(x / 1073741824.0);

		worst = fabs(e) > worst ? fabs(e) : worst;
	}
	printf("height g: max |error| %.2e (at m = 600 mm: %.2f um)\n", worst, worst * 600000);
	ck_assert_double_le(worst, 6e-7);
	/* clamping at the ends */
	ck_assert_int_eq(fringe_height_g_q30(-(1 << 30)), -(1 << 30));
	ck_assert_int_eq(fringe_height_g_q30(INT32_MAX), fringe_height_g_q30((int32_t)(((int64_t)3 << 29) - 1)) + 0 * 1);
	ck_assert_int_eq(fringe_height_g_q30(0), 0);
}
END_TEST

START_TEST(test_from_model)
{
	struct fringe_height_px px;

	ck_assert_int_eq(fringe_height_px_from_model(1.0 / 600, 0.5, 1 << 16, &px), 0);
	ck_assert_int_eq(px.m_um, 600000);
	ck_assert_int_eq(px.s_q30, (int32_t)floor(1.0 / 600 / 0.5 * 1073741824.0 + 0.5));
	ck_assert_uint_eq(px.ref_phase_q16, 1 << 16);
	ck_assert_int_eq(fringe_height_px_from_model(0, 0.5, 0, &px), FRINGE_ERR_RANGE);
	ck_assert_int_eq(fringe_height_px_from_model(1, 0, 0, &px), FRINGE_ERR_RANGE);
	ck_assert_int_eq(fringe_height_px_from_model(NAN, 1, 0, &px), FRINGE_ERR_RANGE);
	ck_assert_int_eq(fringe_height_px_from_model(1, INFINITY, 0, &px), FRINGE_ERR_RANGE);
	ck_assert_int_eq(fringe_height_px_from_model(10, 1, 0, &px), FRINGE_ERR_RANGE); /* s = 10 does not fit 2.30 */
	ck_assert_int_eq(fringe_height_px_from_model(1e-9, 1e-9, 0, &px), FRINGE_ERR_RANGE); /* m too large */
	ck_assert_int_eq(fringe_height_px_from_model(1, 1, 0, NULL), FRINGE_ERR_INVAL);
}
END_TEST

static double bval(uint32_t i, double b)
{
	return i % 13 == 5 ? 0.003 : b * (1 + 0.001 * (i % 7)); /* some pixels steep enough to clamp */
}

START_TEST(test_rows)
{
	enum { WD = 33, HT = 5 };
	struct fringe_height_px px[WD * HT];
	struct fringe_height_map map = {WD, HT, px, 0, 0};
	uint32_t phase[WD * HT];
	uint8_t flags[WD * HT + 8];
	int32_t h[WD * HT + 8];
	double a = 1.0 / 600, b = 0.8, worst = 0;
	int32_t n;
	uint32_t i, expect = 0, clamped = 0;

	memset(h, 0x5A, sizeof(h));
	memset(flags + WD * HT, 0xA5, 8);
	for (i = 0; i < WD * HT; i++) {
		double d = -1.5 + 6.0 * i / (WD * HT); /* fringes of phase difference */

		ck_assert_int_eq(fringe_height_px_from_model(a, bval(i, b), (20u + i % 5) << 16, &px[i]), 0);
		phase[i] = (uint32_t)((int64_t)px[i].ref_phase_q16 + (int64_t)floor(d * 65536));
		flags[i] = i % 11 == 3 ? 0 : FRINGE_PX_VALID;
	}
	phase[7] = FRINGE_PHASE_INVALID;
	px[8].ref_phase_q16 = FRINGE_PHASE_INVALID;
	n = fringe_height_rows(&map, phase, flags, 0, HT, h);
	for (i = 0; i < WD * HT; i++) {
		double d = ((int64_t)phase[i] - (int64_t)px[i].ref_phase_q16) / 65536.0;
		double bb = bval(i, b), x = a / bb * d, want = 1000.0 / (a + bb / d);

		if (i % 11 == 3 || i == 7 || i == 8) {
			ck_assert_int_eq(h[i], FRINGE_HEIGHT_INVALID);
			continue;
		}
		if (x < -0.5 || x >= 1.5) {
			ck_assert(flags[i] & FRINGE_PX_RANGE);
			ck_assert(!(flags[i] & FRINGE_PX_VALID));
			ck_assert_int_eq(h[i], FRINGE_HEIGHT_INVALID); /* flagged: no height written */
			clamped++;
			continue;
		}
		expect++;
		ck_assert(flags[i] & FRINGE_PX_VALID);
		worst = fabs(h[i] - want) > worst ? fabs(h[i] - want) : worst;
	}
	printf("height rows: %d valid, max |error| %.2f um against 1 / (a + b / d)\n", n, worst);
	ck_assert_int_eq(n, (int32_t)expect);
	ck_assert_uint_ge(clamped, 3);
	ck_assert_double_le(worst, 1.0);
	for (i = WD * HT; i < WD * HT + 8; i++) {
		ck_assert_int_eq(h[i], 0x5A5A5A5A);
		ck_assert_uint_eq(flags[i], 0xA5);
	}
	/* without flags: every finite phase is used, clamped ones are invalid */
	n = fringe_height_rows(&map, phase, NULL, 1, 3, h);
	ck_assert_int_ge(n, 1);
	ck_assert_int_eq(fringe_height_rows(&map, phase, NULL, 3, 6, h), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_height_rows(NULL, phase, NULL, 0, 1, h), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_height_rows(&map, phase, flags, 2, 2, h), 0);
}
END_TEST

/* The measurement volume: heights outside [zmin, zmax] are flagged RANGE and
 * not written; inside, the same heights as without a volume. */
START_TEST(test_volume)
{
	enum { N = 64 };
	struct fringe_height_px px[N];
	struct fringe_height_map map = {N, 1, px, -5000, 50000};
	uint32_t phase[N];
	uint8_t flags[N], flags_free[N];
	int32_t h[N], h_free[N];
	int32_t n, n_free;
	uint32_t i, inside = 0, outside = 0;

	for (i = 0; i < N; i++) {
		double d = -1.0 + 10.0 * i / N; /* fringes: heights from about -10 to 78 mm */

		ck_assert_int_eq(fringe_height_px_from_model(1.0 / 600, 0.1, 20u << 16, &px[i]), 0);
		phase[i] = (uint32_t)((int64_t)px[i].ref_phase_q16 + (int64_t)floor(d * 65536));
		flags[i] = flags_free[i] = FRINGE_PX_VALID;
	}
	n = fringe_height_rows(&map, phase, flags, 0, 1, h);
	map.zmin_um = map.zmax_um = 0;
	n_free = fringe_height_rows(&map, phase, flags_free, 0, 1, h_free);
	ck_assert_int_eq(n_free, N);
	for (i = 0; i < N; i++) {
		if (h_free[i] >= -5000 && h_free[i] <= 50000) {
			inside++;
			ck_assert_int_eq(h[i], h_free[i]);
			ck_assert_uint_eq(flags[i], FRINGE_PX_VALID);
		} else {
			outside++;
			ck_assert_int_eq(h[i], FRINGE_HEIGHT_INVALID);
			ck_assert_uint_eq(flags[i], FRINGE_PX_RANGE);
		}
	}
	ck_assert_int_eq(n, (int32_t)inside);
	ck_assert_uint_ge(inside, 10);
	ck_assert_uint_ge(outside, 10);
	map.zmin_um = 1;
	ck_assert_int_eq(fringe_height_rows(&map, phase, flags, 0, 1, h), FRINGE_ERR_INVAL); /* zmin > zmax */
}
END_TEST

int main(void)
{
	Suite *s = suite_create("height");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_add_test(tc, test_g_table);
	tcase_add_test(tc, test_from_model);
	tcase_add_test(tc, test_rows);
	tcase_add_test(tc, test_volume);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
