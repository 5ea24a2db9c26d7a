/* Colour stage: white frames unchanged, coloured surfaces decoded, band
 * splits, the surface colour, configuration errors. */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../libfringe/src/internal.h"
#include "common/frame.h"

#define W 1280
#define ROWS 12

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

/* Camera-channel reflectance painted over pixel ranges of every row. */
struct paint {
	uint32_t n;
	uint32_t u0[4], u1[4];
	double rgb[4][3];
};

static void paint_rows(uint32_t row, uint32_t len, double *edge, double *albedo, double (*ov)[3], void *user)
{
	const struct paint *p = user;
	uint32_t i, u, c;

	(void)row;
	(void)edge;
	(void)albedo;
	for (i = 0; i < p->n; i++)
		for (u = p->u0[i]; u < p->u1[i] && u < len; u++)
			for (c = 0; c < 3; c++)
				ov[u][c] = p->rgb[i][c];
}

static void spec_of(struct frame_spec *sp, struct paint *p, double noise)
{
	memset(sp, 0, sizeof(*sp));
	sp->pat = pattern_1024();
	sp->width = W;
	sp->height = ROWS;
	sp->cam.blur = 0.7;
	sp->cam.noise = noise;
	sp->cam.ambient = 6;
	sp->cam.gain = 200;
	/* the simulated head's crosstalk (platform/sim/scenes/rig.yaml) */
	sp->cam.crosstalk[0][0] = sp->cam.crosstalk[1][1] = sp->cam.crosstalk[2][2] = 1.0;
	sp->cam.crosstalk[0][1] = 0.12;
	sp->cam.crosstalk[0][2] = 0.10;
	sp->cam.crosstalk[1][0] = 0.13;
	sp->cam.crosstalk[1][2] = 0.12;
	sp->cam.crosstalk[2][0] = 0.10;
	sp->cam.crosstalk[2][1] = 0.15;
	sp->seed = 77;
	if (p) {
		sp->damage = paint_rows;
		sp->user = p;
	}
}

struct tally {
	uint32_t pixels, valid, wrong;
};

/* Valid and wrong-order (> 0.5 fringe) pixels of columns [u0, u1). */
static void tally_cols(const struct frame *f, const struct frame_out *fo, uint32_t u0, uint32_t u1, struct tally *t)
{
	uint32_t y, u;

	memset(t, 0, sizeof(*t));
	for (y = 0; y < f->height; y++)
		for (u = u0; u < u1; u++) {
			size_t i = (size_t)y * f->width + u;
			double e;

			if (!isfinite(f->truth[i]))
				continue;
			t->pixels++;
			if (!(fo->o.flags[i] & FRINGE_PX_VALID))
				continue;
			t->valid++;
			e = fo->o.phase_q16[i] / 65536.0 - f->truth[i];
			if (fabs(e) > 0.5)
				t->wrong++;
		}
}

static void decode_with(const struct frame_spec *sp, const struct frame *f, int on, struct frame_out *fo,
			uint8_t *surface)
{
	struct fringe_decode_config cfg;
	struct fringe_decoder dec;

	frame_decode_config(sp, &cfg);
	cfg.colour.on = (uint8_t)on;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	frame_out_alloc(fo, (size_t)f->width * f->height);
	fo->o.surface_rgb = surface;
	ck_assert_int_ge(frame_decode(&dec, f, fo), 0);
	ck_assert(frame_out_guards_ok(fo));
}

