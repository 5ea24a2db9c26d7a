/*
 * Bad input to the library: every public entry point fed NULLs, zero sizes,
 * strides smaller than a row, huge sizes, periods, k and n out of range,
 * flat (min == max) and saturated frames. Each must return its documented
 * error (or, for a frame without fringes, 0 valid pixels) and write nothing
 * outside the caller's buffers: every buffer here is surrounded by guard
 * bytes that are checked after each call, and planes of lines not asked for
 * must stay untouched.
 */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fringe/fringe.h"

/* A buffer of n bytes with GUARD bytes of 0xA5 before and after. */
#define GUARD 64
struct gbuf {
	uint8_t *raw;
	size_t n;
};
static void *gb_alloc(struct gbuf *g, size_t n, uint8_t fill)
{
	g->n = n;
	g->raw = malloc(n + 2 * GUARD + 8);
	ck_assert(g->raw != NULL);
	memset(g->raw, 0xA5, n + 2 * GUARD + 8);
	memset(g->raw + GUARD, fill, n);
	return g->raw + GUARD;
}
static void gb_check(const struct gbuf *g, const char *what)
{
	size_t i;
	for (i = 0; i < GUARD; i++) {
		ck_assert_msg(g->raw[i] == 0xA5, "%s: written %zu bytes before the buffer", what, GUARD - i);
		ck_assert_msg(g->raw[GUARD + g->n + i] == 0xA5, "%s: written %zu bytes past the buffer", what, i);
	}
}
static void gb_free(struct gbuf *g)
{
	free(g->raw);
	g->raw = NULL;
}

static struct fringe_pattern pat;
static struct fringe_decoder dec;

static void default_pattern(void)
{
	struct fringe_pattern_config pc = {0};
	pc.width = 1024;
	pc.height = 768;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), 0);
}

static struct fringe_decode_config camera_cfg(uint32_t w, uint32_t h)
{
	struct fringe_decode_config c;
	memset(&c, 0, sizeof c);
	c.pattern = &pat;
	c.width = w;
	c.height = h;
	c.period_q16 = 16u << 16;
	return c;
}

