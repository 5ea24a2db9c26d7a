/* The projected pattern: description, checks and the raised-cosine renderer. */
#include "internal.h"

/* Default colour set: red, green, blue, magenta, yellow, cyan (first k used). */
static const uint8_t default_colors[FRINGE_MAX_K][3] = {
	{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 0, 255}, {255, 255, 0}, {0, 255, 255},
};

static uint32_t coding_length(uint32_t width, uint32_t height, uint32_t orientation)
{
	return orientation == FRINGE_HORIZONTAL ? height : width;
}

/* ceil(len / P) with P in 16.16 */
static uint32_t fringe_count(uint32_t len, uint32_t period_q16)
{
	uint64_t l = (uint64_t)len << 16;

	return (uint32_t)((l + period_q16 - 1u) / period_q16);
}

FRINGE_API int fringe_pattern_init(struct fringe_pattern *pat, const struct fringe_pattern_config *cfg)
{
	struct fringe_debruijn_config db;
	uint32_t len, i;
	int32_t max_len, r;

	if (!pat || !cfg || cfg->width == 0 || cfg->height == 0 || cfg->orientation > FRINGE_HORIZONTAL)
		return FRINGE_ERR_INVAL;
	memset(pat, 0, sizeof(*pat));
	pat->width = cfg->width;
	pat->height = cfg->height;
	pat->orientation = cfg->orientation;
	pat->period_q16 = cfg->period_q16 ? cfg->period_q16 : 16u << 16;
	pat->k = cfg->k ? cfg->k : 3;
	pat->n = cfg->n ? cfg->n : 4;
	if (cfg->v_lo == 0 && cfg->v_hi == 0) {
		pat->v_lo = 0;
		pat->v_hi = 255;
	} else {
		pat->v_lo = cfg->v_lo;
		pat->v_hi = cfg->v_hi;
	}
	len = coding_length(pat->width, pat->height, pat->orientation);
	if (pat->period_q16 < (4u << 16) || pat->period_q16 > ((uint64_t)len << 16) || pat->v_lo >= pat->v_hi)
		return FRINGE_ERR_INVAL;
	if (pat->k > FRINGE_MAX_K)
		return FRINGE_ERR_RANGE;
	for (i = 0; i < pat->k; i++)
		memcpy(pat->colors[i], cfg->colors ? cfg->colors[i] : default_colors[i], 3);
	pat->count = fringe_count(len, pat->period_q16);
	db.k = pat->k;
	db.n = pat->n;
	db.no_repeat = cfg->no_repeat;
	max_len = fringe_debruijn_max_length(&db);
	if (max_len < 0)
		return max_len;
	if (pat->count > (uint32_t)max_len || pat->count > FRINGE_MAX_FRINGES)
		return FRINGE_ERR_RANGE;
	r = fringe_debruijn_generate(&db, pat->seq, pat->count);
	return r < 0 ? (int)r : 0;
}

FRINGE_API int fringe_pattern_check(const struct fringe_pattern *pat)
{
	uint8_t seen[(FRINGE_MAX_WINDOWS + 7) / 8];
	uint32_t len, i, j, w, kn;

	if (!pat || pat->width == 0 || pat->height == 0 || pat->orientation > FRINGE_HORIZONTAL)
		return FRINGE_ERR_INVAL;
	len = coding_length(pat->width, pat->height, pat->orientation);
	if (pat->period_q16 < (4u << 16) || pat->period_q16 > ((uint64_t)len << 16) || pat->v_lo >= pat->v_hi)
		return FRINGE_ERR_INVAL;
	if (pat->k < FRINGE_MIN_K || pat->k > FRINGE_MAX_K || pat->n < FRINGE_MIN_N || pat->n > FRINGE_MAX_N)
		return FRINGE_ERR_RANGE;
	if (pat->count != fringe_count(len, pat->period_q16) || pat->count > FRINGE_MAX_FRINGES)
		return FRINGE_ERR_CORRUPT;
	for (i = 0; i < pat->count; i++)
		if (pat->seq[i] >= pat->k)
			return FRINGE_ERR_CORRUPT;
	kn = fringe__ipow(pat->k, pat->n);
	memset(seen, 0, (kn + 7) / 8);
	for (i = 0; i + pat->n <= pat->count; i++) {
		for (w = 0, j = 0; j < pat->n; j++)
			w = w * pat->k + pat->seq[i + j];
		if (seen[w >> 3] & (1u << (w & 7)))
			return FRINGE_ERR_RANGE; /* a repeated window cannot be decoded */
		seen[w >> 3] |= (uint8_t)(1u << (w & 7));
	}
	return 0;
}

