/*
 * Surface colour stage (fringe/colour.h): per-channel reflectance of one
 * line and the lifted line the decoder reads.
 *
 * Why the two one-sided windows. Along a line the camera sees, in channel
 * c, a_c (M p)_c: the surface's reflectance times the pattern's light
 * mixed by the camera (M, crosstalk). Its peaks at the fringes lighting c
 * reach a_c M_cc v_peak; at the other fringes only a_c M_cc' v_peak
 * (M_cc' about 0.1). So the largest value of channel c over a stretch that
 * holds one of c's own fringes is a_c M_cc v_peak, the reflectance in c
 * (after the white balance 1 / M_cc). A stretch holds one when it spans the
 * longest run of the sequence between two fringes lighting c, plus one
 * fringe and a half (the peak inside): W_c, one per channel (for the default
 * k = 3, n = 4 sequence 3, 6 and 7 fringes for R, G, B: about 90, 150 and
 * 170 px at 20 px per period). So a surface needs to be 2 W_c wide for
 * every pixel of it to have one window on it; narrower ones (a label, a
 * stripe) keep their neighbour's reflectance in the middle: not lifted
 * enough, their faint fringes stay unknown (a hole, not an error). A symmetric window of 2W + 1
 * would mix two surfaces for W pixels on each side of their boundary (a
 * green fringe on a red part beside the white plane would be judged against
 * the plane's green); of the two one-sided windows [j - W, j] and [j, j + W]
 * one lies wholly on the pixel's own surface whenever the pixel is W from
 * one of its surface's ends, and the smaller of the two peaks is that one's
 * (the other window adds a second surface, which can only raise its peak,
 * unless the neighbour reflects c less: then, within W of the boundary, the
 * min takes the neighbour's lower value wherever the stretch between the
 * pixel and the boundary holds no peak of c; such a pixel is recognised by
 * its own neighbourhood of 1.5 periods being brighter in some channel than
 * that side's value, and takes the other side's, in all three channels: a
 * side chosen per channel would mix the two surfaces' channels and lift a
 * dark grey surface beside the white plane).
 *
 * Cost: the line is cut into blocks of 16 px; each channel's maximum per
 * block is one comparison per pixel, and the rest runs on blocks: the
 * windows are whole blocks (W rounded), their sliding maximum is van Herk /
 * Gil-Werman (blocks of W + 1, prefix and suffix maxima inside each,
 * max[j, j + W] = max(suffix[j], prefix[j + W])), and the gains are one
 * division per block and channel. A line where no block is lifted (every
 * line of a white scene) is read by the decoder from the frame itself; only
 * a lifted line costs a multiplication per pixel and channel.
 *
 * Fixed point: channels and reflectances in DN (u8), white balance in Q12,
 * gains in Q8 (256 = 1).
 */
#include "internal.h"

#define DEFAULT_LIFT_U8 115     /* 0.45 */
#define DEFAULT_GAIN_MAX_Q4 128 /* 8.0 */
#define DEFAULT_VAL_MIN 24
/* A channel below this fraction of the strongest (of 256: 0.85) makes the
 * colour saturated (S > 0.15): it needs a dim fringe of its own to stay. */
#define COLOUR_U8 218u
/* A fringe is dim for the colour when below this fraction (of 256: 0.75)
 * of its two sides' mean. Measured on the demo scenes (cloud points with
 * S > 0.15): 0.85 left 0.58 % on the grey cuboid and 4.1 % on the shaded
 * sphere, 0.75 leaves 0.48 % and 3.2 % and keeps the pastel blocks'
 * tints; 0.55 washes the pastels out to grey. */
#define DIP_U8 192u

/* Blocks of BLOCK px (0.8 of the default camera period): the reflectance is estimated per block, which costs
 * one comparison per pixel and channel; the windows are whole blocks. */
#define BLOCK 16u