START_TEST(test_null_and_zero)
{
	struct fringe_debruijn_config db = {3, 4, false};
	struct fringe_pattern_config pc = {0};
	struct fringe_decode_config c;
	struct fringe_image img = {0};
	struct fringe_decode_out out = {0};
	uint8_t seq[8], px[3] = {1, 2, 3}, code[4];
	uint16_t h[4] = {0};
	uint8_t s[4] = {0}, v[4] = {0};
	uint32_t period = 0;
	uint64_t work[64];

	ck_assert_int_eq(fringe_debruijn_max_length(NULL), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_debruijn_generate(NULL, seq, 4), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_debruijn_generate(&db, NULL, 4), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_debruijn_generate(&db, seq, 0), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_pattern_init(NULL, &pc), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_pattern_init(&pat, NULL), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_INVAL); /* zero size */
	pc.width = 1024;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_INVAL); /* zero height */
	ck_assert_int_eq(fringe_pattern_check(NULL), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_pattern_profile(NULL, px, 1), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_pattern_render_row(NULL, NULL, 0, px), FRINGE_ERR_INVAL);
	default_pattern();
	ck_assert_int_eq(fringe_pattern_profile(&pat, NULL, 1024), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_pattern_profile(&pat, px, 1), FRINGE_ERR_INVAL); /* wrong length: nothing written */
	ck_assert_int_eq(px[0] + px[1] + px[2], 6);
	ck_assert_int_eq(fringe_pattern_render_row(&pat, NULL, 0, NULL), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_pattern_render_row(&pat, NULL, 768, px), FRINGE_ERR_INVAL);

	ck_assert_int_eq(fringe_rgb_to_hsv_row(NULL, FRINGE_FMT_RGB888, 1, h, s, v), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_rgb_to_hsv_row(px, 0, 1, h, s, v), FRINGE_ERR_FORMAT);
	ck_assert_int_eq(fringe_rgb_to_hsv_row(px, FRINGE_FMT_GREY8, 1, h, s, v), FRINGE_ERR_FORMAT);
	ck_assert_int_eq(fringe_rgb_to_hsv_row(px, 77, 1, h, s, v), FRINGE_ERR_FORMAT);
	ck_assert_int_eq(fringe_rgb_to_hsv_row(px, FRINGE_FMT_RGB888, 0, h, s, v), 0); /* nothing to do */
	ck_assert_int_eq(fringe_classify_row(NULL, h, s, v, 4, code), FRINGE_ERR_INVAL);
	{
		struct fringe_classify_config cc = {0};
		cc.k = 3;
		ck_assert_int_eq(fringe_classify_row(&cc, NULL, s, v, 4, code), FRINGE_ERR_INVAL);
		ck_assert_int_eq(fringe_classify_row(&cc, h, s, v, 4, NULL), FRINGE_ERR_INVAL);
		cc.k = 1;
		ck_assert_int_eq(fringe_classify_row(&cc, h, s, v, 4, code), FRINGE_ERR_INVAL);
		cc.k = FRINGE_MAX_K + 1;
		ck_assert_int_eq(fringe_classify_row(&cc, h, s, v, 4, code), FRINGE_ERR_INVAL);
	}

	c = camera_cfg(64, 8);
	ck_assert_int_eq(fringe_decoder_init(NULL, &c), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decoder_init(&dec, NULL), FRINGE_ERR_INVAL);
	c.width = 0;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c = camera_cfg(64, 0);
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c = camera_cfg(64, 8);
	c.pattern = NULL;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c = camera_cfg(64, 8);
	c.period_q16 = 0;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	ck_assert_uint_eq(fringe_decode_workspace_size(NULL), 0);
	c = camera_cfg(64, 8);
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), 0);
	ck_assert_int_eq(fringe_decode_lines(NULL, &img, 0, 1, work, sizeof work, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, NULL, 0, 1, work, sizeof work, &out), FRINGE_ERR_INVAL);
	img.width = 64;
	img.height = 8;
	img.stride = 192;
	img.format = FRINGE_FMT_RGB888;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 1, work, sizeof work, &out), FRINGE_ERR_INVAL); /* no data */
	img.data = (const uint8_t *)work;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 1, NULL, sizeof work, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 1, work, sizeof work, NULL), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 1, work, 0, &out), FRINGE_ERR_NOMEM);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 1, (uint8_t *)work + 1, sizeof work - 8, &out),
			 FRINGE_ERR_INVAL); /* misaligned workspace */

	ck_assert_uint_eq(fringe_estimate_period_workspace_size(0), 0);
	ck_assert_int_eq(fringe_estimate_period(NULL, 0, work, sizeof work, &period), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_estimate_period(&img, 0, NULL, sizeof work, &period), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_estimate_period(&img, 0, work, sizeof work, NULL), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_estimate_period(&img, 2, work, sizeof work, &period), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_estimate_period(&img, 0, work, 8, &period), FRINGE_ERR_NOMEM);
	ck_assert_uint_eq(period, 0);

	{
		struct fringe_height_px hp = {0, 1, 1};
		struct fringe_height_map m = {1, 1, &hp, 0, 0};
		uint32_t ph = 0;
		int32_t hum = 0;
		ck_assert_int_eq(fringe_height_rows(NULL, &ph, NULL, 0, 1, &hum), FRINGE_ERR_INVAL);
		ck_assert_int_eq(fringe_height_rows(&m, NULL, NULL, 0, 1, &hum), FRINGE_ERR_INVAL);
		ck_assert_int_eq(fringe_height_rows(&m, &ph, NULL, 0, 1, NULL), FRINGE_ERR_INVAL);
		ck_assert_int_eq(fringe_height_rows(&m, &ph, NULL, 0, 2, &hum), FRINGE_ERR_INVAL);
		ck_assert_int_eq(fringe_height_rows(&m, &ph, NULL, 1, 0, &hum), FRINGE_ERR_INVAL);
		m.px = NULL;
		ck_assert_int_eq(fringe_height_rows(&m, &ph, NULL, 0, 1, &hum), FRINGE_ERR_INVAL);
		ck_assert_int_eq(hum, 0);
		ck_assert_int_eq(fringe_height_px_from_model(0, 1, 0, &hp), FRINGE_ERR_RANGE);
		ck_assert_int_eq(fringe_height_px_from_model(1.0 / 0.0, 1, 0, &hp), FRINGE_ERR_RANGE);
		ck_assert_int_eq(fringe_height_px_from_model(0.0 / 0.0, 1, 0, &hp), FRINGE_ERR_RANGE);
		ck_assert_int_eq(fringe_height_px_from_model(1, 0.0 / 0.0, 0, &hp), FRINGE_ERR_RANGE);
	}
	ck_assert_ptr_nonnull(fringe_strerror(12345));
	ck_assert_ptr_nonnull(fringe_strerror(FRINGE_ERR_CORRUPT));
}
END_TEST

