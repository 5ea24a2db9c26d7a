/* De Bruijn sequences and the pattern description / renderer. */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../libfringe/src/internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static uint32_t ipow(uint32_t k, uint32_t n)
{
	uint32_t r = 1;

	while (n--)
		r *= k;
	return r;
}

START_TEST(test_debruijn_all_configs)
{
	static uint8_t seq[FRINGE_MAX_WINDOWS + FRINGE_MAX_N], seq2[FRINGE_MAX_WINDOWS + FRINGE_MAX_N];
	static uint8_t seen[FRINGE_MAX_WINDOWS];
	struct fringe_debruijn_config c;
	uint32_t k, n, nr, i, j, configs = 0;

	for (k = 2; k <= 6; k++)
		for (n = 2; n <= 5; n++)
			for (nr = 0; nr < 2; nr++) {
				int32_t len;
				uint32_t want = nr ? k * ipow(k - 1, n - 1) + n - 1 : ipow(k, n) + n - 1;

				c.k = (uint8_t)k;
				c.n = (uint8_t)n;
				c.no_repeat = nr;
				len = fringe_debruijn_max_length(&c);
				ck_assert_int_eq(len, (int32_t)want);
				ck_assert_int_eq(fringe_debruijn_generate(&c, seq, (uint32_t)len), len);
				memset(seen, 0, sizeof(seen));
				for (i = 0; i < (uint32_t)len; i++) {
					ck_assert_uint_lt(seq[i], k);
					if (nr && i)
						ck_assert_uint_ne(seq[i], seq[i - 1]);
				}
				/* every window of n occurs once: the sequence is complete */
				for (i = 0; i + n <= (uint32_t)len; i++) {
					uint32_t w = 0;

					for (j = 0; j < n; j++)
						w = w * k + seq[i + j];
					ck_assert_msg(!seen[w], "k %u n %u nr %u: window %u repeats", k, n, nr, w);
					seen[w] = 1;
				}
				/* deterministic, and a prefix is the same sequence */
				ck_assert_int_eq(fringe_debruijn_generate(&c, seq2, (uint32_t)len), len);
				ck_assert(!memcmp(seq, seq2, (size_t)len));
				j = (uint32_t)len < 7 ? (uint32_t)len : 7;
				ck_assert_int_eq(fringe_debruijn_generate(&c, seq2, j), (int32_t)j);
				ck_assert(!memcmp(seq, seq2, j));
				/* one more than the maximum is refused */
				ck_assert_int_eq(fringe_debruijn_generate(&c, seq2, (uint32_t)len + 1), FRINGE_ERR_RANGE);
				configs++;
			}
	ck_assert_uint_eq(configs, 40);
}
END_TEST

START_TEST(test_debruijn_rejects)
{
	struct fringe_debruijn_config c = {3, 4, false};
	uint8_t seq[8];

	ck_assert_int_eq(fringe_debruijn_generate(&c, NULL, 4), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_debruijn_generate(&c, seq, 0), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_debruijn_max_length(NULL), FRINGE_ERR_INVAL);
	c.k = 1;
	ck_assert_int_eq(fringe_debruijn_max_length(&c), FRINGE_ERR_RANGE);
	c.k = 7;
	ck_assert_int_eq(fringe_debruijn_generate(&c, seq, 4), FRINGE_ERR_RANGE);
	c.k = 3;
	c.n = 1;
	ck_assert_int_eq(fringe_debruijn_max_length(&c), FRINGE_ERR_RANGE);
	c.n = 6;
	ck_assert_int_eq(fringe_debruijn_max_length(&c), FRINGE_ERR_RANGE);
}
END_TEST