int fringe__colour_init(struct fringe_colour_stage *cs, const struct fringe_colour_config *cfg,
			const struct fringe_pattern *pat, uint32_t period_q16, uint32_t len)
{
	uint32_t c, i, w, top = 0;
	bool all_zero = true;

	memset(cs, 0, sizeof(*cs));
	if (!cfg || cfg->on > 1u || !pat || pat->count == 0)
		return FRINGE_ERR_INVAL;
	for (c = 0; c < 3; c++)
		all_zero = all_zero && cfg->response_q12[c] == 0;
	for (c = 0; c < 3; c++) {
		uint32_t r = all_zero ? 4096u : cfg->response_q12[c];

		if (r < 256u || r > 4096u)
			return FRINGE_ERR_INVAL; /* a channel 16 times weaker than another: not a colour camera */
		top = FRINGE__MAX(top, r);
	}
	if (top != 4096u)
		return FRINGE_ERR_INVAL;
	for (c = 0; c < 3; c++) {
		/* the longest run of fringes between two lighting c (the runs before
		 * the first and after the last are the projection's ends: beyond them
		 * the one-sided window on the other side holds c) */
		int32_t prev = -1;
		uint32_t longest = 0;

		for (i = 0; i < pat->count; i++) {
			if (!pat->colors[pat->seq[i]][c])
				continue;
			if (prev >= 0)
				longest = FRINGE__MAX(longest, i - (uint32_t)prev - 1u);
			prev = (int32_t)i;
		}
		cs->lit[c] = (uint8_t)(prev >= 0);
		/* W = (longest + 1.5) periods, px; at least 2 px, at most the line */
		w = (uint32_t)FRINGE__MIN((((uint64_t)(2u * longest + 3u) * period_q16) >> 17) + 1u, (uint64_t)len);
		cs->window[c] = FRINGE__MAX(w, 2u);
		cs->wb_q12[c] = all_zero ? 4096u : (4096u * 4096u + cfg->response_q12[c] / 2u) / cfg->response_q12[c];
	}
	cs->on = cfg->on;
	cs->ready = 1;
	cs->lift_u8 = cfg->lift_u8 ? cfg->lift_u8 : DEFAULT_LIFT_U8;
	cs->gain_max_q8 = (uint32_t)(cfg->gain_max_q4 ? cfg->gain_max_q4 : DEFAULT_GAIN_MAX_Q4) << 4;
	if (cs->gain_max_q8 < 256u)
		return FRINGE_ERR_INVAL;
	cs->val_min = cfg->val_min ? cfg->val_min : DEFAULT_VAL_MIN;
	/* the neighbourhood of a block: 1.5 periods on each side, in blocks */
	cs->near_blocks = (uint32_t)FRINGE__MIN(((3u * (uint64_t)period_q16) >> 17) / BLOCK + 1u, 64u);
	return 0;
}


static uint32_t blocks_of(uint32_t len)
{
	return (len + BLOCK - 1u) / BLOCK;
}

size_t fringe__colour_workspace(uint32_t len)
{
	/* block maxima, prefix, suffix (nb each), R and the higher side (3 nb
	 * each), the side flags, the thresholds (nb each), the half blocks'
	 * maxima (6 nb), the distances to a faint fringe on each side (3 nb
	 * each), then the gains (3 nb, u16) */
	return FRINGE__ALIGN8(23u * (size_t)blocks_of(len)) + 6u * (size_t)blocks_of(len);
}

/* One channel from its block maxima e (nb): the one-sided window peaks, w
 * blocks on each side, the lower into lo and the higher into hi, and in
 * near bit c the blocks whose own neighbourhood (h blocks each side) is
 * brighter than lo by a quarter. pre and suf: scratch of nb. */
