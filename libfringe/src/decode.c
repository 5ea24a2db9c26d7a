/*
 * The decoder: configuration, workspace and the per-line pipeline
 * (fringe/decode.h). Each line is a struct fringe__line carved once per call
 * from the workspace and passed through the stages (internal.h):
 *   [surface colour (colour.c), when on] -> gather + HSV + classify (gather.c) -> low-pass V (filter.c) -> extrema
 *   (extrema.c) -> demod: N, phase (demod.c) -> fringes and colour votes
 *   (fringes.c) -> order chain (order.c) -> per-pixel outputs (output.c).
 */
#include "internal.h"

#define DEFAULT_SIGMA_Q16 7864u /* 0.12 * 65536 = 7864.3 (docs/method.md §9) */
#define DEFAULT_MODULATION_MIN 16
#define DEFAULT_SATURATION_MAX 254

FRINGE_API int fringe_decoder_init(struct fringe_decoder *dec, const struct fringe_decode_config *cfg)
{
	struct fringe__classifier cls;
	struct fringe_decode_config *c;
	const struct fringe_pattern *pat;
	uint32_t i, j, w, sigma_px;
	int r;

	if (!dec || !cfg)
		return FRINGE_ERR_INVAL;
	memset(dec, 0, sizeof(*dec));
	dec->cfg = *cfg;
	c = &dec->cfg;
	if (c->width == 0 || c->height == 0 || c->width > FRINGE_MAX_SIDE || c->height > FRINGE_MAX_SIDE ||
	    c->orientation > FRINGE_HORIZONTAL || c->mode > FRINGE_MODE_GREY ||
	    c->demod > FRINGE_DEMOD_THESIS || c->period_q16 < (2u << 16) || c->period_q16 > (65535u << 16))
		return FRINGE_ERR_INVAL;
	if (c->simd == FRINGE_SIMD_AUTO)
		c->simd = fringe__simd_best();
	if (!fringe__kernels_of(c->simd))
		return FRINGE_ERR_INVAL; /* a path this build or CPU lacks */
	if (c->demod == FRINGE_DEMOD_DEFAULT)
		c->demod = fringe__demod_default();
	if (c->sigma_q16 == 0)
		c->sigma_q16 = DEFAULT_SIGMA_Q16;
	if (c->prominence_u8 == 0)
		c->prominence_u8 = FRINGE__DEFAULT_PROMINENCE;
	if (c->modulation_min == 0)
		c->modulation_min = DEFAULT_MODULATION_MIN;
	if (c->saturation_max == 0)
		c->saturation_max = DEFAULT_SATURATION_MAX;
	if (c->edge_guard == 0)
		c->edge_guard = 1;
	dec->line_len = c->orientation == FRINGE_VERTICAL ? c->width : c->height;
	dec->lines = c->orientation == FRINGE_VERTICAL ? c->height : c->width;
	/* sigma in px: fraction (16.16) times period (16.16) */
	sigma_px = (uint32_t)FRINGE__MIN(((uint64_t)c->sigma_q16 * c->period_q16) >> 16, 0xFFFFFFFFull);
	dec->taps = fringe__gauss_kernel(sigma_px, dec->kernel_q15);

	if (c->mode == FRINGE_MODE_GREY)
		return c->colour.on ? FRINGE_ERR_INVAL : 0;
	pat = c->pattern;
	if (!pat)
		return FRINGE_ERR_INVAL;
	r = fringe_pattern_check(pat);
	if (r == FRINGE_ERR_INVAL)
		return FRINGE_ERR_CORRUPT;
	if (r < 0)
		return r;
	if (c->classify.k && c->classify.k != pat->k)
		return FRINGE_ERR_INVAL;
	r = fringe__classifier_init(&cls, &c->classify, (const uint8_t(*)[3])pat->colors, pat->k);
	if (r < 0)
		return r;
	c->classify.k = (uint8_t)cls.k;
	for (i = 0; i < cls.k; i++)
		c->classify.centre_turn16[i] = cls.centre[i];
	c->classify.sat_min = cls.sat_min;
	c->classify.val_min = cls.val_min;
	c->classify.max_dist_turn16 = cls.max_dist;
	/* the hue-only class of each bin (S and V pass any threshold at 255) */
	for (i = 0; i < FRINGE_HUE_BINS; i++) {
		uint8_t code0 = fringe__classify(&cls, (uint16_t)(i << 6), 255, 255);

		for (j = 1; j < 64u && fringe__classify(&cls, (uint16_t)((i << 6) + j), 255, 255) == code0; j++)
			;
		dec->hue_code[i] = j < 64u ? FRINGE__HUE_MIXED : code0;
	}
	dec->windows = fringe__ipow(pat->k, pat->n);
	for (i = 0; i < dec->windows; i++)
		dec->window_pos[i] = 0xFFFF;
	for (i = 0; i + pat->n <= pat->count; i++) {
		for (w = 0, j = 0; j < pat->n; j++)
			w = w * pat->k + pat->seq[i + j];
		if (dec->window_pos[w] != 0xFFFF)
			return FRINGE_ERR_RANGE;
		dec->window_pos[w] = (uint16_t)i;
	}
	return fringe__colour_init(&dec->colour, &c->colour, pat, c->period_q16, dec->line_len);
}