START_TEST(test_pattern_init_and_check)
{
	static struct fringe_pattern p, q;
	struct fringe_pattern_config c = {0};
	uint32_t i;

	ck_assert_int_eq(fringe_pattern_init(&p, &c), FRINGE_ERR_INVAL);
	c.width = 1024;
	c.height = 768;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), 0);
	ck_assert_uint_eq(p.count, 64);
	ck_assert_uint_eq(p.k, 3);
	ck_assert_uint_eq(p.n, 4);
	ck_assert_uint_eq(p.period_q16, 16 << 16);
	ck_assert(p.v_lo == 0 && p.v_hi == 255);
	ck_assert(p.colors[0][0] == 255 && p.colors[1][1] == 255 && p.colors[2][2] == 255);
	ck_assert_int_eq(fringe_pattern_check(&p), 0);
	/* a real-valued period: 1024 / 13.7 -> 75 fringes */
	c.period_q16 = FRINGE_Q16(13.7);
	ck_assert_int_eq(fringe_pattern_init(&p, &c), 0);
	ck_assert_uint_eq(p.count, 75);
	/* more fringes than the sequence can address: k = 2, n = 3 -> 10 */
	c.k = 2;
	c.n = 3;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), FRINGE_ERR_RANGE);
	c.period_q16 = 110 << 16; /* 10 fringes fit */
	ck_assert_int_eq(fringe_pattern_init(&p, &c), 0);
	c.period_q16 = 16 << 16;
	c.k = 3;
	c.n = 3;
	c.no_repeat = true; /* 3 * 2^2 + 2 = 14 < 64 */
	ck_assert_int_eq(fringe_pattern_init(&p, &c), FRINGE_ERR_RANGE);
	c.n = 0;
	c.no_repeat = false;
	c.period_q16 = 3 << 16;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), FRINGE_ERR_INVAL);
	c.period_q16 = 2000 << 16;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), FRINGE_ERR_INVAL);
	c.period_q16 = 0;
	c.v_lo = 200;
	c.v_hi = 100;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), FRINGE_ERR_INVAL);
	c.v_lo = 0;
	c.v_hi = 0;
	c.k = 7;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), FRINGE_ERR_RANGE);
	c.k = 0;
	c.orientation = FRINGE_HORIZONTAL;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), 0);
	ck_assert_uint_eq(p.count, 48); /* 768 / 16 */
	/* hand-made descriptions: checks */
	c.orientation = FRINGE_VERTICAL;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), 0);
	q = p;
	q.seq[3] = 3;
	ck_assert_int_eq(fringe_pattern_check(&q), FRINGE_ERR_CORRUPT);
	q = p;
	q.count = 63;
	ck_assert_int_eq(fringe_pattern_check(&q), FRINGE_ERR_CORRUPT);
	q = p;
	for (i = 0; i < 4; i++)
		q.seq[20 + i] = q.seq[i];
	ck_assert_int_eq(fringe_pattern_check(&q), FRINGE_ERR_RANGE);
	q = p;
	q.n = 6;
	ck_assert_int_eq(fringe_pattern_check(&q), FRINGE_ERR_RANGE);
	q = p;
	q.width = 0;
	ck_assert_int_eq(fringe_pattern_check(&q), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_pattern_check(NULL), FRINGE_ERR_INVAL);
}
END_TEST