static void channel_peaks(const uint8_t *e, uint32_t nb, uint32_t w, uint32_t h, uint32_t c, uint8_t *pre,
			  uint8_t *suf, uint8_t *lo, uint8_t *hi, uint8_t *near)
{
	uint32_t j, b = w + 1u, k, whole = 0, i;

	for (j = 0, k = 0; j < nb; j++, k++) {
		if (k == b)
			k = 0;
		pre[j] = k == 0 ? e[j] : FRINGE__MAX(pre[j - 1], e[j]);
		whole = FRINGE__MAX(whole, e[j]);
	}
	/* suffix maxima: blocks of b end before each multiple of b, and at the end */
	for (j = nb, k = (nb - 1u) % b; j-- > 0; k = k ? k - 1u : b - 1u) {
		bool end = j + 1u == nb || k == b - 1u;

		suf[j] = end ? e[j] : FRINGE__MAX(suf[j + 1], e[j]);
	}
	for (j = 0; j < nb; j++) {
		bool left = j >= w, right = j + w < nb;
		uint32_t lv = left ? FRINGE__MAX(suf[j - w], pre[j]) : 0u;
		uint32_t rv = right ? FRINGE__MAX(suf[j], pre[j + w]) : 0u, m = 0;

		if (left && right) {
			lo[j] = (uint8_t)FRINGE__MIN(lv, rv);
			hi[j] = (uint8_t)FRINGE__MAX(lv, rv);
			for (i = j > h ? j - h : 0u; i <= j + h && i < nb; i++)
				m = FRINGE__MAX(m, e[i]);
			if (4u * m > 5u * lo[j])
				near[j] |= (uint8_t)(1u << c);
		} else {
			lo[j] = hi[j] = (uint8_t)(left ? lv : right ? rv : whole);
		}
	}
}

/* The largest of q[i0..i1]. */
static uint32_t span_max(const uint8_t *q, uint32_t i0, uint32_t i1)
{
	uint32_t m = 0;

	for (; i0 <= i1; i0++)
		m = FRINGE__MAX(m, q[i0]);
	return m;
}

/* The brighter V (vh: the half blocks', 2 nb) of the 24 px on each side of
 * the span centred on half block i: its neighbouring fringes, and in *mean
 * the two sides' mean; 0 when one side is dark (below half of val_min: the
 * span is the edge of a shadow) or beyond the line. */
static uint32_t light_beside(const uint8_t *vh, uint32_t nb, uint32_t i, uint32_t val_min, uint32_t *mean)
{
	uint32_t l, r;

	if (i < 4u || i + 4u >= 2u * nb)
		return 0;
	l = span_max(vh, i - 4u, i - 2u);
	r = span_max(vh, i + 2u, i + 4u);
	*mean = (l + r + 1u) / 2u;
	return 2u * FRINGE__MIN(l, r) >= val_min ? FRINGE__MAX(l, r) : 0u;
}

/* The reflectance of the blocks (r: RGB planes of nb) to each pixel of
 * refl (RGB, 3 len), when not NULL. */
static void write_refl(const uint8_t *r, uint32_t nb, uint32_t len, uint8_t *refl)
{
	uint32_t b, j;

	if (!refl)
		return;
	for (b = 0; b < nb; b++) {
		uint8_t v0 = r[b], v1 = r[nb + b], v2 = r[2u * nb + b];
		uint32_t j1 = FRINGE__MIN((b + 1u) * BLOCK, len);

		for (j = b * BLOCK; j < j1; j++) {
			refl[3u * j] = v0;
			refl[3u * j + 1u] = v1;
			refl[3u * j + 2u] = v2;
		}
	}
}

/* Distance in blocks from each block to the nearest faint one at or before
 * it (d[b] of a faint block is 0), saturating at 255; dir -1 from the end. */
static void faint_distance(const uint8_t *faint, uint32_t nb, uint8_t *d, int dir)
{
	uint32_t i, b, run = 255u;

	for (i = 0; i < nb; i++) {
		b = dir > 0 ? i : nb - 1u - i;
		run = faint[b] ? 0u : FRINGE__MIN(run + 1u, 255u);
		d[b] = (uint8_t)run;
	}
}

