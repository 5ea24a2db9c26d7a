/* The per-pixel paths (libfringe/src/simd*.c): every SIMD row kernel this
 * build and CPU have against the C reference kernel on the same inputs
 * (every width 1..257, unaligned starts, the whole HSV cube), no write
 * outside what a kernel may write, and every recorded crop decoded by
 * every path to the same bytes in every output plane (RGB and BGR with odd
 * strides, columns, grey mode, the four demodulations, a phase correction
 * table). Under FRINGE_QUICK=1 (valgrind) the cube is sampled. Runs from
 * tests/ (reads data/crops/). */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../libfringe/src/internal.h"
#include "common/pnm.h"

#define MAXW 257
#define GUARD 0xA5

static const uint32_t all_paths[] = {FRINGE_SIMD_C, FRINGE_SIMD_AVX2, FRINGE_SIMD_SSE41, FRINGE_SIMD_NEON};
#define NPATHS (sizeof(all_paths) / sizeof(all_paths[0]))

static uint64_t rng = 88172645463325252ull;

static uint32_t rnd(void)
{
	rng ^= rng << 13;
	rng ^= rng >> 7;
	rng ^= rng << 17;
	return (uint32_t)(rng >> 11);
}

static int quick(void)
{
	const char *q = getenv("FRINGE_QUICK");

	return q && *q && strcmp(q, "0");
}

/* --- the paths ------------------------------------------------------------- */

START_TEST(test_paths)
{
	struct fringe_decode_config cfg = {0};
	struct fringe_decoder dec;
	static struct fringe_pattern pat;
	struct fringe_pattern_config pc = {0};
	const char *best;
	size_t i;

	ck_assert_str_eq(fringe_simd_name(FRINGE_SIMD_C), "c");
	ck_assert_ptr_null(fringe_simd_name(99));
	best = fringe_simd_arch();
	ck_assert_str_eq(best, fringe_simd_name(FRINGE_SIMD_AUTO));
#if defined(__x86_64__)
	__builtin_cpu_init();
	ck_assert_str_eq(best, __builtin_cpu_supports("avx2") ? "avx2" : __builtin_cpu_supports("sse4.1") ? "sse4.1" : "c");
	ck_assert_ptr_null(fringe_simd_name(FRINGE_SIMD_NEON));
#elif defined(__aarch64__)
	ck_assert_str_eq(best, "neon");
	ck_assert_ptr_null(fringe_simd_name(FRINGE_SIMD_AVX2));
	ck_assert_ptr_null(fringe_simd_name(FRINGE_SIMD_SSE41));
#endif
	pc.width = 1024;
	pc.height = 768;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), 0);
	cfg.pattern = &pat;
	cfg.width = 64;
	cfg.height = 8;
	cfg.period_q16 = 20u << 16;
	/* AUTO resolves to the best path; a path the CPU lacks and an unknown one are refused */
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ck_assert_str_eq(fringe_simd_name(dec.cfg.simd), best);
	for (i = 0; i < NPATHS; i++) {
		cfg.simd = all_paths[i];
		ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), fringe_simd_name(all_paths[i]) ? 0 : FRINGE_ERR_INVAL);
	}
	cfg.simd = 99;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), FRINGE_ERR_INVAL);
}
END_TEST

/* --- gather + HSV + classify ------------------------------------------------ */

/* A decoder for classifier cfg (k centres from the pattern's colours, or
 * the given ones); its classifier and bin table feed the row kernels. */
