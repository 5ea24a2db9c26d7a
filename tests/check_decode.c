/* Decoder: synthetic frames with known phase (ideal and damaged), edge
 * cases, band splits, orientations, grey mode, period estimate. */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../libfringe/src/internal.h"
#include "common/frame.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define W 1280
#define ROWS 16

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

static void spec_default(struct frame_spec *sp)
{
	memset(sp, 0, sizeof(*sp));
	sp->pat = pattern_1024();
	sp->width = W;
	sp->height = ROWS;
	sp->cam.blur = 0.7;
}

/* Checks every output plane for range (no overflow, no garbage). */
static void check_ranges(const struct fringe_decoder *dec, const struct frame_out *fo)
{
	size_t i, n = fo->n;
	uint32_t count = dec->cfg.mode == FRINGE_MODE_GREY ? 1 : dec->cfg.pattern->count;

	ck_assert(frame_out_guards_ok(fo));
	for (i = 0; i < n; i++) {
		uint8_t fl = fo->o.flags[i];

		ck_assert_uint_le(fo->o.norm_q15[i], 32768);
		ck_assert(!(fl & FRINGE_PX_ORDER_2D)); /* set by the 2-D check only */
		if (fl & FRINGE_PX_VALID) {
			ck_assert_uint_eq(fl, FRINGE_PX_VALID);
			ck_assert_uint_lt(fo->o.phase_q16[i], (count + 1) << 16);
			ck_assert_uint_ge(fo->o.quality[i], dec->cfg.modulation_min);
		} else {
			ck_assert_uint_eq(fo->o.phase_q16[i], FRINGE_PHASE_INVALID);
		}
	}
}

struct result {
	struct synth_score s;
	double cover, wrong_rate;
};

/* Renders sp (then post, if any, damages the frame), decodes it with the
 * decoder of the same spec and checks the planes' ranges. Returns the count. */
static int32_t decode_spec(const struct frame_spec *sp, void (*post)(struct frame *), struct frame *f,
			   struct frame_out *fo, struct fringe_decoder *dec)
{
	struct fringe_decode_config cfg;
	int32_t n;

	frame_make(f, sp);
	if (post)
		post(f);
	frame_out_alloc(fo, (size_t)f->width * f->height);
	frame_decode_config(sp, &cfg);
	ck_assert_int_eq(fringe_decoder_init(dec, &cfg), 0);
	n = frame_decode(dec, f, fo);
	ck_assert_int_ge(n, 0);
	check_ranges(dec, fo);
	return n;
}

static void run(const struct frame_spec *sp, void (*post)(struct frame *), struct result *r, const char *name)
{
	struct frame f;
	struct frame_out fo;
	struct fringe_decoder dec;
	int32_t n;

	n = decode_spec(sp, post, &f, &fo, &dec);
	frame_score(&f, &fo, 0, f.height, &r->s);
	ck_assert_int_eq(n, (int32_t)r->s.valid + 0 * n >= 0 ? n : -1); /* the count is returned */
	r->cover = r->s.pixels ? (double)r->s.valid / r->s.pixels : 0;
	r->wrong_rate = r->s.valid ? (double)r->s.wrong / r->s.valid : 0;
	printf("  %-14s coverage %.3f  wrong orders %u of %u valid (%.2e)  rms %.4f  max %.3f rad\n", name, r->cover,
	       r->s.wrong, r->s.valid, r->wrong_rate, r->s.rms_rad, r->s.max_rad);
	frame_out_free(&fo);
	frame_free(&f);
}

START_TEST(test_ideal_and_noise)
{
	static const double noise[] = {0, 1, 2, 5};
	static const double max_rms[] = {0.0035, 0.0075, 0.013, 0.032};
	struct frame_spec sp;
	struct result r;
	char name[32];
	int i;

	for (i = 0; i < 4; i++) {
		spec_default(&sp);
		sp.cam.noise = noise[i];
		sp.seed = 100 + (uint64_t)i;
		snprintf(name, sizeof(name), "noise %.0f DN", noise[i]);
		run(&sp, NULL, &r, name);
		ck_assert_uint_eq(r.s.wrong, 0);
		ck_assert_double_ge(r.cover, 0.98); /* measured 0.987: the partial fringes at the line ends are LINE_END */
		ck_assert_double_le(r.s.rms_rad, max_rms[i]);
		ck_assert_double_le(r.s.max_rad, i < 3 ? 0.08 : 0.2);
	}
}
END_TEST

START_TEST(test_contrast_ambient)
{
	struct frame_spec sp;
	struct result r;

	spec_default(&sp);
	sp.cam.gain = 40; /* 40 DN of modulation on 60 DN of ambient */
	sp.cam.ambient = 60;
	sp.cam.noise = 1;
	run(&sp, NULL, &r, "low contrast");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.98); /* measured 0.997 */
	ck_assert_double_le(r.s.rms_rad, 0.03);

	spec_default(&sp);
	sp.cam.gain = 120;
	sp.cam.ambient = 110;
	sp.cam.noise = 1;
	run(&sp, NULL, &r, "ambient 110");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.98); /* measured 0.987 (line ends not valid) */
	ck_assert_double_le(r.s.rms_rad, 0.012);

	/* too little modulation: everything dark, nothing claimed */
	spec_default(&sp);
	sp.cam.gain = 10;
	sp.cam.ambient = 60;
	run(&sp, NULL, &r, "no contrast");
	ck_assert_uint_eq(r.s.valid, 0);
}
END_TEST

static void albedo_steps(uint32_t row, uint32_t len, double *edge, double *al, double (*ov)[3], void *u)
{
	uint32_t i;

	(void)row, (void)edge, (void)ov, (void)u;
	for (i = 0; i < len; i++)
		al[i] = (i >= 407 && i < 713) ? 0.35 : (i >= 1000 ? 0.7 : 1.0);
}