/* The strongest lit channel's reflectance of block b. */
static uint32_t block_rmax(const struct fringe_colour_stage *cs, const uint8_t *r, uint32_t nb, uint32_t b)
{
	uint32_t c, m = 0;

	for (c = 0; c < 3; c++)
		if (cs->lit[c])
			m = FRINGE__MAX(m, r[(size_t)c * nb + b]);
	return m;
}

/* The faint fringes of each channel below the thresholds t (per block):
 * a span of 3 half blocks (24 px, 1.2 periods at 20 px) whose V (vh) stays
 * below t, above half of val_min (a shadow's noise), with light on both
 * sides (light_beside) and, when rel_u8 is not 0, below rel_u8 / 256 of
 * the two sides' mean (a dip: shading that falls along the line makes a
 * fringe darker than the one on its bright side, not than both sides'
 * mean), is a fringe of the channels that reach half its V there (hc).
 * dl, dr (3 nb each): each block's distance in blocks to the nearest faint
 * fringe of c before and after it; e: nb of scratch.
 * Returns false when there is none. */
static bool mark_faint(const struct fringe_colour_stage *cs, const uint8_t *vh, const uint8_t *hc, const uint8_t *t,
		       uint32_t rel_u8, uint32_t nb, uint8_t *e, uint8_t *dl, uint8_t *dr)
{
	uint32_t b, i, c;
	bool any = false;

	for (b = 0; b < nb; b++) {
		uint8_t f[3] = {0, 0, 0};

		for (i = 2u * b; i < 2u * b + 2u; i++) {
			uint32_t i0 = i > 0 ? i - 1u : i, i1 = i + 1u < 2u * nb ? i + 1u : i, v = span_max(vh, i0, i1), mean = 0;

			if (v >= t[b] || 2u * v < cs->val_min)
				continue;
			if (light_beside(vh, nb, i, cs->val_min, &mean) == 0 || (rel_u8 && 256u * v >= rel_u8 * mean))
				continue;
			for (c = 0; c < 3; c++)
				f[c] = (uint8_t)(f[c] || 2u * span_max(hc + (size_t)c * 2u * nb, i0, i1) >= v);
		}
		for (c = 0; c < 3; c++) {
			dl[(size_t)c * nb + b] = f[c];
			any = any || f[c];
		}
	}
	if (any)
		for (c = 0; c < 3; c++) {
			memcpy(e, dl + (size_t)c * nb, nb);
			faint_distance(e, nb, dl + (size_t)c * nb, 1);
			faint_distance(e, nb, dr + (size_t)c * nb, -1);
		}
	return any;
}

/* A faint fringe of c lies within c's window of block b. */
static bool faint_near(const struct fringe_colour_stage *cs, const uint8_t *dl, const uint8_t *dr, uint32_t nb,
		       uint32_t b, uint32_t c)
{
	return FRINGE__MIN(dl[(size_t)c * nb + b], dr[(size_t)c * nb + b]) <= (cs->window[c] + BLOCK - 1u) / BLOCK;
}