static void classifier_decoder(struct fringe_decoder *dec, struct fringe__classifier *cls, uint32_t k,
			       const uint16_t *centres, uint8_t sat_min, uint8_t val_min, uint16_t max_dist)
{
	static struct fringe_pattern pat;
	struct fringe_pattern_config pc = {0};
	struct fringe_decode_config cfg = {0};
	uint32_t i;

	pc.width = 320; /* 20 fringes of 16 px: within k^n = 27 or 36 windows */
	pc.height = 8;
	pc.k = (uint8_t)k;
	pc.n = k >= 5 ? 2 : 3;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), 0);
	cfg.pattern = &pat;
	cfg.width = 64;
	cfg.height = 8;
	cfg.period_q16 = 20u << 16;
	cfg.classify.sat_min = sat_min;
	cfg.classify.val_min = val_min;
	cfg.classify.max_dist_turn16 = max_dist;
	for (i = 0; centres && i < k; i++)
		cfg.classify.centre_turn16[i] = centres[i];
	ck_assert_int_eq(fringe_decoder_init(dec, &cfg), 0);
	cls->k = dec->cfg.classify.k;
	for (i = 0; i < cls->k; i++)
		cls->centre[i] = dec->cfg.classify.centre_turn16[i];
	cls->sat_min = dec->cfg.classify.sat_min;
	cls->val_min = dec->cfg.classify.val_min;
	cls->max_dist = dec->cfg.classify.max_dist_turn16;
}

/* Runs kernel k and C on the same n pixels at src (RGB or BGR), outputs at
 * offset off of guarded buffers; asserts equal outputs and intact guards. */
static void gather_cmp(const struct fringe__kernels *k, const struct fringe__gather_row *g, const uint8_t *src,
		       uint32_t n, uint32_t off)
{
	static uint8_t out[2][3][MAXW + 64], guard[MAXW + 64];
	uint32_t p, i;

	memset(out, GUARD, sizeof(out));
	memset(guard, GUARD, sizeof(guard));
	fringe__gather_row_c(g, src, 3, n, out[0][0] + off, out[0][1] + off, out[0][2] + off);
	k->gather_row(g, src, 3, n, out[1][0] + off, out[1][1] + off, out[1][2] + off);
	for (p = 0; p < 3; p++) {
		if (memcmp(out[0][p], out[1][p], sizeof(out[0][p])) != 0)
			for (i = 0; i < n; i++)
				if (out[0][p][off + i] != out[1][p][off + i])
					ck_abort_msg("%s gather: plane %u pixel %u of %u (offset %u): %u, C %u (RGB %u %u %u)",
						     k->name, p, i, n, off, out[1][p][off + i], out[0][p][off + i], src[3 * i],
						     src[3 * i + 1], src[3 * i + 2]);
		ck_assert(!memcmp(out[1][p], guard, off));
		ck_assert(!memcmp(out[1][p] + off + n, guard, sizeof(guard) - off - n));
	}
}

START_TEST(test_gather_widths)
{
	static uint8_t src[3 * MAXW + 8];
	struct fringe_decoder dec;
	struct fringe__classifier cls;
	struct fringe__gather_row g;
	uint32_t p, n, off, i, fmt;

	classifier_decoder(&dec, &cls, 3, NULL, 0, 0, 0);
	g.cls = &cls;
	g.hue_code = dec.hue_code;
	g.sat_max = 250;
	for (p = 0; p < NPATHS; p++) {
		const struct fringe__kernels *k = fringe__kernels_of(all_paths[p]);

		if (!k)
			continue;
		for (fmt = 0; fmt < 2; fmt++) {
			g.ri = fmt ? 2 : 0;
			for (n = 1; n <= MAXW; n++)
				for (off = 0; off < 4; off++) {
					/* unaligned source: start at byte off */
					for (i = 0; i < 3 * n; i++)
						src[off + i] = (uint8_t)(rnd() & 1 ? rnd() : (rnd() & 1) * 255);
					gather_cmp(k, &g, src + off, n, off);
				}
		}
	}
}
END_TEST

/* Every RGB colour through every path with the pattern's colours as
 * centres; with six centres, a narrow max_dist and high S and V gates, and
 * centres across the hue's wrap every fifth R and G value. */