/* The next block of bytes of the workspace ws (NULL: only counted) at *o,
 * which moves on to the next 8-aligned offset. */
static void *take(uint8_t *ws, size_t *o, size_t bytes)
{
	void *p = ws ? ws + *o : NULL;

	*o = FRINGE__ALIGN8(*o + bytes);
	return p;
}

/* Carves the arrays of a line of len pixels from ws (NULL: only counts);
 * returns the bytes they take. */
static size_t line_carve(uint32_t len, uint32_t taps, const struct fringe_colour_stage *cs, uint8_t *ws,
			 struct fringe__line *line)
{
	size_t o = 0;

	line->len = len;
	line->lifted_rgb = cs->on ? take(ws, &o, 3u * len) : NULL;
	line->lifted = false;
	/* the stage's scratch, then the reflectance of the line (3 len) */
	line->colour_ws = cs->ready ? take(ws, &o, fringe__colour_workspace(len) + 3u * len) : NULL;
	line->fr_max = len / 2u + 4u; /* one per minimum, the end partials and fragments */
	line->v_pad = take(ws, &o, len + taps);
	line->code = take(ws, &o, len);
	line->pflag = take(ws, &o, len);
	line->mod = take(ws, &o, len + FRINGE__ROW_PAD);
	line->vf_q8 = take(ws, &o, 2u * (len + FRINGE__ROW_PAD));
	line->norm_q15 = take(ws, &o, 2u * (len + FRINGE__ROW_PAD));
	line->wrapped_turn16 = take(ws, &o, 2u * (len + FRINGE__ROW_PAD));
	line->ext_pos_q8 = take(ws, &o, 4u * (len + 1u));
	line->ext_val_q8 = take(ws, &o, 2u * (len + 1u));
	line->ext_max = take(ws, &o, len + 1u);
	line->fr = take(ws, &o, sizeof(struct fringe__fringe) * line->fr_max);
	line->cand = take(ws, &o, 4u * line->fr_max);
	line->bp = take(ws, &o, (size_t)FRINGE__ORDER_STATES * line->fr_max);
	line->acc = take(ws, &o, 4u * len);
	line->px_fx = take(ws, &o, len);
	line->px_fc = take(ws, &o, len);
	line->px_order = take(ws, &o, 2u * len);
	return o;
}

FRINGE_API size_t fringe_decode_workspace_size(const struct fringe_decoder *dec)
{
	struct fringe__line line;

	if (!dec || dec->line_len == 0)
		return 0;
	return line_carve(dec->line_len, dec->taps, &dec->colour, NULL, &line);
}