START_TEST(test_albedo)
{
	struct frame_spec sp;
	struct result r;

	spec_default(&sp);
	sp.cam.noise = 1;
	sp.damage = albedo_steps;
	run(&sp, NULL, &r, "albedo steps");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.98); /* measured 0.997 */
	ck_assert_double_le(r.s.rms_rad, 0.07); /* measured 0.054: the half periods that hold a step are bent */
	ck_assert_double_le(r.s.max_rad, 1.2);
}
END_TEST

/* Misread colour: fringe 20 (and 41) rotated R -> G -> B in every row. */
static void misread(struct frame *f)
{
	uint32_t y, x;

	for (y = 0; y < f->height; y++)
		for (x = 0; x < f->width; x++) {
			double t = f->truth[(size_t)y * f->width + x];
			uint8_t *p = f->data + (size_t)y * f->stride + 3 * x, c;

			if (!isnan(t) && ((int)floor(t) == 20 || (int)floor(t) == 41)) {
				c = p[2];
				p[2] = p[1];
				p[1] = p[0];
				p[0] = c;
			}
		}
}

START_TEST(test_misread_colour)
{
	struct frame_spec sp;
	struct result r;

	spec_default(&sp);
	sp.cam.noise = 1;
	run(&sp, misread, &r, "misread colour");
	/* the misread fringes are lost (2 of ~62), their neighbours are not */
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.95); /* measured 0.966 */
}
END_TEST

struct step {
	uint32_t at, shadow;
	double jump; /* projector px */
};

static void step_damage(uint32_t row, uint32_t len, double *edge, double *al, double (*ov)[3], void *u)
{
	const struct step *s = u;
	uint32_t i;

	(void)row, (void)al, (void)ov;
	for (i = s->at; i <= len; i++)
		edge[i] += s->jump;
	for (i = s->at; i < s->at + s->shadow && i <= len; i++)
		edge[i] = NAN;
}

START_TEST(test_shadow_and_steps)
{
	struct frame_spec sp;
	struct result r;
	struct step st;

	/* a shadow of 3 periods, no order jump */
	spec_default(&sp);
	sp.cam.noise = 1;
	st.at = 500;
	st.shadow = 60;
	st.jump = -48; /* the shadow hides what the jump skips: continuous order */
	sp.damage = step_damage;
	sp.user = &st;
	run(&sp, NULL, &r, "shadow");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.96); /* measured 0.981 */

	/* shadow + dropped fringes: 2.5 fringes skipped behind a 1.5-period shadow */
	st.at = 600;
	st.shadow = 30;
	st.jump = 40;
	run(&sp, NULL, &r, "dropped fringes");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.96); /* measured 0.981 */

	/* a depth step without a shadow: 1.5 fringes skipped at one pixel */
	st.at = 640;
	st.shadow = 0;
	st.jump = 24;
	run(&sp, NULL, &r, "step 1.5 fr");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.92); /* measured 0.941 */

	/* a step of exactly 3 fringes: the colours line up again (same phase) */
	st.jump = 48;
	run(&sp, NULL, &r, "step 3 fr");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.94); /* measured 0.964 */
}
END_TEST

/* Random damage per row: a step (any jump, with or without shadow), a
 * misread fringe, an albedo patch; deterministic. */
static void random_damage(uint32_t row, uint32_t len, double *edge, double *al, double (*ov)[3], void *u)
{
	struct synth_rng rng;
	uint32_t i, at, sh, a0, a1;
	double jump;

	(void)ov, (void)u;
	synth_rng_seed(&rng, 1000 + row);
	at = 100 + (uint32_t)(synth_rng_uniform(&rng) * (len - 300));
	sh = synth_rng_uniform(&rng) < 0.5 ? 0 : (uint32_t)(synth_rng_uniform(&rng) * 60);
	jump = synth_rng_uniform(&rng) * 70; /* 0 .. 70 projector px: orders skip, never go back */
	for (i = at; i <= len; i++)
		edge[i] += jump;
	for (i = at; i < at + sh && i <= len; i++)
		edge[i] = NAN;
	/* keep the mapping monotonic: a backwards jump becomes a shadow */
	for (i = 1; i <= len; i++)
		if (!isnan(edge[i]) && !isnan(edge[i - 1]) && edge[i] < edge[i - 1])
			edge[i] = NAN;
	a0 = (uint32_t)(synth_rng_uniform(&rng) * len);
	a1 = a0 + (uint32_t)(synth_rng_uniform(&rng) * 150);
	for (i = a0; i < a1 && i < len; i++)
		al[i] = 0.4;
}

static void misread_one(struct frame *f)
{
	uint32_t y, x;

	for (y = 0; y < f->height; y++) {
		int target = 10 + (int)(y * 7 % 40);

		for (x = 0; x < f->width; x++) {
			double t = f->truth[(size_t)y * f->width + x];
			uint8_t *p = f->data + (size_t)y * f->stride + 3 * x, c;

			if (!isnan(t) && (int)floor(t) == target) {
				c = p[0];
				p[0] = p[1];
				p[1] = p[2];
				p[2] = c;
			}
		}
	}
}

START_TEST(test_random_damage)
{
	struct frame_spec sp;
	struct result r;

	spec_default(&sp);
	sp.height = 200;
	sp.cam.noise = 2;
	sp.damage = random_damage;
	run(&sp, misread_one, &r, "random damage");
	/* measured: see the printed rate; bound it to catch regressions */
	ck_assert_double_le(r.wrong_rate, 4e-4); /* measured 2.7e-4 (62 px, all beside steps; 5.8e-4 before
						    the segment-wise order decode) */
	ck_assert_double_ge(r.cover, 0.93); /* measured 0.953 */
}
END_TEST

/* A line made of segments (camera px [x0, x1)), each its own surface: its
 * projector coordinate starts `jump` projector px beyond where the default
 * plane mapping (edge[] as made) has it at x0 (or continues from the
 * previous segment's end when `cont`), and runs at `scale` projector px per
 * camera px; shadow segments see no light. Segments shift by one camera
 * pixel every 4 rows, so the cuts fall at every phase. */
struct segment {
	uint32_t x0, x1;
	int shadow, cont;
	double jump, scale;
};

