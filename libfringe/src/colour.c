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
 * unless the neighbour reflects c less: then the min takes the neighbour's
 * lower value near the boundary, which lifts the channel more than needed
 * there, and the classifier sees a paler, still well separated hue).
 *
 * The sliding maximum is van Herk / Gil-Werman: blocks of W + 1 pixels,
 * prefix and suffix maxima inside each block, max[j, j + W] =
 * max(suffix[j], prefix[j + W]): three comparisons per pixel and channel,
 * whatever W.
 *
 * Fixed point: channels and reflectances in DN (u8), white balance in Q12,
 * gains in Q8 (256 = 1), cached while the reflectances do not change (they
 * change only where a window's peak enters or leaves).
 */
#include "internal.h"

#define DEFAULT_LIFT_U8 115     /* 0.45 */
#define DEFAULT_GAIN_MAX_Q4 128 /* 8.0 */
#define DEFAULT_VAL_MIN 24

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
	return 0;
}

size_t fringe__colour_workspace(uint32_t len)
{
	return 6u * (size_t)len; /* e, prefix, suffix (len each) and R (3 len) */
}

/* R of one channel: e (smoothed, white balanced) -> min of the one-sided
 * window peaks, into r. pre and suf are scratch of len. */
static void channel_peaks(const uint8_t *e, uint32_t len, uint32_t w, uint8_t *pre, uint8_t *suf, uint8_t *r)
{
	uint32_t j, b = w + 1u, k, whole = 0;

	for (j = 0, k = 0; j < len; j++, k++) {
		if (k == b)
			k = 0;
		pre[j] = k == 0 ? e[j] : FRINGE__MAX(pre[j - 1], e[j]);
		whole = FRINGE__MAX(whole, e[j]);
	}
	/* suffix maxima: blocks end at b - 1, 2b - 1, ... and at the line's end */
	for (j = len; j-- > 0;) {
		bool end = j + 1u == len || (j + 1u) % b == 0;

		suf[j] = end ? e[j] : FRINGE__MAX(suf[j + 1], e[j]);
	}
	for (j = 0; j < len; j++) {
		bool left = j >= w, right = j + w < len;
		uint32_t lv = left ? FRINGE__MAX(suf[j - w], pre[j]) : 0u;
		uint32_t rv = right ? FRINGE__MAX(suf[j], pre[j + w]) : 0u;

		r[j] = (uint8_t)(left && right ? FRINGE__MIN(lv, rv) : left ? lv : right ? rv : whole);
	}
}

void fringe__colour_line(const struct fringe_colour_stage *cs, const uint8_t *src, uint32_t step, uint32_t ri,
			 uint32_t bi, uint32_t len, uint32_t sat, uint8_t *ws, uint8_t *lifted_rgb, uint8_t *refl_rgb)
{
	uint8_t *e = ws, *pre = ws + len, *suf = ws + 2u * len, *r = ws + 3u * len;
	uint32_t idx[3], c, j, g[3] = {256u, 256u, 256u}, last[3] = {256u, 256u, 256u};
	const uint8_t *p;

	idx[0] = ri;
	idx[1] = 1;
	idx[2] = bi;
	for (c = 0; c < 3; c++) {
		uint32_t wb = cs->wb_q12[c];

		for (j = 0, p = src; j < len; j++, p += step) {
			uint32_t a = j > 0 ? (p - step)[idx[c]] : p[idx[c]];
			uint32_t z = j + 1u < len ? (p + step)[idx[c]] : p[idx[c]];
			uint32_t s = (a + 2u * p[idx[c]] + z + 2u) >> 2;

			e[j] = (uint8_t)FRINGE__MIN((s * wb + 2048u) >> 12, 255u);
		}
		channel_peaks(e, len, cs->window[c], pre, suf, r + (size_t)c * len);
	}
	for (j = 0, p = src; j < len; j++, p += step) {
		uint32_t rc[3], rmax = 0;

		for (c = 0; c < 3; c++) {
			rc[c] = r[(size_t)c * len + j];
			if (cs->lit[c])
				rmax = FRINGE__MAX(rmax, rc[c]);
		}
		if (rc[0] != last[0] || rc[1] != last[1] || rc[2] != last[2]) {
			uint32_t thr = (rmax * cs->lift_u8 + 128u) >> 8;

			for (c = 0; c < 3; c++) {
				g[c] = 256u;
				if (cs->lit[c] && rmax >= cs->val_min && rc[c] < thr)
					g[c] = FRINGE__MIN((thr << 8) / FRINGE__MAX(rc[c], 1u), cs->gain_max_q8);
				last[c] = rc[c];
			}
		}
		for (c = 0; c < 3; c++) {
			uint32_t v = p[idx[c]];

			if (g[c] != 256u && v < sat)
				v = FRINGE__MIN((v * g[c] + 128u) >> 8, sat - 1u);
			lifted_rgb[3u * j + c] = (uint8_t)v;
			if (refl_rgb)
				refl_rgb[3u * j + c] = (uint8_t)rc[c];
		}
	}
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
	fringe__colour_line(&dec->colour, p, step, ri, 2u - ri, len, c->saturation_max, line->colour_ws,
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