START_TEST(test_gather_cube)
{
	static const uint16_t six[6] = {0, 10923, 21845, 32768, 43691, 54613};
	static const uint16_t wrapping[3] = {65000, 400, 30000};
	static uint8_t row[3 * 256];
	struct fringe_decoder dec;
	struct fringe__classifier cls;
	struct fringe__gather_row g;
	uint32_t c, p, r, gg, b, step;

	for (c = 0; c < 4; c++) {
		/* the default classifier on the whole cube, the others on every 5th R and G */
		step = quick() ? 7 : c == 0 ? 1 : 5;
		if (c == 0)
			classifier_decoder(&dec, &cls, 3, NULL, 0, 0, 0);
		else if (c == 1)
			classifier_decoder(&dec, &cls, 6, six, 0, 0, 0);
		else if (c == 2)
			classifier_decoder(&dec, &cls, 3, NULL, 120, 200, 3000);
		else
			classifier_decoder(&dec, &cls, 3, wrapping, 1, 1, 0);
		g.cls = &cls;
		g.hue_code = dec.hue_code;
		g.sat_max = 200;
		g.ri = c & 1 ? 2 : 0;
		for (p = 0; p < NPATHS; p++) {
			const struct fringe__kernels *k = fringe__kernels_of(all_paths[p]);

			if (!k || k->simd == FRINGE_SIMD_C)
				continue;
			for (r = 0; r < 256; r += step)
				for (gg = 0; gg < 256; gg += step) {
					for (b = 0; b < 256; b++) {
						row[3 * b] = (uint8_t)r;
						row[3 * b + 1] = (uint8_t)gg;
						row[3 * b + 2] = (uint8_t)b;
					}
					gather_cmp(k, &g, row, 256, 0);
				}
		}
	}
}
END_TEST

/* --- low-pass filter ---------------------------------------------------------- */

START_TEST(test_filter_widths)
{
	static uint8_t v[MAXW + FRINGE_MAX_TAPS + 8];
	static uint16_t out[2][MAXW + 32];
	static uint32_t acc[MAXW];
	static const uint32_t sigmas_q16[] = {0, 1u << 14, 1u << 16, 150000, 5u << 16, 20u << 16};
	uint16_t kernel[FRINGE_MAX_TAPS];
	uint32_t p, s, n, off, i, taps;

	for (p = 0; p < NPATHS; p++) {
		const struct fringe__kernels *k = fringe__kernels_of(all_paths[p]);

		if (!k)
			continue;
		for (s = 0; s < sizeof(sigmas_q16) / sizeof(sigmas_q16[0]); s++) {
			taps = fringe__gauss_kernel(sigmas_q16[s], kernel);
			for (n = 1; n <= MAXW; n++)
				for (off = 0; off < 3; off++) {
					for (i = 0; i < n + taps + off; i++)
						v[i] = (uint8_t)(rnd() & 3 ? rnd() : (rnd() & 1) * 255);
					memset(out, GUARD, sizeof(out));
					fringe__filter_q8(v + off, n, kernel, taps, acc, out[0] + off);
					k->filter_row(v + off, n, kernel, taps, acc, out[1] + off);
					for (i = 0; i < MAXW + 32; i++)
						if (out[0][i] != out[1][i])
							ck_abort_msg("%s filter: taps %u width %u offset %u: entry %u is %u, C %u",
								     k->name, taps, n, off, i, out[1][i], out[0][i]);
				}
		}
	}
}
END_TEST

/* --- arccos half period -------------------------------------------------------- */

