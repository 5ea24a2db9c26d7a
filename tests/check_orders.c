/* The 2-D order check (fringe_decode_check_orders, src/consistency.c): a
 * patch of lines decoded whole fringes off is dropped, a true depth edge
 * along the lines is kept, any split of the lines gives the same flags and
 * confidence, the confidence's scale, both orientations, grey mode and bad
 * arguments. */
#include <check.h>
#include <string.h>

#include "fringe/fringe.h"

enum { WD = 64, HT = 48 };

static struct fringe_pattern pat;
static struct fringe_decoder dec;

static void init(uint32_t orientation, uint32_t mode, uint32_t w, uint32_t h)
{
	struct fringe_pattern_config pc = {0};
	struct fringe_decode_config cfg = {0};

	pc.width = 1024;
	pc.height = 768;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), 0);
	cfg.pattern = &pat;
	cfg.mode = mode;
	cfg.width = w;
	cfg.height = h;
	cfg.orientation = orientation;
	cfg.period_q16 = 16u << 16;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
}

/* A plane (phase 10 + j / 16 fringes along the line), a top face 3 fringes
 * further from line 30 on, a 5-line patch (lines 12..16, positions 20..40)
 * 20 fringes off and an invalid hole; line index l, position j. */
static uint32_t scene_phase(uint32_t l, uint32_t j)
{
	int64_t p = (10 << 16) + (int64_t)j * 4096;

	if (l >= 30)
		p += 3 << 16;
	if (l >= 12 && l <= 16 && j >= 20 && j < 40)
		p += 20 << 16;
	if (l == 5 && j == 7)
		return FRINGE_PHASE_INVALID;
	return (uint32_t)p;
}

static void fill(uint32_t *phase, uint8_t *flags, uint32_t w, uint32_t h, bool vertical)
{
	uint32_t x, y;

	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			size_t i = (size_t)y * w + x;

			phase[i] = vertical ? scene_phase(y, x) : scene_phase(x, y);
			flags[i] = phase[i] == FRINGE_PHASE_INVALID ? FRINGE_PX_DARK : FRINGE_PX_VALID;
		}
}

static void check_scene(const uint8_t *flags, uint32_t w, uint32_t h, bool vertical)
{
	uint32_t x, y;

	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			uint32_t l = vertical ? y : x, j = vertical ? x : y;
			uint8_t f = flags[(size_t)y * w + x];

			if (l == 5 && j == 7)
				ck_assert_uint_eq(f, FRINGE_PX_DARK);
			else if (l >= 12 && l <= 16 && j >= 20 && j < 40)
				ck_assert_uint_eq(f, FRINGE_PX_ORDER_2D); /* the patch */
			else
				ck_assert_uint_eq(f, FRINGE_PX_VALID); /* the plane, the face and both sides of the edge */
		}
}

START_TEST(test_patch_and_edge)
{
	static uint32_t phase[WD * HT];
	static uint8_t flags[WD * HT];

	init(FRINGE_VERTICAL, FRINGE_MODE_COLOUR, WD, HT);
	fill(phase, flags, WD, HT, true);
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT, &(struct fringe_decode_out){.phase_q16 = phase, .flags = flags}), 5 * 20);
	check_scene(flags, WD, HT, true);
	/* the phase plane is the other bands' context: never written */
	ck_assert_uint_eq(phase[14 * WD + 30], scene_phase(14, 30));
}
END_TEST

/* A silhouette: a face 3.3 fringes further from line 30 on, its first 3
 * lines at positions 20..40 decoded with the order of the plane behind
 * (0.3 fringe from it, 3 fringes from the face). Those lines agree within
 * half a fringe with the 6 plane lines beyond the edge, which before the
 * step test made a tie and kept them; across the edge the phase jumps by
 * more than a continuous surface steps between lines, so the plane does not
 * confirm them and they are dropped. Both sides of the true edge stay. */