START_TEST(test_white_unchanged)
{
	struct frame_spec sp;
	struct frame f;
	struct frame_out a, b;
	size_t n = (size_t)W * ROWS;
	uint8_t *surface = malloc(3 * n);
	size_t i, grey = 0;

	spec_of(&sp, NULL, 2.0);
	frame_make(&f, &sp);
	decode_with(&sp, &f, 0, &a, NULL);
	decode_with(&sp, &f, 1, &b, surface);
	ck_assert(memcmp(a.o.phase_q16, b.o.phase_q16, 4 * n) == 0);
	ck_assert(memcmp(a.o.flags, b.o.flags, n) == 0);
	ck_assert(memcmp(a.o.code, b.o.code, n) == 0);
	/* the surface colour of a white surface is grey: no fringe in it */
	for (i = 0; i < n; i++) {
		uint8_t s, v;
		uint16_t h;

		fringe_rgb_to_hsv(surface[3 * i], surface[3 * i + 1], surface[3 * i + 2], &h, &s, &v);
		grey += s <= 38; /* saturation 0.15 */
	}
	printf("  white: surface colour grey (S <= 0.15) at %.4f of pixels\n", (double)grey / n);
	ck_assert_uint_ge(grey, n - n / 200);
	frame_out_free(&a);
	frame_out_free(&b);
	frame_free(&f);
	free(surface);
}
END_TEST

/* A grey surface shaded along the line like a sphere (cos falloff over
 * half a period of 700 px, 1 down to 0.2 and back): its surface colour
 * stays grey (S <= 0.15) at 99 % of the valid pixels. */
static void shade_rows(uint32_t row, uint32_t len, double *edge, double *albedo, double (*ov)[3], void *user)
{
	uint32_t u, c;

	(void)row;
	(void)edge;
	(void)albedo;
	(void)user;
	for (u = 0; u < len; u++)
		for (c = 0; c < 3; c++)
			ov[u][c] = 0.6 + 0.4 * cos(6.283185307179586 * u / 700.0);
}

START_TEST(test_grey_shaded)
{
	struct frame_spec sp;
	struct frame f;
	struct frame_out a;
	size_t n = (size_t)W * ROWS, i, valid = 0, grey = 0;
	uint8_t *surface = malloc(3 * n);

	spec_of(&sp, NULL, 2.0);
	sp.damage = shade_rows;
	frame_make(&f, &sp);
	decode_with(&sp, &f, 0, &a, surface);
	for (i = 0; i < n; i++) {
		uint8_t s, v;
		uint16_t h;

		if (!(a.o.flags[i] & FRINGE_PX_VALID))
			continue;
		fringe_rgb_to_hsv(surface[3 * i], surface[3 * i + 1], surface[3 * i + 2], &h, &s, &v);
		valid++;
		grey += s <= 38;
	}
	printf("  shaded grey: surface colour grey at %.4f of %zu valid pixels\n", (double)grey / valid, valid);
	ck_assert_uint_ge(valid, n / 2);
	ck_assert_uint_ge(grey, valid - valid / 100); /* the rule before (brighter side): 38 % tinted */
	frame_out_free(&a);
	frame_free(&f);
	free(surface);
}
END_TEST

/* A white surface whose fringes the camera sees up to 1.45 times wider
 * than the calibrated period (a slope: the scale falls along the line),
 * with a shadow: the windows sized for the period miss some channel's
 * fringes, which must not make the stage lift that channel. */
START_TEST(test_white_stretched)
{
	struct frame_spec sp;
	struct frame f;
	struct frame_out a, b;
	struct fringe_decode_config cfg;
	struct fringe_decoder dec;
	size_t n = (size_t)W * ROWS;
	int on;

	struct paint p = {1, {600}, {720}, {{0.01, 0.01, 0.01}}}; /* a shadow */

	spec_of(&sp, &p, 2.0);
	sp.cam.ambient = 4; /* the simulated head's 2 % */
	sp.scale = 0.8;
	sp.chirp = -0.125 / W; /* d edge / du = 0.8 + 2 chirp u: 0.8 projector px per camera px at the left, 0.55 at the right */
	frame_make(&f, &sp);
	for (on = 0; on < 2; on++) {
		struct frame_out *fo = on ? &b : &a;

		frame_decode_config(&sp, &cfg);
		cfg.colour.on = (uint8_t)on;
		ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
		frame_out_alloc(fo, n);
		ck_assert_int_ge(frame_decode(&dec, &f, fo), 0);
	}
	ck_assert(memcmp(a.o.phase_q16, b.o.phase_q16, 4 * n) == 0);
	ck_assert(memcmp(a.o.flags, b.o.flags, n) == 0);
	frame_out_free(&a);
	frame_out_free(&b);
	frame_free(&f);
}
END_TEST

