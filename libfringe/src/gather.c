/*
 * The first stage of a line: gather the pixels of one line of the camera
 * frame (a row, or a column for FRINGE_HORIZONTAL), RGB -> HSV, hue class,
 * saturation flag, and V with its edge padding for the low-pass filter.
 */
#include "internal.h"

/* Pads the line v = v_pad + r (len samples) with r samples on each side by
 * odd reflection about the end sample, v[-t] = 2 v[0] - v[t] (clamped to
 * 0..255): it continues the slope, so the low-pass filter does not bend the
 * intensity at the ends (replicating the end sample flattens it and moves
 * the phase of the last pixels by up to a tenth of a fringe). Lines of up to
 * r samples are padded by replication. */
static void pad_ends(uint8_t *v_pad, uint32_t len, uint32_t r)
{
	uint8_t *v = v_pad + r;
	uint32_t t;
	int32_t x;

	for (t = 1; t <= r; t++) {
		if (len > r) {
			x = 2 * (int32_t)v[0] - (int32_t)v[t];
			v[-(int32_t)t] = (uint8_t)(x < 0 ? 0 : x > 255 ? 255 : x);
			x = 2 * (int32_t)v[len - 1] - (int32_t)v[len - 1 - t];
			v[len - 1 + t] = (uint8_t)(x < 0 ? 0 : x > 255 ? 255 : x);
		} else {
			v[-(int32_t)t] = v[0];
			v[len - 1 + t] = v[len - 1];
		}
	}
}

/* The colour row kernel, C reference: n pixels from p (step bytes apart)
 * into v, pflag and code. fringe__hsv() in pieces: the hue only where S and
 * V pass the classifier, its class from the decoder's bin table and exactly
 * where a class boundary crosses the bin. */
void fringe__gather_row_c(const struct fringe__gather_row *g, const uint8_t *p, size_t step, uint32_t n, uint8_t *v,
			  uint8_t *pflag, uint8_t *code)
{
	const struct fringe__classifier *cls = g->cls;
	uint32_t ri = g->ri, bi = 2u - ri, sat = g->sat_max, j;

	for (j = 0; j < n; j++, p += step) {
		uint32_t r0 = p[ri], g0 = p[1], b0 = p[bi], mx, mn, d, s;
		uint16_t h;
		uint8_t k = FRINGE_CODE_UNKNOWN;

		mx = FRINGE__MAX(FRINGE__MAX(r0, g0), b0);
		mn = FRINGE__MIN(FRINGE__MIN(r0, g0), b0);
		d = mx - mn;
		s = (d * fringe__recip_sat[mx] + 32768u) >> 16;
		v[j] = (uint8_t)mx;
		pflag[j] = mx >= sat;
		if (s >= cls->sat_min && mx >= cls->val_min) {
			h = fringe__hue(r0, g0, b0, mx, d);
			k = g->hue_code[h >> 6];
			if (k == FRINGE__HUE_MIXED)
				k = fringe__classify(cls, h, (uint8_t)s, (uint8_t)mx);
		}
		code[j] = k;
	}
}

/* Reads the line into v_pad (with edge padding of r samples on each side);
 * in colour mode also classifies each pixel; marks saturated ones. */
void fringe__gather(const struct fringe_decoder *dec, struct fringe__line *line)
{
	const struct fringe_decode_config *c = &dec->cfg;
	const struct fringe_image *img = line->img;
	uint32_t len = line->len, r = dec->taps / 2u, bpp = fringe__bpp(img->format), j, step;
	uint32_t sat = c->saturation_max, ri = img->format == FRINGE_FMT_BGR888 ? 2u : 0u; /* index of R */
	const uint8_t *p;
	uint8_t *v_pad = line->v_pad, *v = v_pad + r, *code = line->code, *pflag = line->pflag;

	if (line->lifted) { /* the colour stage's line, RGB */
		p = line->lifted_rgb;
		step = 3u;
		ri = 0;
	} else if (c->orientation == FRINGE_VERTICAL) {
		p = img->data + (size_t)line->index * img->stride;
		step = bpp;
	} else {
		p = img->data + (size_t)line->index * bpp;
		step = img->stride;
	}
	if (bpp == 1) {
		for (j = 0; j < len; j++, p += step) {
			v[j] = p[0];
			pflag[j] = p[0] >= sat;
			code[j] = FRINGE_CODE_UNKNOWN;
		}
	} else if (!line->cls) {
		for (j = 0; j < len; j++, p += step) {
			uint32_t m = FRINGE__MAX(FRINGE__MAX(p[0], p[1]), p[2]);

			v[j] = (uint8_t)m;
			pflag[j] = m >= sat;
			code[j] = FRINGE_CODE_UNKNOWN;
		}
	} else {
		struct fringe__gather_row g;

		g.cls = line->cls;
		g.hue_code = dec->hue_code;
		g.ri = ri;
		g.sat_max = sat;
		line->k->gather_row(&g, p, step, len, v, pflag, code);
	}
	pad_ends(v_pad, len, r);
}