START_TEST(test_pattern_ranges)
{
	struct fringe_pattern_config pc = {0};
	struct fringe_debruijn_config db = {0};
	uint8_t seq[64];
	unsigned k, n;

	/* k and n outside 2..6 and 2..5 are unsupported everywhere. */
	for (k = 0; k <= 9; k++)
		for (n = 0; n <= 7; n++) {
			int ok = k >= FRINGE_MIN_K && k <= FRINGE_MAX_K && n >= FRINGE_MIN_N && n <= FRINGE_MAX_N;
			db.k = (uint8_t)k;
			db.n = (uint8_t)n;
			db.no_repeat = false;
			if (ok) {
				ck_assert_int_gt(fringe_debruijn_max_length(&db), 0);
				continue;
			}
			ck_assert_int_lt(fringe_debruijn_max_length(&db), 0);
			ck_assert_int_lt(fringe_debruijn_generate(&db, seq, 4), 0);
			memset(&pc, 0, sizeof pc);
			pc.width = 1024;
			pc.height = 768;
			pc.k = (uint8_t)k;
			pc.n = (uint8_t)n;
			if (k == 0 || n == 0)
				continue; /* zero means the default */
			ck_assert_int_lt(fringe_pattern_init(&pat, &pc), 0);
		}
	memset(&pc, 0, sizeof pc);
	pc.width = 1024;
	pc.height = 768;
	pc.k = 255;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_RANGE);
	pc.k = 3;
	pc.n = 255;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_RANGE);
	/* Periods: below 4 px, above the coding length. */
	pc.n = 4;
	pc.period_q16 = (4u << 16) - 1;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_INVAL);
	pc.period_q16 = (1025u << 16);
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_INVAL);
	pc.period_q16 = 0xFFFFFFFFu;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_INVAL);
	pc.period_q16 = 1024u << 16; /* one fringe: allowed (a sequence of one) */
	pc.orientation = 2;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_INVAL);
	pc.orientation = 0;
	pc.v_lo = 200;
	pc.v_hi = 100;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_INVAL);
	pc.v_lo = pc.v_hi = 100;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_INVAL);
	/* More fringes than the sequence can address: k 2, n 2 gives 5 symbols. */
	memset(&pc, 0, sizeof pc);
	pc.width = 4096;
	pc.height = 8;
	pc.k = 2;
	pc.n = 2;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_RANGE);
	pc.width = 65536 * 2;
	pc.k = 6;
	pc.n = 5;
	pc.period_q16 = 4u << 16; /* 32768 fringes > FRINGE_MAX_FRINGES */
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), FRINGE_ERR_RANGE);

	/* A corrupted description: each defect is refused by check and by the decoder. */
	{
		struct fringe_decode_config c;
		default_pattern();
		c = camera_cfg(64, 8);
		ck_assert_int_eq(fringe_decoder_init(&dec, &c), 0);
		pat.seq[5] = pat.k; /* a code >= k */
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_CORRUPT);
		ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_CORRUPT);
		default_pattern();
		pat.count++;
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_CORRUPT);
		default_pattern();
		pat.count = 0xFFFFFFFFu;
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_CORRUPT);
		default_pattern();
		memcpy(pat.seq + 10, pat.seq, pat.n); /* a repeated window */
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_RANGE);
		ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_RANGE);
		default_pattern();
		pat.k = 7;
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_RANGE);
		pat.k = 1;
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_RANGE);
		default_pattern();
		pat.n = 6;
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_RANGE);
		default_pattern();
		pat.period_q16 = 3u << 16;
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_INVAL);
		ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_CORRUPT);
		default_pattern();
		pat.width = 0;
		ck_assert_int_eq(fringe_pattern_check(&pat), FRINGE_ERR_INVAL);
		/* The decoder's hue classes must match the pattern's k. */
		default_pattern();
		c.classify.k = 4;
		ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	}
}
END_TEST