/* Saturated red, green and blue bands on the white surface, each wider
 * than 2 W (colour.c), and a pastel one. */
START_TEST(test_coloured_surfaces)
{
	static const double rgb[4][3] = {{0.94, 0.12, 0.09}, {0.12, 0.82, 0.14}, {0.09, 0.14, 0.88}, {1.0, 0.6, 0.55}};
	static const char *name[4] = {"red", "green", "blue", "pastel"};
	struct paint p;
	struct frame_spec sp;
	struct frame f;
	struct frame_out a, b;
	size_t n = (size_t)W * ROWS;
	uint8_t *surface = malloc(3 * n);
	uint32_t i, c;

	p.n = 4;
	for (i = 0; i < 4; i++) {
		p.u0[i] = i < 3 ? 30 + 360 * i : 1110;
		p.u1[i] = i < 3 ? p.u0[i] + 350 : 1250;
		for (c = 0; c < 3; c++)
			p.rgb[i][c] = rgb[i][c];
	}
	spec_of(&sp, &p, 2.0);
	frame_make(&f, &sp);
	decode_with(&sp, &f, 0, &a, NULL);
	decode_with(&sp, &f, 1, &b, surface);
	{ /* with the stage off the surface colour is the same, and the decode as without it */
		struct frame_out c;
		uint8_t *surface_off = malloc(3 * n);

		decode_with(&sp, &f, 0, &c, surface_off);
		ck_assert(memcmp(a.o.phase_q16, c.o.phase_q16, 4 * n) == 0);
		ck_assert(memcmp(a.o.flags, c.o.flags, n) == 0);
		ck_assert(memcmp(surface, surface_off, 3 * n) == 0);
		frame_out_free(&c);
		free(surface_off);
	}
	for (i = 0; i < 4; i++) {
		struct tally off, on;
		/* the middle of the band's surface colour */
		const uint8_t *m = surface + 3 * ((size_t)(ROWS / 2) * W + (p.u0[i] + p.u1[i]) / 2);

		tally_cols(&f, &a, p.u0[i], p.u1[i], &off);
		tally_cols(&f, &b, p.u0[i], p.u1[i], &on);
		printf("  %-6s coverage off %.3f on %.3f, wrong %u / %u; surface %u %u %u\n", name[i],
		       (double)off.valid / off.pixels, (double)on.valid / on.pixels, on.wrong, on.valid, m[0], m[1], m[2]);
		fflush(stdout);
		ck_assert_uint_eq(on.wrong, 0);
		ck_assert_uint_ge(on.valid + on.pixels / 100, off.valid); /* pastel: within 1 % */
		ck_assert_uint_ge(10 * on.valid, 8 * on.pixels);
		/* the colour follows the reflectance, within 0.15 of the brightest
		 * channel (not on the pastel band: narrower than 2 W, its middle
		 * keeps the white neighbour's reflectance) */
		for (c = 0; c < 3 && i < 3; c++) {
			double top = FRINGE__MAX(FRINGE__MAX(m[0], m[1]), m[2]);
			double rtop = FRINGE__MAX(FRINGE__MAX(rgb[i][0], rgb[i][1]), rgb[i][2]);

			ck_assert_double_le(fabs(m[c] / top - rgb[i][c] / rtop), 0.15);
		}
	}
	/* the saturated bands were holes without the stage */
	{
		struct tally off;

		tally_cols(&f, &a, p.u0[0], p.u1[0], &off);
		ck_assert_uint_le(2 * off.valid, off.pixels);
	}
	frame_out_free(&a);
	frame_out_free(&b);
	frame_free(&f);
	free(surface);
}
END_TEST