/* One line through the stages. */
static int32_t decode_line(const struct fringe_decoder *dec, struct fringe__line *line)
{
	if (dec->colour.on || (dec->colour.ready && line->out->surface_rgb))
		fringe__colour(dec, line);
	fringe__gather(dec, line);
	fringe__lowpass(dec, line);
	fringe__find_extrema(dec, line);
	fringe__demod(dec, line);
	line->nf = 0;
	if (dec->cfg.mode == FRINGE_MODE_COLOUR) {
		fringe__make_fringes(dec, line);
		fringe__order(dec, line);
	}
	return fringe__write(dec, line);
}

FRINGE_API int32_t fringe_decode_lines(const struct fringe_decoder *dec, const struct fringe_image *img,
				       uint32_t line0, uint32_t line1, void *work, size_t work_size,
				       const struct fringe_decode_out *out)
{
	struct fringe__classifier cls;
	struct fringe__line line;
	uint32_t bpp, i;
	int32_t total = 0;

	if (!dec || !img || !out || !img->data || dec->line_len == 0 || line0 > line1 || line1 > dec->lines)
		return FRINGE_ERR_INVAL;
	if (img->width != dec->cfg.width || img->height != dec->cfg.height)
		return FRINGE_ERR_INVAL;
	bpp = fringe__bpp(img->format);
	if (bpp == 0 || (dec->cfg.mode == FRINGE_MODE_COLOUR && bpp != 3))
		return FRINGE_ERR_FORMAT;
	if (img->stride < img->width * bpp)
		return FRINGE_ERR_INVAL;
	if (!work || ((uintptr_t)work & 7u))
		return FRINGE_ERR_INVAL;
	if (work_size < line_carve(dec->line_len, dec->taps, &dec->colour, NULL, &line))
		return FRINGE_ERR_NOMEM;
	line_carve(dec->line_len, dec->taps, &dec->colour, (uint8_t *)work, &line);
	line.img = img;
	line.out = out;
	line.k = fringe__kernels_of(dec->cfg.simd);
	line.cls = NULL;
	if (dec->cfg.mode == FRINGE_MODE_COLOUR) {
		cls.k = dec->cfg.classify.k;
		for (i = 0; i < cls.k; i++)
			cls.centre[i] = dec->cfg.classify.centre_turn16[i];
		cls.sat_min = dec->cfg.classify.sat_min;
		cls.val_min = dec->cfg.classify.val_min;
		cls.max_dist = dec->cfg.classify.max_dist_turn16;
		line.cls = &cls;
	}
	for (line.index = line0; line.index < line1; line.index++)
		total += decode_line(dec, &line);
	return total;
}

FRINGE_API int fringe_decode_period(const struct fringe_decoder *dec, const struct fringe_decode_stats *stats,
				    uint32_t *period_q16)
{
	uint64_t total = 0, half, before = 0;
	uint32_t b;

	if (!dec || !stats || !period_q16)
		return FRINGE_ERR_INVAL;
	for (b = 0; b < FRINGE_WIDTH_BINS; b++)
		total += stats->width_hist[b];
	if (total == 0 || total < dec->lines)
		return FRINGE_ERR_NOFRINGE;
	/* the median, linear within its bin: (b + (half - before) / count) / 32 periods */
	half = total / 2;
	for (b = 0; before + stats->width_hist[b] <= half; b++)
		before += stats->width_hist[b];
	*period_q16 = (uint32_t)((uint64_t)dec->cfg.period_q16 * b / 32u +
				 (uint64_t)dec->cfg.period_q16 * (half - before) / (32u * stats->width_hist[b]));
	return 0;
}

FRINGE_API int fringe_decode_check(const struct fringe_decode_stats *stats)
{
	if (!stats)
		return FRINGE_ERR_INVAL;
	return stats->anchored * 2 < stats->proven ? FRINGE_ERR_MISMATCH : 0;
}