START_TEST(test_decoder_params)
{
	struct fringe_decode_config c;
	default_pattern();
	c = camera_cfg(64, 8);
	c.period_q16 = (2u << 16) - 1; /* below 2 px */
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c.period_q16 = 0xFFFFFFFFu;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c = camera_cfg(64, 8);
	c.orientation = 2;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c = camera_cfg(64, 8);
	c.mode = 2;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c = camera_cfg(64, 8);
	c.demod = FRINGE_DEMOD_THESIS + 1;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	/* Huge sizes are refused (no workspace size could be computed or handed in). */
	c = camera_cfg(0xFFFFFFFFu, 1);
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c = camera_cfg(1, 0xFFFFFFFFu);
	c.orientation = FRINGE_HORIZONTAL;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	c = camera_cfg(0x55555556u, 1); /* width * 3 wraps to 2 in 32 bits */
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), FRINGE_ERR_INVAL);
	ck_assert_uint_eq(fringe_estimate_period_workspace_size(0xFFFFFFFFu), 0);
	{
		uint64_t work[32];
		uint8_t px[8] = {0};
		uint32_t period = 0;
		struct fringe_image img = {px, 0x55555556u, 1, 2, FRINGE_FMT_RGB888};
		ck_assert_int_eq(fringe_estimate_period(&img, 0, work, sizeof work, &period), FRINGE_ERR_INVAL);
		img.width = 1;
		img.height = 0xFFFFFFFFu;
		img.stride = 3;
		ck_assert_int_eq(fringe_estimate_period(&img, 1, work, sizeof work, &period), FRINGE_ERR_INVAL);
		ck_assert_uint_eq(period, 0);
	}
	/* A period larger than the image is accepted but the frame has no fringes to decode (below). */
	c = camera_cfg(64, 8);
	c.period_q16 = 1000u << 16;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), 0);
}
END_TEST

/* Decodes a frame through guarded buffers: lines [l0, l1) only. */
static int32_t guarded_decode(const struct fringe_decode_config *c, const uint8_t *pixels, uint32_t stride,
			      uint32_t format, uint32_t l0, uint32_t l1, int *untouched_ok)
{
	struct gbuf gf, gp, gfl, gq, gc, gn, gw, go, gws;
	struct fringe_image img;
	struct fringe_decode_out out;
	const uint32_t w = c->width, h = c->height, npx = w * h;
	size_t ws, i;
	uint8_t *frame;
	int32_t r;
	void *work;

	ck_assert_int_eq(fringe_decoder_init(&dec, c), 0);
	frame = gb_alloc(&gf, (size_t)stride * h, 0);
	memcpy(frame, pixels, (size_t)stride * h);
	memset(&out, 0, sizeof out);
	img.data = frame;
	img.width = w;
	img.height = h;
	img.stride = stride;
	img.format = format;
	out.phase_q16 = gb_alloc(&gp, 4u * npx, 0xEE);
	out.flags = gb_alloc(&gfl, npx, 0xEE);
	out.quality = gb_alloc(&gq, npx, 0xEE);
	out.code = gb_alloc(&gc, npx, 0xEE);
	out.norm_q15 = gb_alloc(&gn, 2u * npx, 0xEE);
	out.wrapped_turn16 = gb_alloc(&gw, 2u * npx, 0xEE);
	out.order = gb_alloc(&go, 2u * npx, 0xEE);
	ws = fringe_decode_workspace_size(&dec);
	work = gb_alloc(&gws, ws, 0);
	r = fringe_decode_lines(&dec, &img, l0, l1, work, ws, &out);
	gb_check(&gf, "frame");
	gb_check(&gp, "phase");
	gb_check(&gfl, "flags");
	gb_check(&gq, "quality");
	gb_check(&gc, "code");
	gb_check(&gn, "norm");
	gb_check(&gw, "wrapped");
	gb_check(&go, "order");
	gb_check(&gws, "workspace");
	/* Lines not asked for keep their contents (vertical fringes: lines are rows). */
	*untouched_ok = 1;
	if (c->orientation == FRINGE_VERTICAL)
		for (i = 0; i < npx; i++) {
			uint32_t y = (uint32_t)(i / w);
			if ((y < l0 || y >= l1) && (out.flags[i] != 0xEE || out.phase_q16[i] != 0xEEEEEEEEu))
				*untouched_ok = 0;
			if (y >= l0 && y < l1 && !(out.flags[i] & FRINGE_PX_VALID) &&
			    out.phase_q16[i] != FRINGE_PHASE_INVALID)
				*untouched_ok = 0;
		}
	gb_free(&gf);
	gb_free(&gp);
	gb_free(&gfl);
	gb_free(&gq);
	gb_free(&gc);
	gb_free(&gn);
	gb_free(&gw);
	gb_free(&go);
	gb_free(&gws);
	return r;
}