START_TEST(test_silhouette_borrows)
{
	static uint32_t phase[WD * HT];
	static uint8_t flags[WD * HT];
	uint32_t x, y, patch = 0;

	init(FRINGE_VERTICAL, FRINGE_MODE_COLOUR, WD, HT);
	for (y = 0; y < HT; y++)
		for (x = 0; x < WD; x++) {
			uint32_t p = (10u << 16) + x * 4096u + 1000u * y; /* a gentle slope across the lines */

			if (y >= 30)
				p += (3u << 16) + 19661u; /* 3.3 fringes */
			if (y >= 30 && y < 33 && x >= 20 && x < 40)
				p -= 3u << 16, patch++;
			phase[y * WD + x] = p;
			flags[y * WD + x] = FRINGE_PX_VALID;
		}
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT, &(struct fringe_decode_out){.phase_q16 = phase, .flags = flags}),
			 (int32_t)patch);
	for (y = 0; y < HT; y++)
		for (x = 0; x < WD; x++)
			ck_assert_uint_eq(flags[y * WD + x], y >= 30 && y < 33 && x >= 20 && x < 40 ? FRINGE_PX_ORDER_2D
												   : FRINGE_PX_VALID);
}
END_TEST

/* Support: a strip of 3 lines between shadows (lines 14..19 and 23..28
 * invalid) has no neighbour to contradict it and 2 to confirm it, fewer
 * than the 4 a pixel needs: dropped. The 4-line strip below it (lines
 * 29..32, the same shadow above) has 3 of its own confirming each pixel and
 * the plane beyond: kept. */
START_TEST(test_unsupported)
{
	static uint32_t phase[WD * HT];
	static uint8_t flags[WD * HT];
	uint32_t x, y;

	init(FRINGE_VERTICAL, FRINGE_MODE_COLOUR, WD, HT);
	for (y = 0; y < HT; y++)
		for (x = 0; x < WD; x++) {
			bool shadow = ((y >= 14 && y < 20) || (y >= 23 && y < 29)) && x >= 10 && x < 30;

			phase[y * WD + x] = shadow ? FRINGE_PHASE_INVALID : (10u << 16) + x * 4096u;
			flags[y * WD + x] = shadow ? FRINGE_PX_DARK : FRINGE_PX_VALID;
		}
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT, &(struct fringe_decode_out){.phase_q16 = phase, .flags = flags}),
			 3 * 20);
	for (y = 20; y < 23; y++)
		ck_assert_uint_eq(flags[y * WD + 15], FRINGE_PX_ORDER_2D);
	for (y = 29; y < 33; y++)
		ck_assert_uint_eq(flags[y * WD + 15], FRINGE_PX_VALID);
}
END_TEST

START_TEST(test_any_split)
{
	static uint32_t phase[WD * HT];
	static uint8_t one[WD * HT], split[WD * HT], c_one[WD * HT], c_split[WD * HT];
	struct fringe_decode_out o = {0};
	uint32_t cuts[] = {0, 1, 13, 14, 15, 29, 30, 31, 47, HT}, i;
	int32_t n = 0, n1;

	init(FRINGE_VERTICAL, FRINGE_MODE_COLOUR, WD, HT);
	fill(phase, one, WD, HT, true);
	memcpy(split, one, sizeof one);
	o.phase_q16 = phase;
	o.flags = one;
	o.confidence = c_one;
	n1 = fringe_decode_check_orders(&dec, 0, HT, &o);
	o.flags = split;
	o.confidence = c_split;
	for (i = 0; i + 1 < sizeof cuts / sizeof cuts[0]; i++)
		n += fringe_decode_check_orders(&dec, cuts[i], cuts[i + 1], &o);
	ck_assert_int_eq(n, n1);
	ck_assert_mem_eq(one, split, sizeof one);
	ck_assert_mem_eq(c_one, c_split, sizeof c_one);
}
END_TEST

/* Confidence: 255 inside the plane (12 neighbours agree, full modulation, a
 * line of 10 fringes: more than the 2n = 8 of an anchored run), lower on the
 * first line (6 neighbours), where the modulation is low, beside a hole and
 * on the shorter stretches it cuts its line into; 0 where not valid. */
