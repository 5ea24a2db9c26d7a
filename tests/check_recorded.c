/* Recorded frames: crops of simulated camera frames (tests/data/, made by
 * tests/data/record.sh from the shipped scenes) decoded with libfringe
 * directly and compared with the renderer's true projector column.
 *
 * The decoder is set up as calibration does (host/src/calib/procedure.cpp),
 * but on the reference-plane crop only: period from fringe_estimate_period(),
 * hue centres as the circular mean of the hue of confidently decoded pixels
 * of each colour (two rounds). No compensation, no correction table: the
 * frames were taken under the plain pattern, so these numbers are the core
 * decoder's own on the thesis-like rig (gamma 2.2, crosstalk, noise, blur).
 *
 * Column error of a valid pixel: Phi * P - 0.5 - col (projector px), with
 * Phi its absolute phase in fringes. A wrong order is |error| > P / 2.
 * Bounds are regression bounds with a margin over what was measured (all in
 * the table `bounds` below); CHECK_RECORDED_VERBOSE=1 prints every crop's
 * numbers. Runs from tests/ (reads data/...). */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fringe/fringe.h"
#include "common/pnm.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define DATA "data/"
#define MAX_CROPS 32

/* Regression bounds per crop (see the report of the commit that set them for
 * the measured values; tighten them when the decoder improves).
 *   coverage_min   valid pixels / lit pixels (finite truth)
 *   mean_abs_max   mean |column error| of the right-order valid pixels, projector px
 *   max_max        largest |column error| of right-order valid pixels away from
 *                  truth discontinuities (both neighbours along the line within
 *                  2 projector px of the pixel's column), projector px
 *   wrong_max      wrong-order pixels / valid pixels (0 on planes: none allowed)
 *   false_max      valid pixels where the truth says unlit / valid pixels */
struct bound {
	const char *name;
	int plane;
	double coverage_min, mean_abs_max, max_max, wrong_max, false_max;
};
static const struct bound bounds[] = {
	/* name          plane  cov    mean-abs  max    wrong   false     measured (plain pattern, seed 1):
	                                                                  coverage, mean-abs, max px, wrong */
	/* coverage: the partial fringes at each line's ends (the crop's sides, a shadow reaching
	   them) are LINE_END, not valid: 1 to 3 points less than when they were extrapolated, 12
	   on step_shadow, whose lit part ends in the shadow */
	{ "plane_0",     1,     0.89,  0.45,     1.2,   0,      0 },     /* 91.7 %, 0.362, 0.700, 0 */
	{ "plane_20",    1,     0.89,  0.55,     1.3,   0,      0 },     /* 91.6 %, 0.432, 0.795, 0 */
	{ "plane_40",    1,     0.90,  0.40,     1.6,   0,      0 },     /* 93.0 %, 0.307, 1.158, 0 */
	/* cuboid: the fringe straddling the beam's fold (brightness changes inside one fringe) */
	{ "cuboid",      0,     0.36,  0.45,     2.6,   0.002,  0.002 }, /* 38.7 %, 0.338, 2.193, 0 */
	{ "beam",        0,     0.90,  0.58,     2.1,   0.002,  0.002 }, /* 93.0 %, 0.460, 1.641, 0 */
	{ "fan_blade",   0,     0.86,  0.30,     0.9,   0.002,  0.002 }, /* 89.3 %, 0.225, 0.571, 0 */
	{ "step",        0,     0.74,  0.45,     0.9,   0.002,  0.002 }, /* 76.4 %, 0.331, 0.657, 0 */
	/* step_shadow: the half fringe beside the shadow is kept into the blurred shadow edge,
	   where the truth (pixel centres) says unlit: 224 of 6863 pixels, column error < 1.3 px */
	{ "step_shadow", 0,     0.85,  0.50,     1.6,   0.001,  0.04 },  /* 87.8 %, 0.392, 1.253, 0, 3.2 % */
	{ "sphere",      0,     0.60,  0.35,     0.9,   0.002,  0.002 }, /* 62.2 %, 0.279, 0.692, 0 */
	{ "coloured",    0,     0.45,  0.48,     2.1,   0.012,  0.002 }, /* 48.1 %, 0.374, 1.622, 63 of 11833 */
	{ "gauge_block", 0,     0.73,  0.48,     0.9,   0.002,  0.002 }, /* 75.0 %, 0.369, 0.698, 0 */
};