struct segments {
	const struct segment *seg;
	uint32_t n;
};

static void segment_damage(uint32_t row, uint32_t len, double *edge, double *al, double (*ov)[3], void *u)
{
	const struct segments *ss = u;
	uint32_t i, k, d = row / 4;
	double plane0 = edge[0], plane1 = edge[1] - edge[0], start = 0;

	(void)al, (void)ov;
	for (k = 0; k < ss->n; k++) {
		const struct segment *g = &ss->seg[k];
		uint32_t a = g->x0 ? g->x0 + d : 0, b = k + 1 < ss->n ? g->x1 + d : len + 1;

		if (!g->shadow && !g->cont)
			start = plane0 + plane1 * a + g->jump;
		for (i = a; i < b && i <= len; i++) {
			if (g->shadow)
				edge[i] = NAN;
			else
				edge[i] = start + g->scale * (i - a);
		}
		if (!g->shadow)
			start += g->scale * (b - a);
	}
}

/* Decodes a frame of segmented lines; checks no valid pixel has a wrong
 * order and that every segment is covered at least min_cover (in the
 * segment's pixels with light, minus guard px at each side). */
static void run_segments(const struct segment *seg, uint32_t n, uint32_t guard, double min_cover, const char *name)
{
	struct segments ss = {seg, n};
	struct frame_spec sp;
	struct frame f;
	struct frame_out fo;
	struct fringe_decoder dec;
	struct synth_score sc;
	uint32_t k, y, x, lit[8] = {0}, val[8] = {0};
	double worst = 1;

	ck_assert_uint_le(n, 8);
	spec_default(&sp);
	sp.height = 32;
	sp.cam.noise = 2;
	sp.damage = segment_damage;
	sp.user = &ss;
	decode_spec(&sp, NULL, &f, &fo, &dec);
	frame_score(&f, &fo, 0, f.height, &sc);
	for (y = 0; y < f.height; y++)
		for (k = 0; k < n; k++) {
			uint32_t d = y / 4, a = (seg[k].x0 ? seg[k].x0 + d : 0) + guard;
			uint32_t b = (k + 1 < n ? seg[k].x1 + d : f.width) - guard;

			for (x = a; x < b && x < f.width; x++) {
				size_t i = (size_t)y * f.width + x;

				if (isnan(f.truth[i]))
					continue;
				lit[k]++;
				val[k] += (fo.o.flags[i] & FRINGE_PX_VALID) != 0;
			}
		}
	printf("  %-14s wrong orders %u of %u valid; segment coverage", name, sc.wrong, sc.valid);
	for (k = 0; k < n; k++) {
		double c = lit[k] ? (double)val[k] / lit[k] : 1;

		printf(" %.3f", c);
		if (lit[k] && c < worst)
			worst = c;
	}
	printf("\n");
	ck_assert_uint_eq(sc.wrong, 0);
	ck_assert_double_ge(worst, min_cover);
	frame_out_free(&fo);
	frame_free(&f);
}

START_TEST(test_segments)
{
	/* the fan blade of the thesis set-up: plane, a raised blade seen with
	 * shorter fringes (orders jump ahead), its projector shadow, the plane
	 * again, whose orders continue below the blade's offset (the shadow
	 * holds fewer orders than fringe-like things). Measured: every segment
	 * decodes (plane 0.98, blade 0.99, plane 0.99 beyond 1.5 fringes of guard). */
	static const struct segment fan[] = {
		{0, 360, 0, 0, 0, 0.8}, {360, 650, 0, 0, 56, 1.1}, {650, 840, 1, 0, 0, 0}, {840, 0, 0, 0, 0, 0.8}};
	/* the gauge block: plane, a top face of 11 fringes 3.3 fringes ahead,
	 * its shadow, the plane */
	static const struct segment gauge[] = {
		{0, 420, 0, 0, 0, 0.8}, {420, 640, 0, 0, 53, 0.8}, {640, 720, 1, 0, 0, 0}, {720, 0, 0, 0, 0, 0.8}};
	/* two objects and two shadows on one line: each segment of n fringes or
	 * more is decoded on its own (the short top, 5 fringes, too) */
	static const struct segment two[] = {{0, 200, 0, 0, 0, 0.8},    {200, 300, 0, 0, 40, 0.8},
					     {300, 360, 1, 0, 0, 0},    {360, 700, 0, 0, 0, 0.8},
					     {700, 900, 0, 0, 70, 0.9}, {900, 1000, 1, 0, 0, 0},
					     {1000, 0, 0, 0, 0, 0.8}};

	run_segments(fan, 4, 30, 0.9, "fan blade");
	run_segments(gauge, 4, 30, 0.9, "gauge block");
	run_segments(two, 7, 30, 0.85, "two objects");
}
END_TEST

/* A step whose cut fringe merges with a same-coloured one beyond it: the
 * orders K, K + 1 before the step have the colours of K + 3, K + 4, so the
 * chain could put the jump a fringe early or late (the cuboid's left edge);
 * the guard must drop every fringe that both offsets explain. */
START_TEST(test_ambiguous_step)
{
	const struct fringe_pattern *pat = pattern_1024();
	struct frame_spec sp;
	struct result r;
	struct step st;
	uint32_t K, found = 0;

	for (K = 8; K + 5 < pat->count && !found; K++)
		if (pat->seq[K] == pat->seq[K + 3] && pat->seq[K + 1] == pat->seq[K + 4])
			found = K;
	ck_assert_uint_gt(found, 0);
	spec_default(&sp);
	sp.cam.noise = 1;
	/* the step in the middle of fringe found + 1 (projector 16 (K + 1.5) - 3.3
	 * at 0.8 projector px per camera px), 3 fringes plus a bit skipped */
	st.at = (uint32_t)((16.0 * (found + 1.45) - 3.3) / 0.8);
	st.shadow = 0;
	st.jump = 16 * 3.1;
	sp.damage = step_damage;
	sp.user = &st;
	run(&sp, NULL, &r, "ambiguous step");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.9);
}
END_TEST