/* Any split of the lines gives the same planes, the surface colour too. */
START_TEST(test_band_split)
{
	struct paint p = {1, {400}, {700}, {{0.9, 0.1, 0.1}}};
	struct frame_spec sp;
	struct fringe_decode_config cfg;
	struct fringe_decoder dec;
	struct frame f;
	struct fringe_image img;
	size_t n = (size_t)W * ROWS, ws;
	uint32_t *ph[2];
	uint8_t *fl[2], *sf[2];
	uint64_t *work;
	int k;

	spec_of(&sp, &p, 2.0);
	frame_make(&f, &sp);
	frame_decode_config(&sp, &cfg);
	cfg.colour.on = 1;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ws = fringe_decode_workspace_size(&dec);
	work = malloc(ws);
	img = (struct fringe_image){f.data, f.width, f.height, f.stride, f.format};
	for (k = 0; k < 2; k++) {
		struct fringe_decode_out o = {0};
		uint32_t y;

		ph[k] = malloc(4 * n);
		fl[k] = malloc(n);
		sf[k] = malloc(3 * n);
		o.phase_q16 = ph[k];
		o.flags = fl[k];
		o.surface_rgb = sf[k];
		if (k == 0) {
			ck_assert_int_ge(fringe_decode_lines(&dec, &img, 0, ROWS, work, ws, &o), 0);
		} else {
			for (y = 0; y < ROWS; y += 5)
				ck_assert_int_ge(fringe_decode_lines(&dec, &img, y, FRINGE__MIN(y + 5, ROWS), work, ws, &o), 0);
		}
	}
	ck_assert(memcmp(ph[0], ph[1], 4 * n) == 0);
	ck_assert(memcmp(fl[0], fl[1], n) == 0);
	ck_assert(memcmp(sf[0], sf[1], 3 * n) == 0);
	/* too small a workspace is refused */
	{
		struct fringe_decode_out o = {0};

		o.flags = fl[0];
		ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 1, work, ws - 1, &o), FRINGE_ERR_NOMEM);
	}
	for (k = 0; k < 2; k++) {
		free(ph[k]);
		free(fl[k]);
		free(sf[k]);
	}
	free(work);
	frame_free(&f);
}
END_TEST

START_TEST(test_config)
{
	struct fringe_decode_config cfg = {0};
	struct fringe_decoder dec;

	cfg.pattern = pattern_1024();
	cfg.width = W;
	cfg.height = ROWS;
	cfg.period_q16 = 20u << 16;
	cfg.colour.on = 1;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	/* W spans the longest run between fringes lighting each channel: 3, 6
	 * and 7 fringes of the default sequence, plus 1.5 periods */
	ck_assert_uint_eq(dec.colour.window[0], 91);
	ck_assert_uint_eq(dec.colour.window[1], 151);
	ck_assert_uint_eq(dec.colour.window[2], 171);
	cfg.colour.on = 2;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL);
	cfg.colour.on = 1;
	cfg.colour.response_q12[0] = 4096;
	cfg.colour.response_q12[1] = 100; /* 40 times weaker */
	cfg.colour.response_q12[2] = 3000;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL);
	cfg.colour.response_q12[1] = 2000;
	cfg.colour.response_q12[0] = 3500; /* none at 4096 */
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL);
	cfg.colour.response_q12[0] = 4096;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ck_assert_uint_gt(dec.colour.wb_q12[1], 4096); /* the weaker green is balanced up */
	cfg.colour.gain_max_q4 = 8;                    /* 0.5x */
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL);
	cfg.colour.gain_max_q4 = 0;
	cfg.colour.on = 0; /* off: the surface colour's windows are still resolved */
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ck_assert(!dec.colour.on && dec.colour.ready);
	ck_assert_uint_eq(dec.colour.window[2], 171);
	cfg.colour.on = 1;
	cfg.mode = FRINGE_MODE_GREY; /* no colours to lift */
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("colour");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_white_unchanged);
	tcase_add_test(tc, test_white_stretched);
	tcase_add_test(tc, test_grey_shaded);
	tcase_add_test(tc, test_coloured_surfaces);
	tcase_add_test(tc, test_band_split);
	tcase_add_test(tc, test_config);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