START_TEST(test_demod_widths)
{
	static uint16_t vf[MAXW + FRINGE__ROW_PAD];
	static uint16_t nq[2][MAXW + FRINGE__ROW_PAD + 8], wq[2][MAXW + FRINGE__ROW_PAD + 8];
	static uint8_t mq[2][MAXW + FRINGE__ROW_PAD + 8];
	uint32_t p, n, j0, i, trial;

	for (p = 0; p < NPATHS; p++) {
		const struct fringe__kernels *k = fringe__kernels_of(all_paths[p]);

		if (!k)
			continue;
		for (trial = 0; trial < 3000; trial++) {
			struct fringe__demod_seg s;
			uint32_t a = rnd() & 0xFFFF, b = rnd() & 0xFFFF;

			if (trial % 7 == 0)
				b = a; /* no modulation */
			s.U = FRINGE__MAX(a, b);
			s.L = FRINGE__MIN(a, b);
			s.modv = s.U - s.L;
			s.recip = s.modv ? (1u << 31) / s.modv : 0;
			s.mod8 = FRINGE__MIN((s.modv + 128u) >> 8, 255u);
			s.rising = trial & 1;
			n = 1 + trial % MAXW;
			j0 = rnd() % 5;
			for (i = 0; i < MAXW + FRINGE__ROW_PAD; i++) /* around and beyond [L, U] */
				vf[i] = (uint16_t)(rnd() & 3 ? s.L + rnd() % (s.modv + 1) : rnd() & 0xFFFF);
			memset(nq, GUARD, sizeof(nq));
			memset(wq, GUARD, sizeof(wq));
			memset(mq, GUARD, sizeof(mq));
			fringe__demod_seg_c(&s, vf, j0, j0 + n, nq[0], wq[0], mq[0]);
			k->demod_seg(&s, vf, j0, j0 + n, nq[1], wq[1], mq[1]);
			for (i = j0; i < j0 + n; i++)
				if (nq[0][i] != nq[1][i] || wq[0][i] != wq[1][i] || mq[0][i] != mq[1][i])
					ck_abort_msg("%s demod: U %u L %u rising %d pixel %u of [%u, %u): N %u phase %u mod %u, "
						     "C %u %u %u", k->name, s.U, s.L, s.rising, i, j0, j0 + n, nq[1][i],
						     wq[1][i], mq[1][i], nq[0][i], wq[0][i], mq[0][i]);
			/* nothing before j0, nothing from j1 + FRINGE__ROW_PAD - 1 on */
			for (i = 0; i < sizeof(mq[0]); i++)
				if (i < j0 || i >= j0 + n + FRINGE__ROW_PAD - 1) {
					ck_assert_uint_eq(mq[1][i], GUARD);
					ck_assert_uint_eq(nq[1][i], GUARD * 0x101u);
					ck_assert_uint_eq(wq[1][i], GUARD * 0x101u);
				}
		}
	}
}
END_TEST

/* Every N of one half period: the arccos of each path at all 32769 Q15 values. */
START_TEST(test_demod_all_n)
{
	static uint16_t vf[32768 + 1 + FRINGE__ROW_PAD], nq[2][32769 + FRINGE__ROW_PAD], wq[2][32769 + FRINGE__ROW_PAD];
	static uint8_t mq[2][32769 + FRINGE__ROW_PAD];
	struct fringe__demod_seg s;
	uint32_t p, i, rising;

	/* U - L = 32768 and v = L + i: N = i exactly */
	s.L = 1000;
	s.U = 1000 + 32768;
	s.modv = 32768;
	s.recip = (1u << 31) / s.modv;
	s.mod8 = 128;
	for (i = 0; i <= 32768; i++)
		vf[i] = (uint16_t)(s.L + i);
	for (p = 0; p < NPATHS; p++) {
		const struct fringe__kernels *k = fringe__kernels_of(all_paths[p]);

		if (!k)
			continue;
		for (rising = 0; rising < 2; rising++) {
			s.rising = rising;
			fringe__demod_seg_c(&s, vf, 0, 32769, nq[0], wq[0], mq[0]);
			k->demod_seg(&s, vf, 0, 32769, nq[1], wq[1], mq[1]);
			for (i = 0; i <= 32768; i++) {
				ck_assert_uint_eq(nq[0][i], i);
				if (wq[0][i] != wq[1][i])
					ck_abort_msg("%s demod: N %u rising %u: phase %u, C %u", k->name, i, rising, wq[1][i],
						     wq[0][i]);
			}
		}
	}
}
END_TEST

/* --- output row ------------------------------------------------------------------ */

struct px_planes {
	uint32_t phase[MAXW + 40];
	uint8_t flags[MAXW + 40], quality[MAXW + 40], code[MAXW + 40];
	uint16_t norm[MAXW + 40], wrapped[MAXW + 40], order[MAXW + 40];
};

static void px_outputs(struct fringe__px_row *r, struct px_planes *o, uint32_t off, uint32_t mask)
{
	memset(o, GUARD, sizeof(*o));
	r->phase = mask & 1 ? o->phase + off : NULL;
	r->flags = mask & 2 ? o->flags + off : NULL;
	r->quality = mask & 4 ? o->quality + off : NULL;
	r->code_out = mask & 8 ? o->code + off : NULL;
	r->norm_out = mask & 16 ? o->norm + off : NULL;
	r->wrapped_out = mask & 32 ? o->wrapped + off : NULL;
	r->order_out = mask & 64 ? o->order + off : NULL;
}