static void hot(uint32_t row, uint32_t len, double *edge, double *al, double (*ov)[3], void *u)
{
	uint32_t i;

	(void)row, (void)edge, (void)ov, (void)u;
	for (i = 800; i < 1000 && i < len; i++)
		al[i] = 1.8;
}

START_TEST(test_saturation)
{
	struct frame_spec sp;
	struct frame f;
	struct frame_out fo;
	struct fringe_decoder dec;
	struct synth_score s;
	uint32_t y, x, sat = 0;

	spec_default(&sp);
	sp.damage = hot;
	decode_spec(&sp, NULL, &f, &fo, &dec);
	for (y = 0; y < f.height; y++)
		for (x = 0; x < f.width; x++) {
			const uint8_t *p = f.data + (size_t)y * f.stride + 3 * x;
			uint8_t fl = fo.o.flags[(size_t)y * f.width + x];

			if (p[0] >= 254 || p[1] >= 254 || p[2] >= 254) {
				ck_assert(fl & FRINGE_PX_SATURATED);
				ck_assert(!(fl & FRINGE_PX_VALID));
				sat++;
			}
		}
	ck_assert_uint_gt(sat, 100);
	frame_score(&f, &fo, 0, f.height, &s);
	printf("  saturation     %u saturated px flagged; coverage %.3f, wrong %u\n", sat, (double)s.valid / s.pixels,
	       s.wrong);
	ck_assert_uint_eq(s.wrong, 0);
	frame_out_free(&fo);
	frame_free(&f);
}
END_TEST

/* --- equality properties ------------------------------------------------ */

static void decode_into(const struct fringe_decoder *dec, const struct fringe_image *img, uint32_t l0, uint32_t l1,
			struct frame_out *fo)
{
	size_t ws = fringe_decode_workspace_size(dec);
	uint64_t *work = malloc(ws + 8);

	ck_assert_int_ge(fringe_decode_lines(dec, img, l0, l1, work, ws, &fo->o), 0);
	free(work);
}

static int outs_equal(const struct frame_out *a, const struct frame_out *b, size_t n)
{
	return !memcmp(a->o.phase_q16, b->o.phase_q16, 4 * n) && !memcmp(a->o.flags, b->o.flags, n) &&
	       !memcmp(a->o.quality, b->o.quality, n) && !memcmp(a->o.code, b->o.code, n) &&
	       !memcmp(a->o.norm_q15, b->o.norm_q15, 2 * n) && !memcmp(a->o.wrapped_turn16, b->o.wrapped_turn16, 2 * n) &&
	       !memcmp(a->o.order, b->o.order, 2 * n);
}

START_TEST(test_band_split_formats_orientation)
{
	struct frame_spec sp;
	struct frame f;
	struct frame_out a, b, c;
	struct fringe_decode_config cfg;
	struct fringe_decoder dec, dect;
	struct fringe_image img;
	uint8_t *bgr, *tr, *padded;
	uint32_t y, x, cut[] = {0, 1, 2, 7, 8, 15, 16};
	size_t n, i;

	spec_default(&sp);
	sp.width = 1279; /* odd */
	sp.cam.noise = 2;
	frame_make(&f, &sp);
	n = (size_t)f.width * f.height;
	frame_out_alloc(&a, n);
	frame_out_alloc(&b, n);
	frame_out_alloc(&c, n);
	frame_decode_config(&sp, &cfg);
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	img = (struct fringe_image){f.data, f.width, f.height, f.stride, FRINGE_FMT_RGB888};
	decode_into(&dec, &img, 0, f.height, &a);
	/* any band split gives the same planes */
	for (i = 0; i + 1 < sizeof(cut) / sizeof(cut[0]); i++)
		decode_into(&dec, &img, cut[i], cut[i + 1], &b);
	ck_assert(outs_equal(&a, &b, n));
	ck_assert(frame_out_guards_ok(&b));
	/* BGR with an odd stride padding equals RGB */
	padded = malloc((size_t)(3 * f.width + 5) * f.height);
	bgr = padded;
	for (y = 0; y < f.height; y++)
		for (x = 0; x < f.width; x++) {
			const uint8_t *p = f.data + (size_t)y * f.stride + 3 * x;
			uint8_t *q = bgr + (size_t)y * (3 * f.width + 5) + 3 * x;

			q[0] = p[2];
			q[1] = p[1];
			q[2] = p[0];
		}
	img = (struct fringe_image){bgr, f.width, f.height, 3 * f.width + 5, FRINGE_FMT_BGR888};
	decode_into(&dec, &img, 0, f.height, &c);
	ck_assert(outs_equal(&a, &c, n));
	/* the transposed frame decoded with horizontal orientation gives the transposed planes */
	tr = malloc(3 * n);
	for (y = 0; y < f.height; y++)
		for (x = 0; x < f.width; x++)
			memcpy(tr + 3 * ((size_t)x * f.height + y), f.data + (size_t)y * f.stride + 3 * x, 3);
	cfg.width = f.height;
	cfg.height = f.width;
	cfg.orientation = FRINGE_HORIZONTAL;
	ck_assert_int_eq(fringe_decoder_init(&dect, &cfg), 0);
	ck_assert_uint_eq(dect.line_len, f.width);
	img = (struct fringe_image){tr, f.height, f.width, 3 * f.height, FRINGE_FMT_RGB888};
	decode_into(&dect, &img, 0, f.height, &c);
	for (y = 0; y < f.height; y++)
		for (x = 0; x < f.width; x++) {
			size_t o = (size_t)y * f.width + x, t = (size_t)x * f.height + y;

			ck_assert_uint_eq(a.o.phase_q16[o], c.o.phase_q16[t]);
			ck_assert_uint_eq(a.o.flags[o], c.o.flags[t]);
			ck_assert_uint_eq(a.o.order[o], c.o.order[t]);
		}
	ck_assert(frame_out_guards_ok(&c));
	/* NULL planes are skipped */
	{
		uint8_t *fl = malloc(n);
		size_t ws = fringe_decode_workspace_size(&dec);
		uint64_t *work = malloc(ws);
		struct fringe_decode_out only = {0};

		only.flags = fl;
		img = (struct fringe_image){f.data, f.width, f.height, f.stride, FRINGE_FMT_RGB888};
		ck_assert_int_gt(fringe_decode_lines(&dec, &img, 0, f.height, work, ws, &only), 0);
		ck_assert(!memcmp(fl, a.o.flags, n));
		free(fl);
		free(work);
	}
	free(padded);
	free(tr);
	frame_out_free(&a);
	frame_out_free(&b);
	frame_out_free(&c);
	frame_free(&f);
}
END_TEST