START_TEST(test_pattern_render)
{
	static struct fringe_pattern p;
	struct fringe_pattern_config c = {0};
	static const uint8_t cols[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
	uint8_t *prof, *row, *prof2;
	uint32_t x, y, len;
	double worst = 0;

	c.width = 997; /* odd */
	c.height = 301;
	c.period_q16 = FRINGE_Q16(15.3);
	c.v_lo = 20;
	c.v_hi = 230;
	c.k = 4;
	c.colors = cols;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), 0);
	len = 997;
	prof = malloc(3 * len + 16);
	row = malloc(3 * len + 16);
	prof2 = malloc(3 * len);
	memset(prof + 3 * len, 0xA5, 16);
	ck_assert_int_eq(fringe_pattern_profile(&p, prof, len), 0);
	for (x = 0; x < 16; x++)
		ck_assert_uint_eq(prof[3 * len + x], 0xA5);
	ck_assert_int_eq(fringe_pattern_profile(&p, prof, len - 1), FRINGE_ERR_INVAL);
	for (x = 0; x < len; x++) {
		double P = p.period_q16 / 65536.0, t = (x + 0.5) / P, fl = floor(t), v = 20 + 210 * (1 - cos(2 * M_PI * (t - fl))) / 2;
		const uint8_t *col = cols[p.seq[(uint32_t)fl]];
		int ch;

		for (ch = 0; ch < 3; ch++) {
			double want = col[ch] * v / 255.0;

			worst = fabs(prof[3 * x + ch] - want) > worst ? fabs(prof[3 * x + ch] - want) : worst;
		}
	}
	ck_assert_double_le(worst, 0.51 + 0.01); /* rounding of the value, then of the colour scaling */
	for (y = 0; y < 301; y += 100) {
		memset(row + 3 * len, 0xA5, 16);
		ck_assert_int_eq(fringe_pattern_render_row(&p, NULL, y, row), 0);
		ck_assert(!memcmp(row, prof, 3 * len));
		for (x = 0; x < 16; x++)
			ck_assert_uint_eq(row[3 * len + x], 0xA5);
	}
	/* a compensated profile is used as given */
	for (x = 0; x < 3 * len; x++)
		prof2[x] = (uint8_t)(255 - prof[x]);
	ck_assert_int_eq(fringe_pattern_render_row(&p, prof2, 5, row), 0);
	ck_assert(!memcmp(row, prof2, 3 * len));
	ck_assert_int_eq(fringe_pattern_render_row(&p, NULL, 301, row), FRINGE_ERR_INVAL);
	/* horizontal: each row is one colour */
	c.orientation = FRINGE_HORIZONTAL;
	ck_assert_int_eq(fringe_pattern_init(&p, &c), 0);
	ck_assert_int_eq(fringe_pattern_profile(&p, prof2, 301), 0);
	for (y = 0; y < 301; y += 37) {
		ck_assert_int_eq(fringe_pattern_render_row(&p, NULL, y, row), 0);
		for (x = 0; x < len; x++)
			ck_assert(!memcmp(row + 3 * x, prof2 + 3 * y, 3));
	}
	free(prof);
	free(prof2);
	free(row);
}
END_TEST

/* A pattern filled by hand is checked before it is rendered: a code >= k
 * (colors[] read out of bounds), a count beyond the sequence, period 0
 * (division by zero). */
START_TEST(test_pattern_render_hand_filled)
{
	static struct fringe_pattern good, p;
	struct fringe_pattern_config c = {0};
	static const uint8_t cols[3][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
	static uint8_t prof[3 * 640], row[3 * 640];

	c.width = 640;
	c.height = 8;
	c.period_q16 = FRINGE_Q16(16);
	c.v_lo = 20;
	c.v_hi = 230;
	c.k = 3;
	c.colors = cols;
	ck_assert_int_eq(fringe_pattern_init(&good, &c), 0);
	p = good;
	p.seq[7] = 3; /* code >= k */
	ck_assert_int_lt(fringe_pattern_render_row(&p, NULL, 0, row), 0);
	ck_assert_int_lt(fringe_pattern_profile(&p, prof, 640), 0);
	p = good;
	p.count = 9000; /* above FRINGE_MAX_FRINGES */
	ck_assert_int_lt(fringe_pattern_render_row(&p, NULL, 0, row), 0);
	ck_assert_int_lt(fringe_pattern_profile(&p, prof, 640), 0);
	p = good;
	p.period_q16 = 0;
	ck_assert_int_lt(fringe_pattern_render_row(&p, NULL, 0, row), 0);
	ck_assert_int_lt(fringe_pattern_profile(&p, prof, 640), 0);
	p = good;
	p.k = 9;
	ck_assert_int_lt(fringe_pattern_render_row(&p, NULL, 0, row), 0);
	ck_assert_int_eq(fringe_pattern_render_row(&good, NULL, 0, row), 0);
	ck_assert_int_eq(fringe_pattern_profile(&good, prof, 640), 0);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("pattern");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_debruijn_all_configs);
	tcase_add_test(tc, test_debruijn_rejects);
	tcase_add_test(tc, test_pattern_init_and_check);
	tcase_add_test(tc, test_pattern_render);
	tcase_add_test(tc, test_pattern_render_hand_filled);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
