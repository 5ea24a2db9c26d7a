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

/* Blocks of BLOCK px (0.8 of the default camera period): the reflectance is estimated per block, which costs
 * one comparison per pixel and channel; the windows are whole blocks. */
#define BLOCK 16u

int fringe__colour_init(struct fringe_colour_stage *cs, const struct fringe_colour_config *cfg,
			const struct fringe_pattern *pat, uint32_t period_q16, uint32_t len)
{
	uint32_t c, i, w, top = 0;
	bool all_zero = true;

	memset(cs, 0, sizeof(*cs));
	if (!cfg || !cfg->on)
		return 0;
	if (cfg->on != 1 || !pat || pat->count == 0)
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
	cs->on = 1;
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
	 * each), the side flags (nb), then the gains (3 nb, u16) */
	return FRINGE__ALIGN8(10u * (size_t)blocks_of(len)) + 6u * (size_t)blocks_of(len);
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

bool fringe__colour_line(const struct fringe_colour_stage *cs, const uint8_t *src, uint32_t step, uint32_t ri,
			 uint32_t bi, uint32_t len, uint32_t sat, uint8_t *ws, uint8_t *lifted_rgb, uint8_t *refl_rgb)
{
	uint32_t nb = blocks_of(len), idx[3], c, j, b;
	uint8_t *e = ws, *pre = ws + nb, *suf = ws + 2u * nb, *r = ws + 3u * nb, *hi = ws + 6u * nb, *near = ws + 9u * nb;
	uint16_t *g = (uint16_t *)(void *)(ws + FRINGE__ALIGN8(10u * (size_t)nb));
	bool lift = false;
	const uint8_t *p;

	idx[0] = ri;
	idx[1] = 1;
	idx[2] = bi;
	/* block maxima of the three channels in one pass, over every other
	 * pixel (a fringe's peak is at least 8 px wide at 16 px per period and
	 * more: within 1 px of it the intensity is within 2.4 % of the top);
	 * r holds them (RGB planes) until the windows */
	for (b = 0; b < nb; b++) {
		uint32_t m0 = 0, m1 = 0, m2 = 0, j1 = FRINGE__MIN((b + 1u) * BLOCK, len);

		for (j = b * BLOCK, p = src + (size_t)j * step; j < j1; j += 2u, p += 2u * (size_t)step) {
			m0 = FRINGE__MAX(m0, p[ri]);
			m1 = FRINGE__MAX(m1, p[1]);
			m2 = FRINGE__MAX(m2, p[bi]);
		}
		r[b] = (uint8_t)FRINGE__MIN((m0 * cs->wb_q12[0] + 2048u) >> 12, 255u);
		r[nb + b] = (uint8_t)FRINGE__MIN((m1 * cs->wb_q12[1] + 2048u) >> 12, 255u);
		r[2u * nb + b] = (uint8_t)FRINGE__MIN((m2 * cs->wb_q12[2] + 2048u) >> 12, 255u);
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
	/* the gains of each block */
	for (b = 0; b < nb; b++) {
		uint32_t rc[3], rmax = 0, thr;

		for (c = 0; c < 3; c++) {
			rc[c] = r[(size_t)c * nb + b];
			if (cs->lit[c])
				rmax = FRINGE__MAX(rmax, rc[c]);
		}
		thr = (rmax * cs->lift_u8 + 128u) >> 8;
		for (c = 0; c < 3; c++) {
			uint32_t gc = 256u;

			if (cs->lit[c] && rmax >= cs->val_min && rc[c] < thr)
				gc = FRINGE__MIN((thr << 8) / FRINGE__MAX(rc[c], 1u), cs->gain_max_q8);
			g[3u * b + c] = (uint16_t)gc;
			lift = lift || gc != 256u;
		}
	}
	if (refl_rgb)
		for (b = 0; b < nb; b++) {
			uint8_t v0 = r[b], v1 = r[nb + b], v2 = r[2u * nb + b];
			uint32_t j1 = FRINGE__MIN((b + 1u) * BLOCK, len);

			for (j = b * BLOCK; j < j1; j++) {
				refl_rgb[3u * j] = v0;
				refl_rgb[3u * j + 1u] = v1;
				refl_rgb[3u * j + 2u] = v2;
			}
		}
	if (!lift)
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
	line->lifted = fringe__colour_line(&dec->colour, p, step, ri, 2u - ri, len, c->saturation_max, line->colour_ws,
					   line->lifted_rgb, refl);
	if (!refl)
		return;
	for (j = 0; j < len; j++, o += istep) {
		uint8_t *q = line->out->surface_rgb + 3u * o;

		q[0] = refl[3u * j];
		q[1] = refl[3u * j + 1u];
		q[2] = refl[3u * j + 2u];
	}
}