#define N_BOUNDS ((int)(sizeof bounds / sizeof bounds[0]))

struct crop {
	char name[128], scene[64], frame[192], col[192];
};

static struct {
	int loaded;
	struct fringe_pattern pat;
	struct crop crops[MAX_CROPS];
	int n;
	uint32_t period_q16;
	uint16_t centre[FRINGE_MAX_K];
} g;

/* --- tests/data/pattern.txt ------------------------------------------------ */

static void load_pattern(struct fringe_pattern *pat)
{
	FILE *f = fopen(DATA "pattern.txt", "r");
	char key[32], val[FRINGE_MAX_FRINGES + 1];
	int have = 0;

	ck_assert_msg(f != NULL, "cannot open tests/" DATA "pattern.txt (run from tests/)");
	memset(pat, 0, sizeof(*pat));
	while (fscanf(f, "%31s", key) == 1) {
		if (!strcmp(key, "colors")) {
			int i, c;

			for (i = 0; i < 3 * pat->k; i++) {
				ck_assert_int_eq(fscanf(f, "%d", &c), 1);
				pat->colors[i / 3][i % 3] = (uint8_t)c;
			}
			have |= 1;
			continue;
		}
		ck_assert_int_eq(fscanf(f, "%8192s", val), 1);
		if (!strcmp(key, "width"))
			pat->width = (uint32_t)atoi(val);
		else if (!strcmp(key, "height"))
			pat->height = (uint32_t)atoi(val);
		else if (!strcmp(key, "orientation"))
			pat->orientation = strcmp(val, "horizontal") ? FRINGE_VERTICAL : FRINGE_HORIZONTAL;
		else if (!strcmp(key, "period_px"))
			pat->period_q16 = (uint32_t)FRINGE_Q16(atof(val));
		else if (!strcmp(key, "k"))
			pat->k = (uint8_t)atoi(val);
		else if (!strcmp(key, "n"))
			pat->n = (uint8_t)atoi(val);
		else if (!strcmp(key, "v_lo"))
			pat->v_lo = (uint8_t)atoi(val);
		else if (!strcmp(key, "v_hi"))
			pat->v_hi = (uint8_t)atoi(val);
		else if (!strcmp(key, "count"))
			pat->count = (uint32_t)atoi(val);
		else if (!strcmp(key, "sequence")) {
			size_t i, len = strlen(val);

			ck_assert_uint_le(len, FRINGE_MAX_FRINGES);
			for (i = 0; i < len; i++)
				pat->seq[i] = (uint8_t)(val[i] - '0');
			ck_assert_uint_eq(len, pat->count);
			have |= 2;
		}
	}
	fclose(f);
	ck_assert_int_eq(have, 3);
	ck_assert_int_eq(fringe_pattern_check(pat), 0);
}

/* --- tests/data/MANIFEST ---------------------------------------------------- */