START_TEST(test_px_widths)
{
	static uint8_t pflag[MAXW + 8], mod[MAXW + 8], code[MAXW + 8], fx[MAXW + 8], fc[MAXW + 8];
	static uint16_t norm[MAXW + 8], wrapped[MAXW + 8], ord[MAXW + 8];
	static int16_t corr[FRINGE_PHASE_CORR_SIZE];
	static struct px_planes o[2];
	static const uint8_t fxs[3] = {0, FRINGE_PX_EDGE, FRINGE_PX_NO_ORDER};
	struct fringe__px_row r;
	uint32_t p, n, j0, i, trial;
	int32_t v0, v1;

	for (i = 0; i < FRINGE_PHASE_CORR_SIZE; i++)
		corr[i] = (int16_t)(rnd() % 2001) - 1000;
	for (p = 0; p < NPATHS; p++) {
		const struct fringe__kernels *k = fringe__kernels_of(all_paths[p]);

		if (!k)
			continue;
		for (trial = 0; trial < 4 * MAXW; trial++) {
			uint32_t mask = trial % 5 == 0 ? rnd() & 127 : 127, off = rnd() % 3;

			n = 1 + trial % MAXW;
			j0 = rnd() % 4;
			for (i = 0; i < j0 + n; i++) {
				pflag[i] = rnd() % 8 == 0;
				mod[i] = (uint8_t)rnd();
				code[i] = rnd() % 4 == 0 ? FRINGE_CODE_UNKNOWN : (uint8_t)(rnd() % 4);
				fx[i] = fxs[rnd() % 3];
				fc[i] = rnd() % 5 == 0 ? FRINGE_CODE_UNKNOWN : (uint8_t)(rnd() % 3);
				norm[i] = (uint16_t)(rnd() % 32769);
				wrapped[i] = (uint16_t)rnd();
				ord[i] = fx[i] == FRINGE_PX_NO_ORDER ? FRINGE_ORDER_UNKNOWN : (uint16_t)(rnd() % 300);
			}
			r.pflag = pflag;
			r.mod = mod;
			r.code = code;
			r.fx = fx;
			r.fc = fc;
			r.norm = norm;
			r.wrapped = wrapped;
			r.ord = ord;
			r.corr = trial % 11 == 0 ? corr : NULL;
			r.mod_min = rnd() % 40;
			r.kk = trial % 13 == 0 ? 0 : 3;
			r.grey = trial % 3 == 0;
			r.step = 1;
			px_outputs(&r, &o[0], off, mask);
			v0 = fringe__px_row_c(&r, j0, j0 + n);
			px_outputs(&r, &o[1], off, mask);
			v1 = k->px_row(&r, j0, j0 + n);
			ck_assert_int_eq(v0, v1);
			if (memcmp(&o[0], &o[1], sizeof(o[0])) != 0)
				for (i = 0; i < MAXW + 40; i++)
					if (o[0].phase[i] != o[1].phase[i] || o[0].flags[i] != o[1].flags[i] ||
					    o[0].quality[i] != o[1].quality[i] || o[0].code[i] != o[1].code[i] ||
					    o[0].norm[i] != o[1].norm[i] || o[0].wrapped[i] != o[1].wrapped[i] ||
					    o[0].order[i] != o[1].order[i])
						ck_abort_msg("%s output row: width %u j0 %u entry %u (grey %d, corr %d): phase "
							     "%x flags %x, C %x %x", k->name, n, j0, i, r.grey, r.corr != NULL,
							     o[1].phase[i], o[1].flags[i], o[0].phase[i], o[0].flags[i]);
		}
	}
}
END_TEST

/* --- 2-D order check votes ------------------------------------------------------- */