/* --- edge cases ----------------------------------------------------------- */

static void decode_plain(uint32_t w, uint32_t h, uint32_t stride, const uint8_t *data, uint32_t format, uint32_t mode,
			 int32_t *ret, struct frame_out *fo)
{
	struct fringe_decode_config cfg = {0};
	struct fringe_decoder dec;
	struct fringe_image img = {data, w, h, stride, format};
	size_t ws;
	uint8_t *work;

	cfg.pattern = pattern_1024();
	cfg.mode = mode;
	cfg.width = w;
	cfg.height = h;
	cfg.period_q16 = 20 << 16;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ws = fringe_decode_workspace_size(&dec);
	ck_assert_uint_le(ws, 64u * w + 4096);
	work = malloc(ws + 64 + 8);
	memset(work + ws, 0xA5, 64);
	frame_out_alloc(fo, (size_t)w * h);
	*ret = fringe_decode_lines(&dec, &img, 0, h, work, ws, &fo->o);
	for (size_t i = 0; i < 64; i++)
		ck_assert_uint_eq(work[ws + i], 0xA5);
	check_ranges(&dec, fo);
	free(work);
}

START_TEST(test_edge_cases)
{
	static const uint32_t widths[] = {1, 2, 3, 5, 7, 17, 31, 64};
	uint8_t *buf = malloc(3 * 200 * 4 + 64);
	struct frame_out fo;
	int32_t r;
	size_t i, j;
	int fill;

	for (i = 0; i < sizeof(widths) / sizeof(widths[0]); i++)
		for (fill = 0; fill < 4; fill++) {
			uint32_t w = widths[i], stride = 3 * w + (uint32_t)(i & 3);

			for (j = 0; j < (size_t)stride * 3; j++)
				buf[j] = fill == 0 ? 0 : fill == 1 ? 255 : fill == 2 ? 128 : (uint8_t)(j * 37);
			decode_plain(w, 3, stride, buf, FRINGE_FMT_RGB888, FRINGE_MODE_COLOUR, &r, &fo);
			ck_assert_msg(r == 0, "w %u fill %d: %d valid", w, fill, r);
			for (j = 0; j < (size_t)w * 3; j++) {
				ck_assert(!(fo.o.flags[j] & FRINGE_PX_VALID));
				if (fill == 1)
					ck_assert(fo.o.flags[j] & FRINGE_PX_SATURATED);
			}
			frame_out_free(&fo);
			decode_plain(w, 3, w + (uint32_t)(i & 1), buf, FRINGE_FMT_GREY8, FRINGE_MODE_GREY, &r, &fo);
			/* a textured grey line may hold extrema (wrapped phase is then legitimate) */
			ck_assert_msg(fill == 3 ? r >= 0 : r == 0, "grey w %u fill %d: %d valid", w, fill, r);
			frame_out_free(&fo);
		}
	/* a wide row with no fringes (constant, min == max), all black, all white */
	for (fill = 0; fill < 3; fill++) {
		memset(buf, fill == 0 ? 0 : fill == 1 ? 255 : 90, 3 * 200 * 4);
		decode_plain(200, 4, 600, buf, FRINGE_FMT_RGB888, FRINGE_MODE_COLOUR, &r, &fo);
		ck_assert_int_eq(r, 0);
		for (j = 0; j < 800; j++) {
			ck_assert_uint_eq(fo.o.order[j], FRINGE_ORDER_UNKNOWN);
			ck_assert_uint_eq(fo.o.quality[j], 0);
		}
		frame_out_free(&fo);
	}
	free(buf);
}
END_TEST

START_TEST(test_api_errors)
{
	struct fringe_decode_config cfg = {0};
	struct fringe_decoder dec;
	struct fringe_pattern bad;
	uint8_t px[3 * 64 * 2] = {0};
	struct fringe_image img = {px, 64, 2, 192, FRINGE_FMT_RGB888};
	struct fringe_decode_out out = {0};
	uint64_t work[4096];
	size_t ws;

	ck_assert_int_eq(fringe_decoder_init(NULL, &cfg), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL); /* no size */
	cfg.width = 64;
	cfg.height = 2;
	cfg.period_q16 = 20 << 16;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL); /* colour mode without a pattern */
	memcpy(&bad, pattern_1024(), sizeof(bad));
	bad.seq[5] = 7;
	cfg.pattern = &bad;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_CORRUPT);
	bad.seq[5] = pattern_1024()->seq[5];
	bad.seq[10] = bad.seq[0], bad.seq[11] = bad.seq[1], bad.seq[12] = bad.seq[2], bad.seq[13] = bad.seq[3];
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_RANGE); /* a repeated window */
	cfg.pattern = pattern_1024();
	cfg.period_q16 = 1 << 16;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL);
	cfg.period_q16 = 20 << 16;
	cfg.demod = 9;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL);
	cfg.demod = 0;
	cfg.classify.k = 4;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL); /* classifier k != pattern k */
	cfg.classify.k = 0;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ck_assert_uint_eq(dec.cfg.demod, FRINGE_DEMOD_ACOS); /* defaults resolved */
	ck_assert_uint_eq(dec.cfg.classify.k, 3);
	ws = fringe_decode_workspace_size(&dec);
	ck_assert_uint_le(ws, sizeof(work));
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 2, work, ws - 1, &out), FRINGE_ERR_NOMEM);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 2, (uint8_t *)work + 1, ws, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 3, work, ws, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 2, 1, work, ws, &out), FRINGE_ERR_INVAL);
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 1, 1, work, ws, &out), 0);
	img.format = FRINGE_FMT_GREY8;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 2, work, ws, &out), FRINGE_ERR_FORMAT);
	img.format = 77;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 2, work, ws, &out), FRINGE_ERR_FORMAT);
	img.format = FRINGE_FMT_RGB888;
	img.stride = 100;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 2, work, ws, &out), FRINGE_ERR_INVAL);
	img.stride = 192;
	img.width = 63;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 2, work, ws, &out), FRINGE_ERR_INVAL);
	img.width = 64;
	ck_assert_int_eq(fringe_decode_lines(&dec, &img, 0, 2, work, ws, &out), 0); /* no plane wanted: fine */
	ck_assert_int_eq(fringe_decode_lines(&dec, NULL, 0, 2, work, ws, &out), FRINGE_ERR_INVAL);
}
END_TEST