static void load_manifest(void)
{
	FILE *f = fopen(DATA "MANIFEST", "r");
	char line[1024];

	ck_assert_msg(f != NULL, "cannot open tests/" DATA "MANIFEST");
	g.n = 0;
	while (fgets(line, sizeof line, f)) {
		char file[128], kind[16], scene[64], name[128], *slash, *dot;
		struct crop *c;
		int i;

		if (line[0] == '#' || sscanf(line, "%127s %15s %63s", file, kind, scene) != 3)
			continue;
		if (strcmp(kind, "frame") != 0)
			continue;
		ck_assert_int_lt(g.n, MAX_CROPS);
		c = &g.crops[g.n++];
		slash = strrchr(file, '/');
		snprintf(name, sizeof name, "%s", slash ? slash + 1 : file);
		dot = strrchr(name, '.');
		if (dot)
			*dot = 0;
		memcpy(c->name, name, sizeof name);
		snprintf(c->scene, sizeof c->scene, "%s", scene);
		snprintf(c->frame, sizeof c->frame, DATA "%s", file);
		snprintf(c->col, sizeof c->col, DATA "crops/%s.col.pfm", name);
		for (i = 0; i < g.n - 1; i++)
			ck_assert_str_ne(g.crops[i].name, c->name);
	}
	fclose(f);
	ck_assert_msg(g.n >= 1, "no frame lines in the MANIFEST");
}

static const struct bound *bound_of(const char *name)
{
	size_t i;

	for (i = 0; i < sizeof bounds / sizeof bounds[0]; i++)
		if (!strcmp(bounds[i].name, name))
			return &bounds[i];
	return NULL;
}

/* --- decoding ---------------------------------------------------------------- */

struct planes {
	uint32_t *phase;
	uint8_t *flags, *quality, *code;
	uint16_t *norm, *wrapped, *order;
	struct fringe_decode_out o;
};

static void planes_alloc(struct planes *p, size_t n)
{
	p->phase = malloc(n * 4);
	p->flags = malloc(n);
	p->quality = malloc(n);
	p->code = malloc(n);
	p->norm = malloc(n * 2);
	p->wrapped = malloc(n * 2);
	p->order = malloc(n * 2);
	ck_assert(p->phase && p->flags && p->quality && p->code && p->norm && p->wrapped && p->order);
	memset(&p->o, 0, sizeof p->o);
	p->o.phase_q16 = p->phase;
	p->o.flags = p->flags;
	p->o.quality = p->quality;
	p->o.code = p->code;
	p->o.norm_q15 = p->norm;
	p->o.wrapped_turn16 = p->wrapped;
	p->o.order = p->order;
}

static void planes_free(struct planes *p)
{
	free(p->phase);
	free(p->flags);
	free(p->quality);
	free(p->code);
	free(p->norm);
	free(p->wrapped);
	free(p->order);
}

static struct fringe_image view(const struct pnm_image *im)
{
	struct fringe_image v;

	v.data = im->u8;
	v.width = im->width;
	v.height = im->height;
	v.stride = 3 * im->width;
	v.format = FRINGE_FMT_RGB888;
	return v;
}

static void decode(const struct pnm_image *im, const uint16_t *centre, struct planes *p)
{
	struct fringe_decode_config cfg;
	struct fringe_decoder dec;
	struct fringe_image v = view(im);
	size_t ws;
	void *work;
	int32_t r;
	int i;

	memset(&cfg, 0, sizeof cfg);
	cfg.pattern = &g.pat;
	cfg.width = im->width;
	cfg.height = im->height;
	cfg.period_q16 = g.period_q16;
	cfg.classify.k = g.pat.k;
	for (i = 0; i < g.pat.k; i++)
		cfg.classify.centre_turn16[i] = centre[i];
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ws = fringe_decode_workspace_size(&dec);
	work = malloc(ws);
	ck_assert(work != NULL);
	r = fringe_decode_lines(&dec, &v, 0, im->height, work, ws, &p->o);
	free(work);
	ck_assert_int_ge(r, 0);
}

static void read_crop(const struct crop *c, struct pnm_image *im, struct pnm_image *col)
{
	char err[256];

	ck_assert_msg(pnm_read(c->frame, im, err, sizeof err) == 0, "%s", err);
	ck_assert_msg(pnm_read(c->col, col, err, sizeof err) == 0, "%s", err);
	ck_assert_uint_eq(im->channels, 3);
	ck_assert_uint_eq(im->maxval, 255);
	ck_assert_uint_eq(col->channels, 1);
	ck_assert_ptr_nonnull(col->f32);
	ck_assert_uint_eq(col->width, im->width);
	ck_assert_uint_eq(col->height, im->height);
}

