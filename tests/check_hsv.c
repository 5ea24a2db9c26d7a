/* HSV: exhaustive sweep against the double reference, rows, classification. */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../libfringe/src/internal.h"
#include "common/ref.h"

struct hsv_tally {
	long hh[7], sh[5], n;
	int worst_h, worst_s;
};

static void hsv_check_one(struct hsv_tally *t, int r, int g, int b)
{
	uint16_t h;
	uint8_t s, v;
	double rh, rs, rv;
	int dh, ds;

	fringe_rgb_to_hsv((uint8_t)r, (uint8_t)g, (uint8_t)b, &h, &s, &v);
	ref_rgb_to_hsv(r, g, b, &rh, &rs, &rv);
	if (v != (int)rv)
		ck_abort_msg("value of %d %d %d", r, g, b);
	/* hue error as a circular difference to the exact (real) value, rounded */
	rv = (double)h - rh;
	rv = rv > 32768 ? rv - 65536 : rv < -32768 ? rv + 65536 : rv;
	dh = (int)floor(rv + 0.5);
	ds = (int)s - (int)floor(rs + 0.5);
	if (abs(dh) > abs(t->worst_h))
		t->worst_h = dh;
	if (abs(ds) > abs(t->worst_s))
		t->worst_s = ds;
	t->hh[dh + 3 < 0 ? 0 : dh + 3 > 6 ? 6 : dh + 3]++;
	t->sh[ds + 2 < 0 ? 0 : ds + 2 > 4 ? 4 : ds + 2]++;
	if (rs == 0)
		ck_assert_int_eq(h, 0);
	t->n++;
}

START_TEST(test_hsv_exhaustive)
{
	struct hsv_tally t;
	/* Every colour (0.3 s native, a few s under qemu). FRINGE_QUICK=1 (valgrind):
	 * every 5th level of each channel (0, 5, .., 255: 52^3 colours) plus the
	 * whole hue circle at full saturation and at three values (every hue the
	 * 8-bit RGB cube has on its rim), so all hues are still covered. */
	const char *quick = getenv("FRINGE_QUICK");
	int r, g, b, step = quick && *quick && *quick != '0' ? 5 : 1;

	memset(&t, 0, sizeof t);
	for (r = 0; r < 256; r += step)
		for (g = 0; g < 256; g += step)
			for (b = 0; b < 256; b += step)
				hsv_check_one(&t, r, g, b);
	if (step > 1) {
		static const int vmax[3] = {255, 128, 37};
		int vi, m;
		for (vi = 0; vi < 3; vi++)
			for (m = 0; m <= vmax[vi]; m++) { /* the six rising and falling edges of the rim */
				const int V = vmax[vi];
				hsv_check_one(&t, V, m, 0);
				hsv_check_one(&t, m, V, 0);
				hsv_check_one(&t, 0, V, m);
				hsv_check_one(&t, 0, m, V);
				hsv_check_one(&t, m, 0, V);
				hsv_check_one(&t, V, 0, m);
			}
	}
	printf("hsv sweep (step %d%s, %ld colours): hue error (turn16, vs exact) histogram:\n", step,
	       step > 1 ? " + the hue rim" : "", t.n);
	for (r = 0; r < 7; r++)
		printf("  %+d: %ld\n", r - 3, t.hh[r]);
	printf("  saturation error (vs round(255 d / max)): -1: %ld  0: %ld  +1: %ld  (|err| > 1: %ld)\n", t.sh[1],
	       t.sh[2], t.sh[3], t.sh[0] + t.sh[4]);
	/* the hue is the exact value rounded, off by at most one turn16 (0.0055 degree) */
	ck_assert_int_le(abs(t.worst_h), 1);
	ck_assert_int_le(abs(t.worst_s), 1);
	ck_assert_int_eq(t.hh[0] + t.hh[6], 0);
}
END_TEST

START_TEST(test_hsv_known)
{
	static const struct {
		uint8_t r, g, b;
		uint16_t h;
		uint8_t s, v;
	} k[] = {
		{255, 0, 0, 0, 255, 255},      {0, 255, 0, 21845, 255, 255}, {0, 0, 255, 43691, 255, 255},
		{255, 255, 0, 10923, 255, 255}, {0, 255, 255, 32768, 255, 255}, {255, 0, 255, 54613, 255, 255},
		{0, 0, 0, 0, 0, 0},            {255, 255, 255, 0, 0, 255},     {128, 128, 128, 0, 0, 128},
		{255, 0, 1, 65493, 255, 255},  {1, 0, 0, 0, 255, 1},
	};
	size_t i;

	for (i = 0; i < sizeof(k) / sizeof(k[0]); i++) {
		uint16_t h;
		uint8_t s, v;

		fringe_rgb_to_hsv(k[i].r, k[i].g, k[i].b, &h, &s, &v);
		ck_assert_msg(h == k[i].h && s == k[i].s && v == k[i].v, "%u %u %u -> %u %u %u", k[i].r, k[i].g,
			      k[i].b, h, s, v);
	}
	fringe_rgb_to_hsv(1, 2, 3, NULL, NULL, NULL); /* NULL outputs allowed */
}
END_TEST