bool fringe__colour_line(const struct fringe_colour_stage *cs, const uint8_t *src, uint32_t step, uint32_t ri,
			 uint32_t bi, uint32_t len, uint32_t sat, uint8_t *ws, uint8_t *lifted_rgb, uint8_t *refl_rgb)
{
	uint32_t nb = blocks_of(len), idx[3], c, j, b, i;
	uint8_t *e = ws, *pre = ws + nb, *suf = ws + 2u * nb, *r = ws + 3u * nb, *hi = ws + 6u * nb, *near = ws + 9u * nb;
	uint8_t *thr = ws + 10u * nb, *hc = ws + 11u * nb, *dl = ws + 17u * nb, *dr = ws + 20u * nb;
	uint16_t *g = (uint16_t *)(void *)(ws + FRINGE__ALIGN8(23u * (size_t)nb));
	uint8_t *vh = pre; /* 2 nb: pre and suf */
	uint8_t *ths = near; /* free after the sides */
	bool lift = false, any, tinted = false;
	const uint8_t *p;

	idx[0] = ri;
	idx[1] = 1;
	idx[2] = bi;
	/* block maxima of the three channels in one pass, over every other
	 * pixel (a fringe's peak is at least 8 px wide at 16 px per period and
	 * more: within 1 px of it the intensity is within 2.4 % of the top);
	 * r holds them (RGB planes) until the windows, hc the white-balanced
	 * maxima of each half block (8 px; RGB planes of 2 nb) */
	for (b = 0; b < nb; b++) {
		uint32_t m[2][3] = {{0, 0, 0}, {0, 0, 0}}, j1 = FRINGE__MIN((b + 1u) * BLOCK, len), h, jh;

		for (h = 0, j = b * BLOCK; h < 2u; h++) {
			jh = FRINGE__MIN(b * BLOCK + (h + 1u) * (BLOCK / 2u), j1);
			for (p = src + (size_t)j * step; j < jh; j += 2u, p += 2u * (size_t)step) {
				m[h][0] = FRINGE__MAX(m[h][0], p[ri]);
				m[h][1] = FRINGE__MAX(m[h][1], p[1]);
				m[h][2] = FRINGE__MAX(m[h][2], p[bi]);
			}
		}
		for (h = 0; h < 2u; h++)
			for (c = 0; c < 3; c++) {
				m[h][c] = FRINGE__MIN((m[h][c] * cs->wb_q12[c] + 2048u) >> 12, 255u);
				hc[(size_t)c * 2u * nb + 2u * b + h] = (uint8_t)m[h][c];
			}
		for (c = 0; c < 3; c++)
			r[(size_t)c * nb + b] = (uint8_t)FRINGE__MAX(m[0][c], m[1][c]);
	}
	memset(near, 0, nb);
	for (c = 0; c < 3; c++) {
		uint32_t w = (cs->window[c] + BLOCK / 2u) / BLOCK;

		memcpy(e, r + (size_t)c * nb, nb);
		channel_peaks(e, nb, FRINGE__MAX(w, 1u), cs->near_blocks, c, pre, suf, r + (size_t)c * nb,
			      hi + (size_t)c * nb, near);
	}
	/* the side of a block, one for its three channels: the lower windows'
	 * (its surface's, beside a brighter one), unless a channel of its own
	 * neighbourhood is brighter than that (it lies on the brighter surface,
	 * near its edge): then the higher windows' */
	for (b = 0; b < nb; b++)
		if (near[b] & 7u)
			for (c = 0; c < 3; c++)
				r[(size_t)c * nb + b] = hi[(size_t)c * nb + b];
	/* Per block its lift threshold thr (lift times its strongest channel;
	 * 0 when too dark to lift) and its colour threshold ths (0.85 of it: a
	 * weaker channel makes the colour saturated, S > 0.15). */
	for (b = 0; b < nb; b++) {
		uint32_t rmax = block_rmax(cs, r, nb, b);

		thr[b] = (uint8_t)(rmax >= cs->val_min ? (rmax * cs->lift_u8 + 128u) >> 8 : 0u);
		ths[b] = (uint8_t)((rmax * COLOUR_U8 + 128u) >> 8);
		for (c = 0; c < 3; c++)
			if (cs->lit[c] && r[(size_t)c * nb + b] < ths[b])
				tinted = true;
	}
	if (!tinted) { /* every block balanced (a white or grey line): nothing to lift */
		write_refl(r, nb, len, refl_rgb);
		return false;
	}
	/* V of each half block (into pre and suf, 2 nb, free after the windows) */
	for (i = 0; i < 2u * nb; i++)
		vh[i] = (uint8_t)FRINGE__MAX(FRINGE__MAX(hc[i], hc[2u * nb + i]), hc[4u * nb + i]);
	/* the gains: only a channel with a faint fringe of its own in its window */
	any = mark_faint(cs, vh, hc, thr, 0, nb, e, dl, dr);
	for (b = 0; b < nb; b++) {
		/* a block in a shadow (its V at noise level) lifts nothing */
		uint32_t vb = FRINGE__MAX(vh[2u * b], vh[2u * b + 1u]);

		for (c = 0; c < 3; c++) {
			uint32_t gc = 256u, rc = r[(size_t)c * nb + b];

			if (any && cs->lit[c] && rc < thr[b] && 2u * vb >= cs->val_min && faint_near(cs, dl, dr, nb, b, c))
				gc = FRINGE__MIN(((uint32_t)thr[b] << 8) / FRINGE__MAX(rc, 1u), cs->gain_max_q8);
			g[3u * b + c] = (uint16_t)gc;
			lift = lift || gc != 256u;
		}
	}
	/* the colour of a block not lifted: a channel below ths takes the higher
	 * of its two windows (both sides: more of its fringes), and still below
	 * ths without a dim fringe of its own (below ths and DIP_U8 of its
	 * neighbouring fringes' mean: not shading) in its window it is as
	 * strong as the strongest: its windows missed its fringes */
	any = mark_faint(cs, vh, hc, ths, DIP_U8, nb, e, dl, dr);
	for (b = 0; b < nb; b++) {
		uint32_t rmax = block_rmax(cs, r, nb, b);

		for (c = 0; c < 3; c++) {
			uint8_t *rc = r + (size_t)c * nb + b;

			if (!cs->lit[c] || g[3u * b + c] != 256u || *rc >= ths[b])
				continue;
			*rc = (uint8_t)FRINGE__MIN(FRINGE__MAX(*rc, hi[(size_t)c * nb + b]), rmax);
			if (*rc < ths[b] && !(any && faint_near(cs, dl, dr, nb, b, c)))
				*rc = (uint8_t)rmax;
		}
	}
	write_refl(r, nb, len, refl_rgb);
	if (!lift || !lifted_rgb)
		return false;
	for (j = 0, p = src; j < len; j++, p += step) {
		const uint16_t *gb = g + 3u * (j / BLOCK);

		for (c = 0; c < 3; c++) {
			uint32_t v = p[idx[c]];

			if (gb[c] != 256u && v < sat)
				v = FRINGE__MIN((v * gb[c] + 128u) >> 8, sat - 1u);
			lifted_rgb[3u * j + c] = (uint8_t)v;
		}
	}
	return true;
}