/* Period and hue centres on the reference crop (the MANIFEST's first). */
static void setup(void)
{
	struct pnm_image im, col;
	struct fringe_image v;
	struct planes p;
	size_t ws, n;
	void *work;
	uint16_t *hue;
	uint8_t *sat, *val;
	uint32_t i, y;
	int round, c;

	if (g.loaded)
		return;
	load_pattern(&g.pat);
	load_manifest();
	read_crop(&g.crops[0], &im, &col);
	v = view(&im);
	ws = fringe_estimate_period_workspace_size(im.width);
	work = malloc(ws);
	ck_assert_int_eq(fringe_estimate_period(&v, g.pat.orientation, work, ws, &g.period_q16), 0);
	free(work);
	for (c = 0; c < g.pat.k; c++) {
		uint8_t s, vv;

		fringe_rgb_to_hsv(g.pat.colors[c][0], g.pat.colors[c][1], g.pat.colors[c][2], &g.centre[c], &s, &vv);
	}
	n = (size_t)im.width * im.height;
	planes_alloc(&p, n);
	hue = malloc(im.width * 2);
	sat = malloc(im.width);
	val = malloc(im.width);
	for (round = 0; round < 2; round++) {
		double cs[FRINGE_MAX_K] = {0}, sn[FRINGE_MAX_K] = {0};
		long cnt[FRINGE_MAX_K] = {0};

		decode(&im, g.centre, &p);
		for (y = 0; y < im.height; y++) {
			ck_assert_int_eq(fringe_rgb_to_hsv_row(im.u8 + (size_t)y * v.stride, FRINGE_FMT_RGB888, im.width,
							       hue, sat, val),
					 0);
			for (i = 0; i < im.width; i++) {
				size_t k = (size_t)y * im.width + i;
				double a;

				if (!(p.flags[k] & FRINGE_PX_VALID) || p.order[k] >= g.pat.count)
					continue;
				if (p.norm[k] < 16384 || sat[i] < 40 || val[i] < 24)
					continue;
				c = g.pat.seq[p.order[k]];
				a = hue[i] * (2 * M_PI / 65536.0);
				cs[c] += cos(a);
				sn[c] += sin(a);
				cnt[c]++;
			}
		}
		for (c = 0; c < g.pat.k; c++) {
			double a;

			ck_assert_int_ge(cnt[c], 100);
			a = atan2(sn[c], cs[c]);
			if (a < 0)
				a += 2 * M_PI;
			g.centre[c] = (uint16_t)((long)floor(a * 65536.0 / (2 * M_PI) + 0.5) & 0xFFFF);
		}
	}
	free(hue);
	free(sat);
	free(val);
	planes_free(&p);
	pnm_free(&im);
	pnm_free(&col);
	g.loaded = 1;
}

struct score {
	long lit, valid, valid_lit, wrong, false_valid, right, interior;
	double sum_abs, max_abs, sum;
};