START_TEST(test_frames_without_fringes)
{
	const uint32_t w = 160, h = 12, stride = 3 * w + 5;
	uint8_t *px = malloc((size_t)stride * h);
	struct fringe_decode_config c;
	uint64_t rng = 12345;
	int ok;
	size_t i;
	unsigned v;

	ck_assert_ptr_nonnull(px);
	default_pattern();
	c = camera_cfg(w, h);
	/* min == max: flat frames at every level (black, grey, white, saturated). */
	for (v = 0; v <= 255; v += 51) {
		memset(px, (int)v, (size_t)stride * h);
		ck_assert_int_eq(guarded_decode(&c, px, stride, FRINGE_FMT_RGB888, 2, 9, &ok), 0);
		ck_assert_msg(ok, "flat %u: lines outside [2, 9) written or invalid pixels with a phase", v);
		ck_assert_int_eq(guarded_decode(&c, px, stride, FRINGE_FMT_BGR888, 0, h, &ok), 0);
	}
	/* A single saturated colour. */
	for (i = 0; i < (size_t)stride * h; i++)
		px[i] = (i % 3) == 0 ? 255 : 0;
	ck_assert_int_eq(guarded_decode(&c, px, stride, FRINGE_FMT_RGB888, 0, h, &ok), 0);
	ck_assert(ok);
	/* Noise only: whatever it decodes, it stays within the buffers and the lines asked for. */
	for (i = 0; i < (size_t)stride * h; i++) {
		rng = rng * 6364136223846793005ull + 1442695040888963407ull;
		px[i] = (uint8_t)(rng >> 56);
	}
	ck_assert_int_ge(guarded_decode(&c, px, stride, FRINGE_FMT_RGB888, 3, 7, &ok), 0);
	ck_assert(ok);
	/* Grey mode on noise and on a flat frame. */
	c.mode = FRINGE_MODE_GREY;
	c.pattern = NULL;
	ck_assert_int_ge(guarded_decode(&c, px, stride, FRINGE_FMT_GREY8, 1, 11, &ok), 0);
	ck_assert(ok);
	memset(px, 128, (size_t)stride * h);
	ck_assert_int_eq(guarded_decode(&c, px, stride, FRINGE_FMT_GREY8, 0, h, &ok), 0);
	/* A period far larger than the frame: nothing valid. */
	c = camera_cfg(w, h);
	c.period_q16 = 5000u << 16;
	for (i = 0; i < (size_t)stride * h; i++)
		px[i] = (uint8_t)(128 + 100 * ((i / 3 / 8) % 2));
	ck_assert_int_eq(guarded_decode(&c, px, stride, FRINGE_FMT_RGB888, 0, h, &ok), 0);
	free(px);
}
END_TEST