START_TEST(test_votes_widths)
{
	static uint32_t lines[2 * FRINGE_ORDER_CHECK_RADIUS + 1][MAXW + 8];
	static uint8_t out[2][2][MAXW + 8];
	const uint32_t *nb[2 * FRINGE_ORDER_CHECK_RADIUS];
	uint32_t p, n, j0, i, l, nnb, nfirst, trial;

	for (p = 0; p < NPATHS; p++) {
		const struct fringe__kernels *k = fringe__kernels_of(all_paths[p]);

		if (!k)
			continue;
		for (trial = 0; trial < 2 * MAXW; trial++) {
			n = 1 + trial % MAXW;
			j0 = rnd() % 4;
			nnb = trial % (2 * FRINGE_ORDER_CHECK_RADIUS + 1);
			nfirst = nnb ? rnd() % (nnb + 1) : 0;
			/* own phases below 2^31; neighbours near them, across the window's ends, far, or invalid */
			for (i = 0; i < j0 + n; i++) {
				uint32_t own = rnd() % 4 == 0 ? FRINGE_PHASE_INVALID : rnd() & 0x7FFFFFFFu;

				lines[0][i] = own;
				for (l = 1; l <= nnb; l++) {
					uint32_t r = rnd() % 6;

					lines[l][i] = r == 0   ? FRINGE_PHASE_INVALID
						      : r == 1 ? lines[l - 1][i] + FRINGE__ORDER_STEP_Q16 - 2u + rnd() % 4u
						      : r == 2 ? lines[l - 1][i] - FRINGE__ORDER_STEP_Q16 + 2u - rnd() % 4u
						      : r == 3 ? rnd() & 0x7FFFFFFFu
							       : own + rnd() % 65536u - 32768u;
				}
			}
			for (l = 0; l < nnb; l++)
				nb[l] = lines[1 + l];
			memset(out, GUARD, sizeof(out));
			fringe__order_votes_c(lines[0], nb, nnb, nfirst, 1, j0, j0 + n, out[0][0], out[0][1]);
			k->order_votes(lines[0], nb, nnb, nfirst, 1, j0, j0 + n, out[1][0], out[1][1]);
			for (i = 0; i < MAXW + 8; i++)
				if (out[0][0][i] != out[1][0][i] || out[0][1][i] != out[1][1][i])
					ck_abort_msg("%s votes: width %u j0 %u %u neighbours, entry %u: %u/%u, C %u/%u",
						     k->name, n, j0, nnb, i, out[1][0][i], out[1][1][i], out[0][0][i],
						     out[0][1][i]);
		}
	}
}
END_TEST

/* --- whole decodes ---------------------------------------------------------------- */

struct outs {
	struct fringe_decode_out o;
	struct fringe_decode_stats st;
	size_t n;
	int32_t dropped; /* by the 2-D order check */
};

static void outs_alloc(struct outs *a, size_t n)
{
	memset(a, 0, sizeof(*a));
	a->n = n;
	a->o.phase_q16 = malloc(4 * n);
	a->o.flags = malloc(n);
	a->o.quality = malloc(n);
	a->o.code = malloc(n);
	a->o.norm_q15 = malloc(2 * n);
	a->o.wrapped_turn16 = malloc(2 * n);
	a->o.order = malloc(2 * n);
	a->o.confidence = calloc(n, 1); /* not written in grey mode: zero, so paths compare */
	a->o.stats = &a->st;
	ck_assert_ptr_nonnull(a->o.order);
}

static void outs_free(struct outs *a)
{
	free(a->o.phase_q16);
	free(a->o.flags);
	free(a->o.quality);
	free(a->o.code);
	free(a->o.norm_q15);
	free(a->o.wrapped_turn16);
	free(a->o.order);
	free(a->o.confidence);
}

/* Decodes img with cfg on path simd (in two bands, then the 2-D order
 * check in two other bands) into a; returns the valid count. */
static int32_t decode_path(const struct fringe_image *img, struct fringe_decode_config cfg, uint32_t simd,
			   struct outs *a)
{
	struct fringe_decoder dec;
	void *work;
	size_t ws;
	int32_t v0, v1;