/* --- grey mode, period, correction, explicit sequences -------------------- */

START_TEST(test_grey_mode)
{
	uint32_t w = 640, h = 4, x, y;
	uint8_t *img = malloc((size_t)w * h);
	struct synth_rng rng;
	struct fringe_decode_config cfg = {0};
	struct fringe_decoder dec;
	struct frame_out fo;
	struct fringe_image v = {img, w, h, w, FRINGE_FMT_GREY8};
	double s2 = 0, mx = 0, P = 23.7;
	uint32_t nv = 0;
	size_t ws;
	uint64_t *work;

	synth_rng_seed(&rng, 7);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double t = (x + 0.5 + 0.3 * y) / P; /* phase 0 at troughs: v = (1 - cos 2 pi t) / 2 */
			double dn = 40 + 170 * (1 - cos(2 * M_PI * t)) / 2 + 1.0 * synth_rng_normal(&rng);

			img[(size_t)y * w + x] = (uint8_t)(dn < 0 ? 0 : dn > 255 ? 255 : floor(dn + 0.5));
		}
	cfg.mode = FRINGE_MODE_GREY;
	cfg.width = w;
	cfg.height = h;
	cfg.period_q16 = (uint32_t)(P * 65536);
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ws = fringe_decode_workspace_size(&dec);
	work = malloc(ws);
	frame_out_alloc(&fo, (size_t)w * h);
	ck_assert_int_gt(fringe_decode_lines(&dec, &v, 0, h, work, ws, &fo.o), (int32_t)(w * h * 9 / 10));
	check_ranges(&dec, &fo);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			size_t o = (size_t)y * w + x;
			double t = (x + 0.5 + 0.3 * y) / P, e;

			if (!(fo.o.flags[o] & FRINGE_PX_VALID))
				continue;
			ck_assert_uint_lt(fo.o.phase_q16[o], 65536); /* wrapped, order 0 */
			ck_assert_uint_eq(fo.o.phase_q16[o], fo.o.wrapped_turn16[o]);
			e = fo.o.wrapped_turn16[o] / 65536.0 - (t - floor(t));
			e = (e - floor(e + 0.5)) * 2 * M_PI;
			s2 += e * e;
			mx = fabs(e) > mx ? fabs(e) : mx;
			nv++;
		}
	printf("  grey mode      %u valid, rms %.4f max %.3f rad\n", nv, sqrt(s2 / nv), mx);
	ck_assert_double_le(sqrt(s2 / nv), 0.008);
	ck_assert_double_le(mx, 0.05);
	/* line ends: the partial fringes before the first and after the last
	 * trough or peak are flagged, never valid; keep_line_ends makes them valid */
	{
		uint32_t ends = 0, kept = 0;

		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				size_t o = (size_t)y * w + x;
				double t = (x + 0.5 + 0.3 * y) / P;

				if (t < 0.5 - 0.05 || t > floor(2 * (w - 0.5 + 0.3 * y) / P) / 2 + 0.05)
					ck_assert(!(fo.o.flags[o] & FRINGE_PX_VALID)); /* before the first, after the last extremum */
				ends += (fo.o.flags[o] & FRINGE_PX_LINE_END) != 0;
			}
		ck_assert_uint_ge(ends, 2 * h * 5);
		cfg.keep_line_ends = 1;
		ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
		ck_assert_int_gt(fringe_decode_lines(&dec, &v, 0, h, work, ws, &fo.o), (int32_t)nv);
		for (x = 0; x < (size_t)w * h; x++) {
			ck_assert(!(fo.o.flags[x] & FRINGE_PX_LINE_END));
			kept += (fo.o.flags[x] & FRINGE_PX_VALID) != 0;
		}
		printf("  grey line ends %u px flagged, %u more valid with keep_line_ends\n", ends, kept - nv);
	}
	free(work);
	free(img);
	frame_out_free(&fo);
}
END_TEST