START_TEST(test_confidence)
{
	enum { W2 = 160 }; /* 10 fringes per line: a stretch longer than 2n = 8 */
	static uint32_t phase[W2 * HT];
	static uint8_t flags[W2 * HT], conf[W2 * HT], mod[W2 * HT];
	struct fringe_decode_out o = {0};
	uint32_t x, y;

	init(FRINGE_VERTICAL, FRINGE_MODE_COLOUR, W2, HT);
	for (y = 0; y < HT; y++)
		for (x = 0; x < W2; x++) {
			phase[y * W2 + x] = (10u << 16) + x * 4096u;
			flags[y * W2 + x] = FRINGE_PX_VALID;
			mod[y * W2 + x] = x < 8 ? 16 : 200; /* the first half fringe: weakly modulated */
		}
	phase[20 * W2 + 100] = FRINGE_PHASE_INVALID;
	flags[20 * W2 + 100] = FRINGE_PX_DARK;
	o.phase_q16 = phase;
	o.flags = flags;
	o.quality = mod;
	o.confidence = conf;
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT, &o), 0);
	ck_assert_uint_eq(conf[30 * W2 + 60], 255);
	ck_assert_uint_eq(conf[0 * W2 + 60], 127);  /* 6 of 12 neighbours */
	ck_assert_uint_eq(conf[30 * W2 + 4], 63);   /* modulation 16 of 64 */
	ck_assert_uint_eq(conf[20 * W2 + 100], 0);  /* not valid */
	ck_assert_uint_eq(conf[21 * W2 + 100], 233); /* 11 of 12: the hole above */
	/* the hole cuts line 20 into stretches of 6.25 and 3.7 fringes: shorter than 8 */
	ck_assert_uint_eq(conf[20 * W2 + 60], 99u * 4096u * 255u / (8u * 65536u));
	ck_assert_uint_eq(conf[20 * W2 + 130], 58u * 4096u * 255u / (8u * 65536u));
}
END_TEST

START_TEST(test_horizontal)
{
	static uint32_t phase[HT * WD];
	static uint8_t flags[HT * WD];

	/* lines are camera columns: a frame HT wide and WD high */
	init(FRINGE_HORIZONTAL, FRINGE_MODE_COLOUR, HT, WD);
	fill(phase, flags, HT, WD, false);
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT, &(struct fringe_decode_out){.phase_q16 = phase, .flags = flags}), 5 * 20);
	check_scene(flags, HT, WD, false);
}
END_TEST

START_TEST(test_grey_and_args)
{
	static uint32_t phase[WD * HT];
	static uint8_t flags[WD * HT];
	struct fringe_decode_out o = {0};

	init(FRINGE_VERTICAL, FRINGE_MODE_COLOUR, WD, HT);
	fill(phase, flags, WD, HT, true);
	ck_assert_int_eq(fringe_decode_check_orders(NULL, 0, HT, &o), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT, NULL), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT, &o), FRINGE_ERR_INVAL); /* no planes */
	o.phase_q16 = phase;
	o.flags = flags;
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 2, 1, &o), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT + 1, &o), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 3, 3, &o), 0);
	init(FRINGE_VERTICAL, FRINGE_MODE_GREY, WD, HT);
	ck_assert_int_eq(fringe_decode_check_orders(&dec, 0, HT, &o), 0); /* wrapped phase: nothing to check */
	ck_assert_uint_eq(flags[14 * WD + 30], FRINGE_PX_VALID);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("orders");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_add_test(tc, test_patch_and_edge);
	tcase_add_test(tc, test_any_split);
	tcase_add_test(tc, test_silhouette_borrows);
	tcase_add_test(tc, test_unsupported);
	tcase_add_test(tc, test_confidence);
	tcase_add_test(tc, test_horizontal);
	tcase_add_test(tc, test_grey_and_args);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