static void score_crop(const struct crop *c, struct score *s)
{
	struct pnm_image im, col;
	struct planes p;
	double P = g.pat.period_q16 / 65536.0;
	uint32_t x, y;

	read_crop(c, &im, &col);
	planes_alloc(&p, (size_t)im.width * im.height);
	decode(&im, g.centre, &p);
	memset(s, 0, sizeof(*s));
	for (y = 0; y < im.height; y++) {
		for (x = 0; x < im.width; x++) {
			size_t k = (size_t)y * im.width + x;
			double t = col.f32[k], e, a;
			int valid = (p.flags[k] & FRINGE_PX_VALID) != 0;

			if (valid) {
				ck_assert_uint_ne(p.phase[k], FRINGE_PHASE_INVALID);
				s->valid++;
			}
			if (!isfinite(t)) {
				s->false_valid += valid;
				continue;
			}
			s->lit++;
			if (!valid)
				continue;
			s->valid_lit++;
			e = p.phase[k] / 65536.0 * P - 0.5 - t;
			a = fabs(e);
			if (a > P / 2) {
				s->wrong++;
				continue;
			}
			s->right++;
			s->sum += e;
			s->sum_abs += a;
			/* Away from truth discontinuities along the line. */
			if (x > 0 && x + 1 < im.width && fabs(col.f32[k - 1] - t) < 2 && fabs(col.f32[k + 1] - t) < 2) {
				s->interior++;
				if (a > s->max_abs)
					s->max_abs = a;
			}
		}
	}
	planes_free(&p);
	pnm_free(&im);
	pnm_free(&col);
}

START_TEST(test_pattern_matches_generator)
{
	/* The recorded pattern is the library's default: if the generator
	 * changes, the recordings are stale (tests/data/record.sh). */
	struct fringe_pattern def;
	struct fringe_pattern_config pc;
	int i;

	setup();
	memset(&pc, 0, sizeof pc);
	pc.width = g.pat.width;
	pc.height = g.pat.height;
	ck_assert_int_eq(fringe_pattern_init(&def, &pc), 0);
	printf("check_recorded: reference %s: camera period %.3f px, hue centres", g.crops[0].name,
	       g.period_q16 / 65536.0);
	for (i = 0; i < g.pat.k; i++)
		printf(" %.1f", g.centre[i] * (360.0 / 65536.0));
	printf(" deg\n");
	fflush(stdout);
	ck_assert_uint_eq(def.count, g.pat.count);
	ck_assert_uint_eq(def.period_q16, g.pat.period_q16);
	ck_assert_uint_eq(def.k, g.pat.k);
	ck_assert_uint_eq(def.n, g.pat.n);
	ck_assert_msg(memcmp(def.seq, g.pat.seq, def.count) == 0,
		      "fringe_pattern_init's default sequence differs from tests/data/pattern.txt: re-record");
	ck_assert_msg(memcmp(def.colors, g.pat.colors, sizeof def.colors) == 0, "default colours differ");
	/* The reference measurement itself: the rig's camera sees the 16 px
	 * projector period as about 20.4 camera px at the centre of the view
	 * (fringe compensate/calibrate measure 20.43-20.51 on the full frame). */
	ck_assert_msg(g.period_q16 > FRINGE_Q16(19.5) && g.period_q16 < FRINGE_Q16(21.5), "period %.3f",
		      g.period_q16 / 65536.0);
}
END_TEST

START_TEST(test_crop)
{
	const struct crop *c;
	const struct bound *b;
	struct score s;
	double coverage, mean_abs, wrong_rate, false_rate;

	setup();
	ck_assert_msg(_i < g.n, "bounds for %d crops, %d recorded", N_BOUNDS, g.n);
	c = &g.crops[_i];
	b = bound_of(c->name);
	ck_assert_msg(b != NULL, "crop %s has no bounds in check_recorded.c", c->name);
	score_crop(c, &s);
	ck_assert_msg(s.lit > 1000, "%s: only %ld lit pixels", c->name, s.lit);
	coverage = (double)s.valid_lit / (double)s.lit;
	mean_abs = s.right ? s.sum_abs / (double)s.right : 0;
	wrong_rate = s.valid ? (double)s.wrong / (double)s.valid : 0;
	false_rate = s.valid ? (double)s.false_valid / (double)s.valid : 0;
	printf("check_recorded: %-12s %-12s lit %5ld valid %5ld coverage %5.1f %%  mean %+.3f  mean-abs %.3f  "
	       "max %.3f px  wrong %ld  false-valid %ld\n",
	       c->name, c->scene, s.lit, s.valid, 100 * coverage, s.right ? s.sum / (double)s.right : 0, mean_abs,
	       s.max_abs, s.wrong, s.false_valid);
	fflush(stdout);
	ck_assert_msg(coverage >= b->coverage_min, "%s: coverage %.3f < %.3f", c->name, coverage, b->coverage_min);
	ck_assert_msg(mean_abs <= b->mean_abs_max, "%s: mean-abs column error %.3f px > %.3f", c->name, mean_abs,
		      b->mean_abs_max);
	ck_assert_msg(s.max_abs <= b->max_max, "%s: max column error %.3f px > %.3f", c->name, s.max_abs, b->max_max);
	if (b->plane)
		ck_assert_msg(s.wrong == 0 && s.false_valid == 0, "%s: %ld wrong orders, %ld valid unlit on a plane",
			      c->name, s.wrong, s.false_valid);
	ck_assert_msg(wrong_rate <= b->wrong_max, "%s: wrong-order rate %.4f > %.4f", c->name, wrong_rate,
		      b->wrong_max);
	ck_assert_msg(false_rate <= b->false_max, "%s: valid-but-unlit rate %.4f > %.4f", c->name, false_rate,
		      b->false_max);
}
END_TEST