	cfg.simd = simd;
	ck_assert_int_eq(fringe_decoder_init(&dec, &cfg), 0);
	ws = fringe_decode_workspace_size(&dec);
	work = malloc(ws);
	ck_assert_ptr_nonnull(work);
	memset(a->o.phase_q16, 0x5A, 4 * a->n);
	memset(&a->st, 0, sizeof(a->st)); /* the bands add to it */
	v0 = fringe_decode_lines(&dec, img, 0, dec.lines / 3, work, ws, &a->o);
	v1 = fringe_decode_lines(&dec, img, dec.lines / 3, dec.lines, work, ws, &a->o);
	free(work);
	ck_assert_int_ge(v0, 0);
	ck_assert_int_ge(v1, 0);
	a->dropped = fringe_decode_check_orders(&dec, 0, dec.lines / 2, &a->o);
	ck_assert_int_ge(a->dropped, 0);
	v0 = fringe_decode_check_orders(&dec, dec.lines / 2, dec.lines, &a->o);
	ck_assert_int_ge(v0, 0);
	a->dropped += v0;
	return v0 + v1;
}

static void same_outputs(const struct outs *a, const struct outs *b, const char *what, const char *path)
{
	size_t n = a->n;

	ck_assert_msg(!memcmp(a->o.phase_q16, b->o.phase_q16, 4 * n), "%s: %s phase differs from C", what, path);
	ck_assert_msg(!memcmp(a->o.flags, b->o.flags, n), "%s: %s flags differ from C", what, path);
	ck_assert_msg(!memcmp(a->o.quality, b->o.quality, n), "%s: %s quality differs from C", what, path);
	ck_assert_msg(!memcmp(a->o.code, b->o.code, n), "%s: %s code differs from C", what, path);
	ck_assert_msg(!memcmp(a->o.norm_q15, b->o.norm_q15, 2 * n), "%s: %s N differs from C", what, path);
	ck_assert_msg(!memcmp(a->o.wrapped_turn16, b->o.wrapped_turn16, 2 * n), "%s: %s phi differs from C", what, path);
	ck_assert_msg(!memcmp(a->o.order, b->o.order, 2 * n), "%s: %s order differs from C", what, path);
	ck_assert_msg(!memcmp(&a->st, &b->st, sizeof(a->st)), "%s: %s stats differ from C", what, path);
	ck_assert_msg(!memcmp(a->o.confidence, b->o.confidence, n), "%s: %s confidence differs from C", what, path);
	ck_assert_msg(a->dropped == b->dropped, "%s: %s 2-D check dropped %d, C %d", what, path, b->dropped, a->dropped);
}

/* Decodes img with cfg on every path and compares each with C. */
static void all_paths_agree(const struct fringe_image *img, const struct fringe_decode_config *cfg, const char *what)
{
	struct outs ref, o;
	size_t n = (size_t)img->width * img->height, p;
	int32_t v;

	outs_alloc(&ref, n);
	outs_alloc(&o, n);
	v = decode_path(img, *cfg, FRINGE_SIMD_C, &ref);
	ck_assert_msg(v > 0, "%s: nothing valid", what);
	for (p = 0; p < NPATHS; p++) {
		if (all_paths[p] == FRINGE_SIMD_C || !fringe_simd_name(all_paths[p]))
			continue;
		ck_assert_int_eq(decode_path(img, *cfg, all_paths[p], &o), v);
		same_outputs(&ref, &o, what, fringe_simd_name(all_paths[p]));
	}
	outs_free(&ref);
	outs_free(&o);
}