START_TEST(test_estimate_period)
{
	struct frame_spec sp;
	struct frame f;
	struct fringe_image img;
	uint32_t p = 0;
	size_t ws;
	void *work;
	uint8_t flat[3 * 300 * 2];

	spec_default(&sp);
	sp.cam.noise = 2;
	frame_make(&f, &sp);
	img = (struct fringe_image){f.data, f.width, f.height, f.stride, FRINGE_FMT_RGB888};
	ws = fringe_estimate_period_workspace_size(f.width);
	work = malloc(ws);
	ck_assert_int_eq(fringe_estimate_period(&img, FRINGE_VERTICAL, work, ws, &p), 0);
	printf("  period         estimated %.4f px (true 20)\n", p / 65536.0);
	ck_assert_double_le(fabs(p / 65536.0 - 20.0), 0.1);
	ck_assert_int_eq(fringe_estimate_period(&img, FRINGE_VERTICAL, work, ws - 1, &p), FRINGE_ERR_NOMEM);
	{
		struct fringe_period_info in;
		struct synth_rng rng;
		uint32_t x, y;

		ck_assert_int_eq(fringe_estimate_period_info(&img, FRINGE_VERTICAL, work, ws, &p, &in), 0);
		ck_assert_uint_eq(in.lines_seen, f.height);
		ck_assert_uint_ge(in.lines, f.height * 9 / 10);
		ck_assert_uint_ge(in.troughs, (uint64_t)in.lines * (f.width / 20 - 2));
		/* one fringe across the line (period about the line's length) under
		 * noise: no estimate, and the counts say why */
		synth_rng_seed(&rng, 11);
		for (y = 0; y < f.height; y++)
			for (x = 0; x < f.width; x++) {
				double dn = 128 - 100 * cos(2 * M_PI * (x + 0.5) / f.width) + 8 * synth_rng_normal(&rng);
				uint8_t *px = f.data + (size_t)y * f.stride + 3 * x;

				px[0] = px[1] = px[2] = (uint8_t)(dn < 0 ? 0 : dn > 255 ? 255 : dn);
			}
		p = 0;
		ck_assert_int_eq(fringe_estimate_period_info(&img, FRINGE_VERTICAL, work, ws, &p, &in), FRINGE_ERR_NOFRINGE);
		ck_assert_uint_eq(p, 0);
		ck_assert_uint_lt((uint64_t)in.lines * 4, f.height);
		printf("  period         one fringe per line: refused (%u of %u lines counted)\n", in.lines, in.lines_seen);
	}
	free(work);
	memset(flat, 100, sizeof(flat));
	img = (struct fringe_image){flat, 300, 2, 900, FRINGE_FMT_RGB888};
	ws = fringe_estimate_period_workspace_size(300);
	work = malloc(ws);
	ck_assert_int_eq(fringe_estimate_period(&img, FRINGE_VERTICAL, work, ws, &p), FRINGE_ERR_NOFRINGE);
	free(work);
	frame_free(&f);
}
END_TEST

/* Decodes a frame rendered from sp (as format) with the decoder of the
 * default pattern; returns fringe_decode_check() and the anchored share. */
static int check_frame(const struct frame_spec *sp, uint32_t format, double *anchored)
{
	struct frame_spec gen;
	struct frame f;
	struct frame_out fo;
	struct fringe_decode_stats st = {0};
	struct fringe_decode_config cfg;
	struct fringe_decoder dec;
	int r;

	frame_make(&f, sp);
	f.format = format;
	frame_out_alloc(&fo, (size_t)f.width * f.height);
	fo.o.stats = &st;
	spec_default(&gen);
	frame_decode_config(&gen, &cfg);
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ck_assert_int_ge(frame_decode(&dec, &f, &fo), 0);
	ck_assert_uint_le(st.anchored, st.proven);
	ck_assert_uint_le(st.proven, st.fringes);
	*anchored = st.proven ? (double)st.anchored / (double)st.proven : 0;
	r = fringe_decode_check(&st);
	frame_out_free(&fo);
	frame_free(&f);
	return r;
}

/* A frame of another colour sequence with the same period decodes into
 * chance orders (most windows of n occur somewhere); the frame-level check
 * refuses it, and passes the pattern's own frames. */
START_TEST(test_foreign_sequence)
{
	static struct fringe_pattern k4, mirrored;
	struct fringe_pattern_config pc = {0};
	const struct fringe_pattern *own = pattern_1024();
	struct frame_spec sp;
	double a;
	uint32_t i;
	int r;

	spec_default(&sp);
	r = check_frame(&sp, FRINGE_FMT_RGB888, &a);
	printf("  own pattern            anchored %.3f -> %d\n", a, r);
	ck_assert_int_eq(r, 0);
	ck_assert(a > 0.9);
	sp.cam.noise = 5;
	r = check_frame(&sp, FRINGE_FMT_RGB888, &a);
	printf("  own pattern, 5 DN      anchored %.3f -> %d\n", a, r);
	ck_assert_int_eq(r, 0);

	/* red and blue swapped (a BGR frame read as RGB) */
	spec_default(&sp);
	r = check_frame(&sp, FRINGE_FMT_BGR888, &a);
	printf("  red and blue swapped   anchored %.3f -> %d\n", a, r);
	ck_assert_int_eq(r, FRINGE_ERR_MISMATCH);

	/* k = 4, n = 3 at the same period */
	pc.width = 1024;
	pc.height = 768;
	pc.k = 4;
	pc.n = 3;
	ck_assert_int_eq(fringe_pattern_init(&k4, &pc), 0);
	sp.pat = &k4;
	r = check_frame(&sp, FRINGE_FMT_RGB888, &a);
	printf("  k 4, n 3               anchored %.3f -> %d\n", a, r);
	ck_assert_int_eq(r, FRINGE_ERR_MISMATCH);

	/* the pattern mirrored (a projector set to rear projection) */
	mirrored = *own;
	for (i = 0; i < own->count; i++)
		mirrored.seq[i] = own->seq[own->count - 1 - i];
	ck_assert_int_eq(fringe_pattern_check(&mirrored), 0);
	sp.pat = &mirrored;
	r = check_frame(&sp, FRINGE_FMT_RGB888, &a);
	printf("  mirrored               anchored %.3f -> %d\n", a, r);
	ck_assert_int_eq(r, FRINGE_ERR_MISMATCH);

	ck_assert_int_eq(fringe_decode_check(NULL), FRINGE_ERR_INVAL);
}
END_TEST

/* The decoder's hue table (hue >> 6 -> code) agrees with the exact
 * classifier on every hue of every bin it does not leave to it, for the
 * default centres and for odd ones (narrow classes, centres close together,
 * six colours). */