START_TEST(test_stride_format_lines)
{
	const uint32_t w = 64, h = 8;
	uint8_t *px = calloc(3u * w * h + 64, 1);
	uint64_t work[4096];
	struct fringe_decode_config c;
	struct fringe_image img;
	struct fringe_decode_out out = {0};
	uint32_t period = 0;
	size_t ws;

	ck_assert_ptr_nonnull(px);
	default_pattern();
	c = camera_cfg(w, h);
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), 0);
	ws = fringe_decode_workspace_size(&dec);
	ck_assert_uint_le(ws, sizeof work);
	img.data = px;
	img.width = w;
	img.height = h;
	img.stride = 3 * w - 1; /* smaller than a row */
	img.format = FRINGE_FMT_RGB888;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_estimate_period(&img, 0, work, sizeof work, &period), FRINGE_ERR_INVAL);
	img.stride = 0;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws, &out), FRINGE_ERR_INVAL);
	img.stride = 3 * w;
	img.format = FRINGE_FMT_GREY8; /* grey frame to a colour decoder */
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws, &out), FRINGE_ERR_FORMAT);
	img.format = 0;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws, &out), FRINGE_ERR_FORMAT);
	ck_assert_int_eq(fringe_estimate_period(&img, 0, work, sizeof work, &period), FRINGE_ERR_FORMAT);
	img.format = 99;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws, &out), FRINGE_ERR_FORMAT);
	img.format = FRINGE_FMT_RGB888;
	img.width = w + 1; /* another size than configured */
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws, &out), FRINGE_ERR_INVAL);
	img.width = w;
	img.height = h - 1;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws, &out), FRINGE_ERR_INVAL);
	img.height = h;
	/* Line ranges. */
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h + 1, work, ws, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 5, 4, work, ws, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0xFFFFFFFFu, 0xFFFFFFFFu, work, ws, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 3, 3, work, ws, &out), 0); /* empty range */
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws - 1, &out), FRINGE_ERR_NOMEM);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, h, work, ws, &out), 0); /* all planes NULL */
	/* Horizontal coding on the same frame: lines are columns. */
	c.orientation = FRINGE_HORIZONTAL;
	ck_assert_int_eq(fringe_decoder_init(&dec, &c), 0);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, w + 1, work, sizeof work, &out), FRINGE_ERR_INVAL);
	ck_assert_int_ge(fringe_decode_lines(&dec, &img, 0, w, work, sizeof work, &out), 0);
	/* Period estimate of frames with fewer than 4 fringes. */
	img.width = 3;
	img.height = 1;
	img.stride = 9;
	ck_assert_int_eq(fringe_estimate_period(&img, 0, work, sizeof work, &period), FRINGE_ERR_NOFRINGE);
	ck_assert_int_eq(fringe_estimate_period(&img, 1, work, sizeof work, &period), FRINGE_ERR_NOFRINGE);
	ck_assert_uint_eq(period, 0);
	free(px);
}
END_TEST

/* The period estimate on short lines (under 256 px) with exactly the
 * workspace it asks for: its sub-pixel histogram once ran past it. */
START_TEST(test_period_short_lines)
{
	uint32_t len;

	for (len = 8; len <= 300; len += 20) {
		const uint32_t h = 3, stride = 3 * len;
		struct gbuf gw, gf;
		uint8_t *px = gb_alloc(&gf, (size_t)stride * h, 0);
		size_t ws = fringe_estimate_period_workspace_size(len), i;
		void *work = gb_alloc(&gw, ws, 0x5A);
		struct fringe_image img = {px, len, h, stride, FRINGE_FMT_RGB888};
		uint32_t period = 0;
		int r;

		for (i = 0; i < (size_t)stride * h; i++) /* 6 px fringes, red */
			px[i] = (i % 3) == 0 ? (uint8_t)(i / 3 % len % 6 < 3 ? 40 : 220) : 10;
		r = fringe_estimate_period(&img, FRINGE_VERTICAL, work, ws, &period);
		gb_check(&gw, "period workspace");
		gb_check(&gf, "period frame");
		if (len >= 6 * 5) {
			ck_assert_int_eq(r, 0);
			ck_assert_int_eq((int)((period + 32768) >> 16), 6);
		} else {
			ck_assert_int_eq(r, FRINGE_ERR_NOFRINGE);
		}
		gb_free(&gw);
		gb_free(&gf);
	}
}
END_TEST

int main(void)
{
	Suite *s = suite_create("badinput");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_null_and_zero);
	tcase_add_test(tc, test_pattern_ranges);
	tcase_add_test(tc, test_decoder_params);
	tcase_add_test(tc, test_frames_without_fringes);
	tcase_add_test(tc, test_stride_format_lines);
	tcase_add_test(tc, test_period_short_lines);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