START_TEST(test_recorded_all_paths)
{
	static const char *crops[] = {"plane_0", "plane_20", "cuboid", "beam", "fan_blade", "step", "step_shadow",
				      "sphere", "coloured", "gauge_block"};
	static struct fringe_pattern pat;
	static int16_t corr[FRINGE_PHASE_CORR_SIZE];
	struct fringe_pattern_config pc = {0};
	uint32_t c, period = 0, x, y, m, i;
	char path[128], what[96];

	pc.width = 1024;
	pc.height = 768;
	ck_assert_int_eq(fringe_pattern_init(&pat, &pc), 0);
	for (i = 0; i < FRINGE_PHASE_CORR_SIZE; i++)
		corr[i] = (int16_t)((i * 37) % 400 - 200);
	for (c = 0; c < sizeof(crops) / sizeof(crops[0]); c++) {
		struct pnm_image p;
		struct fringe_decode_config cfg = {0};
		struct fringe_image img;
		char err[128];
		uint32_t pad, W, H, per = 0;
		uint8_t *buf;
		void *work;
		size_t ws;

		snprintf(path, sizeof(path), "data/crops/%s.ppm", crops[c]);
		ck_assert_msg(pnm_read(path, &p, err, sizeof(err)) == 0, "%s: %s", path, err);
		W = p.width;
		H = p.height;
		img = (struct fringe_image){p.u8, W, H, 3 * W, FRINGE_FMT_RGB888};
		ws = fringe_estimate_period_workspace_size(W);
		work = malloc(ws);
		if (fringe_estimate_period(&img, FRINGE_VERTICAL, work, ws, &per) == 0)
			period = per; /* else the previous crop's (the first is a plane) */
		free(work);
		ck_assert_uint_gt(period, 0);
		cfg.pattern = &pat;
		cfg.width = W;
		cfg.height = H;
		cfg.period_q16 = period;
		for (m = FRINGE_DEMOD_ACOS; m <= FRINGE_DEMOD_THESIS; m++) {
			cfg.demod = m;
			snprintf(what, sizeof(what), "%s demod %u", crops[c], m);
			all_paths_agree(&img, &cfg, what);
		}
		cfg.demod = FRINGE_DEMOD_DEFAULT;
		cfg.phase_corr_turn16 = corr;
		snprintf(what, sizeof(what), "%s phase correction", crops[c]);
		all_paths_agree(&img, &cfg, what);
		cfg.phase_corr_turn16 = NULL;
		/* BGR with an odd stride, the frame starting at an odd address */
		pad = 1 + 2 * c;
		buf = malloc((size_t)(3 * W + pad) * H + 1);
		for (y = 0; y < H; y++)
			for (x = 0; x < W; x++)
				for (i = 0; i < 3; i++)
					buf[1 + (size_t)y * (3 * W + pad) + 3 * x + i] = p.u8[3 * ((size_t)y * W + x) + 2 - i];
		img = (struct fringe_image){buf + 1, W, H, 3 * W + pad, FRINGE_FMT_BGR888};
		snprintf(what, sizeof(what), "%s BGR stride %u", crops[c], 3 * W + pad);
		all_paths_agree(&img, &cfg, what);
		/* columns: the crop transposed, fringes across the columns */
		for (x = 0; x < W; x++)
			for (y = 0; y < H; y++)
				memcpy(buf + 3 * ((size_t)x * H + y), p.u8 + 3 * ((size_t)y * W + x), 3);
		img = (struct fringe_image){buf, H, W, 3 * H, FRINGE_FMT_RGB888};
		cfg.width = H;
		cfg.height = W;
		cfg.orientation = FRINGE_HORIZONTAL;
		snprintf(what, sizeof(what), "%s columns", crops[c]);
		all_paths_agree(&img, &cfg, what);
		cfg.width = W;
		cfg.height = H;
		cfg.orientation = FRINGE_VERTICAL;
		/* grey mode on V, odd stride */
		for (y = 0; y < H; y++)
			for (x = 0; x < W; x++) {
				const uint8_t *s = p.u8 + 3 * ((size_t)y * W + x);

				buf[(size_t)y * (W + pad) + x] = FRINGE__MAX(FRINGE__MAX(s[0], s[1]), s[2]);
			}
		img = (struct fringe_image){buf, W, H, W + pad, FRINGE_FMT_GREY8};
		cfg.mode = FRINGE_MODE_GREY;
		snprintf(what, sizeof(what), "%s grey", crops[c]);
		all_paths_agree(&img, &cfg, what);
		free(buf);
		pnm_free(&p);
	}
}
END_TEST

int main(void)
{
	Suite *s = suite_create("simd");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, test_paths);
	tcase_add_test(tc, test_gather_widths);
	tcase_add_test(tc, test_gather_cube);
	tcase_add_test(tc, test_filter_widths);
	tcase_add_test(tc, test_demod_widths);
	tcase_add_test(tc, test_demod_all_n);
	tcase_add_test(tc, test_px_widths);
	tcase_add_test(tc, test_votes_widths);
	tcase_add_test(tc, test_recorded_all_paths);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? 1 : 0;
}