START_TEST(test_every_crop_has_bounds)
{
	int i;

	setup();
	for (i = 0; i < g.n; i++)
		ck_assert_msg(bound_of(g.crops[i].name) != NULL, "crop %s has no bounds", g.crops[i].name);
	ck_assert_int_eq(g.n, N_BOUNDS);
	ck_assert_str_eq(g.crops[0].name, "plane_0");
}
END_TEST

START_TEST(test_pnm_reader_rejects_bad_files)
{
	struct pnm_image im;
	char err[256];
	FILE *f;
	const char *path = "check_recorded.tmp.pgm";

	ck_assert_int_eq(pnm_read("data/no-such-file.ppm", &im, err, sizeof err), -1);
	ck_assert_ptr_nonnull(strstr(err, "no-such-file"));
	f = fopen(path, "wb");
	ck_assert_ptr_nonnull(f);
	fputs("P5\n4 2\n255\nabc", f); /* 3 of 8 bytes */
	fclose(f);
	ck_assert_int_eq(pnm_read(path, &im, err, sizeof err), -1);
	ck_assert_ptr_nonnull(strstr(err, "truncated"));
	f = fopen(path, "wb");
	fputs("P5\n# a comment\n2 1\n65535\n", f);
	fputc(0x12, f);
	fputc(0x34, f);
	fputc(0xAB, f);
	fputc(0xCD, f);
	fclose(f);
	ck_assert_int_eq(pnm_read(path, &im, err, sizeof err), 0);
	ck_assert_uint_eq(im.u16[0], 0x1234);
	ck_assert_uint_eq(im.u16[1], 0xABCD);
	pnm_free(&im);
	f = fopen(path, "wb");
	fputs("Pf\n1 2\n1.0\n", f); /* big-endian: top row 2.0 stored last */
	fputc(0x3F, f), fputc(0x80, f), fputc(0, f), fputc(0, f);
	fputc(0x40, f), fputc(0x00, f), fputc(0, f), fputc(0, f);
	fclose(f);
	ck_assert_int_eq(pnm_read(path, &im, err, sizeof err), 0);
	ck_assert(im.f32[0] == 2.0f && im.f32[1] == 1.0f);
	pnm_free(&im);
	f = fopen(path, "wb");
	fputs("P3\n1 1\n255\n0 0 0\n", f);
	fclose(f);
	ck_assert_int_eq(pnm_read(path, &im, err, sizeof err), -1);
	remove(path);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("recorded");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_pnm_reader_rejects_bad_files);
	tcase_add_test(tc, test_pattern_matches_generator);
	tcase_add_test(tc, test_every_crop_has_bounds);
	tcase_add_loop_test(tc, test_crop, 0, N_BOUNDS);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