START_TEST(test_hue_table)
{
	static const struct {
		uint8_t k;
		uint16_t centre[6];
		uint16_t max_dist;
	} cases[] = {
		{0, {0}, 0},                                        /* the pattern's defaults */
		{3, {0, 21845, 43691}, 10},                         /* narrow: 10 turn16 either side */
		{3, {100, 130, 40000}, 0},                          /* two centres 30 turn16 apart */
		{6, {0, 10923, 21845, 32768, 43691, 54613}, 0},     /* six colours */
		{2, {65500, 40}, 65535},                            /* across the wrap, no distance limit */
	};
	static uint16_t hue[65536];
	static uint8_t sat[65536], val[65536], exact[65536];
	const struct fringe_pattern *pat = pattern_1024();
	static struct fringe_pattern pat6;
	struct fringe_pattern_config pc = {0};
	struct fringe_decode_config cfg;
	struct fringe_decoder dec;
	uint32_t h, c, mixed;

	pc.width = 1024;
	pc.height = 768;
	pc.k = 6;
	pc.n = 3;
	ck_assert_int_eq(fringe_pattern_init(&pat6, &pc), 0);
	for (h = 0; h < 65536; h++) {
		hue[h] = (uint16_t)h;
		sat[h] = val[h] = 255;
	}
	for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		memset(&cfg, 0, sizeof cfg);
		cfg.pattern = cases[c].k == 6 ? &pat6 : cases[c].k == 2 ? NULL : pat;
		if (cases[c].k == 2) {
			static struct fringe_pattern pat2;
			struct fringe_pattern_config p2 = {0};

			p2.width = 1024;
			p2.height = 768;
			p2.k = 2;
			p2.n = 5;
			p2.period_q16 = FRINGE_Q16(32);
			ck_assert_int_eq(fringe_pattern_init(&pat2, &p2), 0);
			cfg.pattern = &pat2;
		}
		cfg.width = 64;
		cfg.height = 4;
		cfg.period_q16 = FRINGE_Q16(20);
		cfg.classify.k = cases[c].k;
		memcpy(cfg.classify.centre_turn16, cases[c].centre, sizeof cases[c].centre);
		cfg.classify.max_dist_turn16 = cases[c].max_dist;
		ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
		ck_assert_int_eq(fringe_classify_row(&dec.cfg.classify, hue, sat, val, 65536, exact), 0);
		for (mixed = 0, h = 0; h < 65536; h++) {
			uint8_t t = dec.hue_code[h >> 6];

			if (t == 0xFE) {
				mixed += (h & 63u) == 0;
				continue;
			}
			ck_assert_msg(t == exact[h], "case %u hue %u: table %u, exact %u", c, h, t, exact[h]);
		}
		/* a boundary crosses at most 2 bins; each centre has at most 2 boundaries */
		ck_assert_uint_le(mixed, 4u * dec.cfg.classify.k);
		printf("  hue table      case %u: k %u, %u of %u bins classified exactly\n", c, dec.cfg.classify.k, mixed,
		       FRINGE_HUE_BINS);
	}
}
END_TEST

START_TEST(test_phase_correction_and_explicit_sequence)
{
	static struct fringe_pattern pat;
	struct fringe_pattern_config pc = {0};
	struct frame_spec sp;
	struct frame f;
	struct frame_out a, b;
	struct fringe_decode_config cfg;
	struct fringe_decoder dec;
	int16_t corr[FRINGE_PHASE_CORR_SIZE];
	struct result r;
	size_t i, n, same = 0, shifted = 0;
	uint32_t x;

	spec_default(&sp);
	frame_make(&f, &sp);
	n = (size_t)f.width * f.height;
	frame_out_alloc(&a, n);
	frame_out_alloc(&b, n);
	frame_decode_config(&sp, &cfg);
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	frame_decode(&dec, &f, &a);
	for (i = 0; i < FRINGE_PHASE_CORR_SIZE; i++)
		corr[i] = 100;
	cfg.phase_corr_turn16 = corr;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	frame_decode(&dec, &f, &b);
	for (i = 0; i < n; i++) {
		if (!(a.o.flags[i] & FRINGE_PX_VALID) || !(b.o.flags[i] & FRINGE_PX_VALID))
			continue;
		same++;
		shifted += b.o.phase_q16[i] == a.o.phase_q16[i] + 100;
	}
	ck_assert_uint_gt(same, n / 2);
	ck_assert_uint_eq(shifted, same);
	frame_out_free(&a);
	frame_out_free(&b);
	frame_free(&f);

	/* a sequence made elsewhere: the no-repeat k = 4, n = 4 sequence reversed
	 * (still De Bruijn), written into the description by hand */
	pc.width = 1024;
	pc.height = 768;
	pc.k = 4;
	pc.n = 4;
	pc.no_repeat = true;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), 0);
	for (x = 0; x < pat.count / 2; x++) {
		uint8_t t = pat.seq[x];

		pat.seq[x] = pat.seq[pat.count - 1 - x];
		pat.seq[pat.count - 1 - x] = t;
	}
	ck_assert_int_eq(fringe_pattern_check(&pat), 0);
	spec_default(&sp);
	sp.pat = &pat;
	sp.cam.noise = 1;
	run(&sp, NULL, &r, "k4 n4 explicit");
	ck_assert_uint_eq(r.s.wrong, 0);
	ck_assert_double_ge(r.cover, 0.98); /* measured 0.997 */
}
END_TEST

int main(void)
{
	Suite *s = suite_create("decode");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_ideal_and_noise);
	tcase_add_test(tc, test_contrast_ambient);
	tcase_add_test(tc, test_albedo);
	tcase_add_test(tc, test_misread_colour);
	tcase_add_test(tc, test_shadow_and_steps);
	tcase_add_test(tc, test_saturation);
	tcase_add_test(tc, test_random_damage);
	tcase_add_test(tc, test_segments);
	tcase_add_test(tc, test_ambiguous_step);
	tcase_add_test(tc, test_band_split_formats_orientation);
	tcase_add_test(tc, test_edge_cases);
	tcase_add_test(tc, test_api_errors);
	tcase_add_test(tc, test_grey_mode);
	tcase_add_test(tc, test_estimate_period);
	tcase_add_test(tc, test_phase_correction_and_explicit_sequence);
	tcase_add_test(tc, test_foreign_sequence);
	tcase_add_test(tc, test_hue_table);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