void fringe__colour(const struct fringe_decoder *dec, struct fringe__line *line)
{
	const struct fringe_decode_config *c = &dec->cfg;
	const struct fringe_image *img = line->img;
	uint32_t len = line->len, ri = img->format == FRINGE_FMT_BGR888 ? 2u : 0u, step, j;
	uint8_t *refl = line->out->surface_rgb ? line->colour_ws + fringe__colour_workspace(len) : NULL;
	const uint8_t *p;
	size_t o, istep;

	if (c->orientation == FRINGE_VERTICAL) {
		p = img->data + (size_t)line->index * img->stride;
		step = 3u;
		o = (size_t)line->index * c->width;
		istep = 1;
	} else {
		p = img->data + (size_t)line->index * 3u;
		step = img->stride;
		o = line->index;
		istep = c->width;
	}
	if (refl && istep == 1) /* the surface's line is contiguous: written in place */
		refl = line->out->surface_rgb + 3u * o;
	line->lifted = fringe__colour_line(&dec->colour, p, step, ri, 2u - ri, len, c->saturation_max, line->colour_ws,
					   dec->colour.on ? line->lifted_rgb : NULL, refl);
	if (!refl || istep == 1)
		return;
	for (j = 0; j < len; j++, o += istep) {
		uint8_t *q = line->out->surface_rgb + 3u * o;

		q[0] = refl[3u * j];
		q[1] = refl[3u * j + 1u];
		q[2] = refl[3u * j + 2u];
	}
}