START_TEST(test_hsv_row)
{
	/* odd counts, RGB and BGR, NULL planes, guard bytes after each output */
	uint8_t src[3 * 37 + 16];
	uint16_t h[37 + 8], h2[37 + 8];
	uint8_t s[37 + 8], v[37 + 8];
	uint32_t n, i;

	for (i = 0; i < sizeof(src); i++)
		src[i] = (uint8_t)(i * 97 + 13);
	for (n = 0; n <= 37; n += 1 + n / 4) {
		memset(h, 0xEE, sizeof(h));
		memset(s, 0xEE, sizeof(s));
		memset(v, 0xEE, sizeof(v));
		ck_assert_int_eq(fringe_rgb_to_hsv_row(src, FRINGE_FMT_RGB888, n, h, s, v), 0);
		for (i = 0; i < n; i++) {
			uint16_t hh;
			uint8_t ss, vv;

			fringe_rgb_to_hsv(src[3 * i], src[3 * i + 1], src[3 * i + 2], &hh, &ss, &vv);
			ck_assert(h[i] == hh && s[i] == ss && v[i] == vv);
		}
		for (i = n; i < n + 8; i++)
			ck_assert(h[i] == 0xEEEE && s[i] == 0xEE && v[i] == 0xEE);
		/* BGR reads the same bytes with R and B swapped */
		ck_assert_int_eq(fringe_rgb_to_hsv_row(src, FRINGE_FMT_BGR888, n, h2, NULL, NULL), 0);
		for (i = 0; i < n; i++) {
			uint16_t hh;

			fringe_rgb_to_hsv(src[3 * i + 2], src[3 * i + 1], src[3 * i], &hh, NULL, NULL);
			ck_assert_int_eq(h2[i], hh);
		}
	}
	ck_assert_int_eq(fringe_rgb_to_hsv_row(NULL, FRINGE_FMT_RGB888, 1, h, s, v), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_rgb_to_hsv_row(src, FRINGE_FMT_GREY8, 1, h, s, v), FRINGE_ERR_FORMAT);
	ck_assert_int_eq(fringe_rgb_to_hsv_row(src, 99, 1, h, s, v), FRINGE_ERR_FORMAT);
}
END_TEST

START_TEST(test_classify)
{
	struct fringe_classify_config cfg = {0};
	uint16_t h[8] = {0, 21845, 43691, 10923 + 100, 60000, 0, 21845, 5000};
	uint8_t s[8] = {255, 255, 255, 255, 255, 10, 255, 200};
	uint8_t v[8] = {200, 200, 200, 200, 200, 200, 5, 200};
	uint8_t code[9];

	code[8] = 0x77;
	ck_assert_int_eq(fringe_classify_row(&cfg, h, s, v, 8, code), 0);
	ck_assert_int_eq(code[0], 0);
	ck_assert_int_eq(code[1], 1);
	ck_assert_int_eq(code[2], 2);
	ck_assert_int_eq(code[3], 1);                   /* just past yellow: nearer green */
	ck_assert_int_eq(code[4], 0);                   /* 60000 wraps to near red */
	ck_assert_int_eq(code[5], FRINGE_CODE_UNKNOWN); /* saturation below 40 */
	ck_assert_int_eq(code[6], FRINGE_CODE_UNKNOWN); /* value below 24 */
	ck_assert_int_eq(code[7], 0);
	ck_assert_int_eq(code[8], 0x77);
	/* explicit centres and a tight distance */
	cfg.k = 4;
	cfg.centre_turn16[0] = 1000;
	cfg.centre_turn16[1] = 20000;
	cfg.centre_turn16[2] = 42000;
	cfg.centre_turn16[3] = 54613;
	cfg.max_dist_turn16 = 2000;
	ck_assert_int_eq(fringe_classify_row(&cfg, h, s, v, 8, code), 0);
	ck_assert_int_eq(code[0], 0);
	ck_assert_int_eq(code[1], 1);
	ck_assert_int_eq(code[2], 2);
	ck_assert_int_eq(code[3], FRINGE_CODE_UNKNOWN);
	ck_assert_int_eq(code[4], FRINGE_CODE_UNKNOWN); /* 60000 is 5387 from magenta */
	ck_assert_int_eq(code[7], FRINGE_CODE_UNKNOWN);
	cfg.k = 7;
	ck_assert_int_eq(fringe_classify_row(&cfg, h, s, v, 8, code), FRINGE_ERR_INVAL);
	cfg.k = 2;
	cfg.centre_turn16[1] = cfg.centre_turn16[0];
	ck_assert_int_eq(fringe_classify_row(&cfg, h, s, v, 8, code), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_classify_row(&cfg, NULL, s, v, 8, code), FRINGE_ERR_INVAL);
}
END_TEST

START_TEST(test_common)
{
	int codes[] = {FRINGE_OK, FRINGE_ERR_INVAL, FRINGE_ERR_NOMEM, FRINGE_ERR_RANGE, FRINGE_ERR_FORMAT,
		       FRINGE_ERR_CORRUPT, FRINGE_ERR_NOFRINGE};
	size_t i, j;

	for (i = 0; i < sizeof(codes) / sizeof(codes[0]); i++) {
		ck_assert_ptr_nonnull(fringe_strerror(codes[i]));
		for (j = 0; j < i; j++)
			ck_assert_str_ne(fringe_strerror(codes[i]), fringe_strerror(codes[j]));
	}
	ck_assert_str_eq(fringe_strerror(12345), "unknown error");
	ck_assert_uint_eq(fringe_version(), FRINGE_VERSION);
	ck_assert_uint_eq(FRINGE_VERSION >> 16, FRINGE_VERSION_MAJOR);
	/* the paths themselves: check_simd.c */
	ck_assert_str_eq(fringe_simd_arch(), fringe_simd_name(FRINGE_SIMD_AUTO));
	ck_assert_str_eq(fringe_simd_name(FRINGE_SIMD_C), "c");
	ck_assert_uint_le(fringe__table_bytes(), 64 * 1024);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("hsv");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_hsv_exhaustive);
	tcase_add_test(tc, test_hsv_known);
	tcase_add_test(tc, test_hsv_row);
	tcase_add_test(tc, test_classify);
	tcase_add_test(tc, test_common);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