/*
 * Value at coding position x: fringe i = floor((x + 0.5) / P), t = (x + 0.5)
 * / P - i. In fixed point: the pixel centre c = (2x + 1) * 2^15 (16.16), i =
 * c / P and t_turn16 = (c - i P) * 2^16 / P, then the raised-cosine table
 * (Q15) scales v_hi - v_lo, rounded.
 */
uint32_t fringe__pattern_value(const struct fringe_pattern *pat, uint32_t x, uint32_t *fringe)
{
	uint64_t c = ((uint64_t)x * 2u + 1u) << 15; /* pixel centre x + 0.5, 16.16 */
	uint64_t i = c / pat->period_q16;
	uint32_t t = (uint32_t)(((c - i * pat->period_q16) << 16) / pat->period_q16);
	uint32_t rc = fringe__rcos_q15_of_turn16(t);

	if (fringe)
		*fringe = (uint32_t)i;
	return pat->v_lo + (((uint32_t)(pat->v_hi - pat->v_lo) * rc + 16384u) >> 15);
}

static void pattern_rgb(const struct fringe_pattern *pat, uint32_t x, uint8_t *rgb)
{
	uint32_t f, v = fringe__pattern_value(pat, x, &f), ch;
	const uint8_t *col = pat->colors[pat->seq[f < pat->count ? f : pat->count - 1u]];

	for (ch = 0; ch < 3; ch++)
		rgb[ch] = (uint8_t)((col[ch] * v + 127u) / 255u);
}

FRINGE_API int fringe_pattern_profile(const struct fringe_pattern *pat, uint8_t *rgb, uint32_t len)
{
	uint32_t x;

	int r;

	if (!pat || !rgb)
		return FRINGE_ERR_INVAL;
	r = fringe_pattern_check(pat); /* a hand-filled pattern: codes index colors[], period divides */
	if (r < 0)
		return r;
	if (len != coding_length(pat->width, pat->height, pat->orientation))
		return FRINGE_ERR_INVAL;
	for (x = 0; x < len; x++)
		pattern_rgb(pat, x, rgb + 3 * x);
	return 0;
}

FRINGE_API int fringe_pattern_render_row(const struct fringe_pattern *pat, const uint8_t *profile, uint32_t y,
					 uint8_t *out)
{
	uint8_t px[3];
	uint32_t x;
	int r;

	if (!pat || !out)
		return FRINGE_ERR_INVAL;
	r = fringe_pattern_check(pat); /* a hand-filled pattern: codes index colors[], period divides */
	if (r < 0)
		return r;
	if (y >= pat->height)
		return FRINGE_ERR_INVAL;
	if (pat->orientation == FRINGE_VERTICAL) {
		if (profile) {
			memcpy(out, profile, 3u * pat->width);
			return 0;
		}
		for (x = 0; x < pat->width; x++)
			pattern_rgb(pat, x, out + 3 * x);
		return 0;
	}
	if (profile)
		memcpy(px, profile + 3u * y, 3);
	else
		pattern_rgb(pat, y, px);
	for (x = 0; x < pat->width; x++)
		memcpy(out + 3 * x, px, 3);
	return 0;
}
