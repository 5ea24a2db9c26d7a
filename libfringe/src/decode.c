/*
 * The decoder: configuration, workspace and the per-line pipeline
 * (fringe/decode.h). Per line:
 *   gather + HSV + classify -> low-pass V -> extrema -> demod (N, phase)
 *   -> fringes and colour votes -> order chain -> per-pixel outputs.
 */
#include "internal.h"

#define DEFAULT_SIGMA_Q16 7864u /* 0.12 * 65536 = 7864.3 (docs/method.md §9) */
#define DEFAULT_PROMINENCE 8
#define DEFAULT_MODULATION_MIN 16
#define DEFAULT_SATURATION_MAX 254
#define HUE_MIXED 0xFE /* hue_code[] entry: classify this bin's pixels exactly */

static uint32_t bpp_of(uint32_t format)
{
	return format == FRINGE_FMT_GREY8 ? 1u : (format == FRINGE_FMT_RGB888 || format == FRINGE_FMT_BGR888) ? 3u : 0u;
}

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
	if (c->demod == FRINGE_DEMOD_DEFAULT)
		c->demod = fringe__demod_default();
	if (c->sigma_q16 == 0)
		c->sigma_q16 = DEFAULT_SIGMA_Q16;
	if (c->prominence_u8 == 0)
		c->prominence_u8 = DEFAULT_PROMINENCE;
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
		return 0;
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
		dec->hue_code[i] = j < 64u ? HUE_MIXED : code0;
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
	return 0;
}

/* Workspace layout for one line of len pixels (every block 8-aligned). */
struct layout {
	size_t v_pad, code, pflag, mod, vf, norm, wrapped, ext_pos, ext_val, ext_max, fr, cand, bp, acc, total;
	uint32_t fr_max;
};

#define ALIGN8(x) (((x) + 7u) & ~(size_t)7u)

static void layout_of(uint32_t len, uint32_t taps, struct layout *l)
{
	size_t o = 0;

	l->fr_max = len / 2u + 4u; /* one per minimum, the end partials and fragments */
	l->v_pad = o;
	o = ALIGN8(o + len + taps);
	l->code = o;
	o = ALIGN8(o + len);
	l->pflag = o;
	o = ALIGN8(o + len);
	l->mod = o;
	o = ALIGN8(o + len);
	l->vf = o;
	o = ALIGN8(o + 2u * len);
	l->norm = o;
	o = ALIGN8(o + 2u * len);
	l->wrapped = o;
	o = ALIGN8(o + 2u * len);
	l->ext_pos = o;
	o = ALIGN8(o + 4u * (len + 1u));
	l->ext_val = o;
	o = ALIGN8(o + 2u * (len + 1u));
	l->ext_max = o;
	o = ALIGN8(o + len + 1u);
	l->fr = o;
	o = ALIGN8(o + sizeof(struct fringe__fringe) * l->fr_max);
	l->cand = o;
	o = ALIGN8(o + 4u * l->fr_max);
	l->bp = o;
	o = ALIGN8(o + (size_t)FRINGE__ORDER_STATES * l->fr_max);
	l->acc = o;
	o = ALIGN8(o + 4u * len);
	l->total = o;
}

FRINGE_API size_t fringe_decode_workspace_size(const struct fringe_decoder *dec)
{
	struct layout l;

	if (!dec || dec->line_len == 0)
		return 0;
	layout_of(dec->line_len, dec->taps, &l);
	return l.total;
}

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

/* Reads line `line` of img into v_pad (with edge padding of r samples on
 * each side); in colour mode also classifies each pixel and marks
 * saturated ones (pflag bit 0). */
static void gather(const struct fringe_decoder *dec, const struct fringe__classifier *cls, const struct fringe_image *img,
		   uint32_t line, uint8_t *v_pad, uint8_t *code, uint8_t *pflag)
{
	const struct fringe_decode_config *c = &dec->cfg;
	uint32_t len = dec->line_len, r = dec->taps / 2u, bpp = bpp_of(img->format), j, step;
	uint32_t ri = img->format == FRINGE_FMT_BGR888 ? 2u : 0u, bi = 2u - ri, sat = c->saturation_max;
	const uint8_t *p;
	uint8_t *v = v_pad + r;

	if (c->orientation == FRINGE_VERTICAL) {
		p = img->data + (size_t)line * img->stride;
		step = bpp;
	} else {
		p = img->data + (size_t)line * bpp;
		step = img->stride;
	}
	if (bpp == 1) {
		for (j = 0; j < len; j++, p += step) {
			v[j] = p[0];
			pflag[j] = p[0] >= sat;
			code[j] = FRINGE_CODE_UNKNOWN;
		}
	} else if (!cls) {
		for (j = 0; j < len; j++, p += step) {
			uint32_t m = FRINGE__MAX(FRINGE__MAX(p[0], p[1]), p[2]);

			v[j] = (uint8_t)m;
			pflag[j] = m >= sat;
			code[j] = FRINGE_CODE_UNKNOWN;
		}
	} else {
		/* fringe__hsv() in pieces: the hue only where S and V pass the classifier */
		for (j = 0; j < len; j++, p += step) {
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
				k = dec->hue_code[h >> 6];
				if (k == HUE_MIXED)
					k = fringe__classify(cls, h, (uint8_t)s, (uint8_t)mx);
			}
			code[j] = k;
		}
	}
	pad_ends(v_pad, len, r);
}

/* Colour vote of pixels [j0, j1) over the central ones (N > 1/2): the
 * majority code when it has at least 2 votes and more than twice the
 * runner-up, else unknown. *ncen: the number of central pixels. */
static uint8_t vote(const uint8_t *code, const uint8_t *pflag, const uint16_t *norm, uint32_t j0, uint32_t j1,
		    uint32_t kk, uint32_t *ncen)
{
	uint32_t counts[FRINGE_MAX_K], best = 0, second = 0, bi = 0, i, j, nc = 0;

	for (i = 0; i < kk; i++)
		counts[i] = 0;
	for (j = j0; j < j1; j++) {
		if (norm[j] <= 16384)
			continue;
		nc++;
		if (code[j] < kk && !pflag[j])
			counts[code[j]]++;
	}
	for (i = 0; i < kk; i++) {
		if (counts[i] > best) {
			second = best;
			best = counts[i];
			bi = i;
		} else if (counts[i] > second) {
			second = counts[i];
		}
	}
	*ncen = nc;
	return best >= 2 && best > 2u * second ? (uint8_t)bi : FRINGE_CODE_UNKNOWN;
}

/* A fringe that is only the pixels [j0, j1) between a line's end and its
 * first or last extremum (no extremum of its own: never good). */
static void fragment(struct fringe__fringe *f, uint32_t j0, uint32_t j1, const uint8_t *code, const uint8_t *pflag,
		     const uint16_t *norm, uint32_t kk)
{
	uint32_t ncen;

	memset(f, 0, sizeof(*f));
	f->j0 = j0;
	f->j1 = j1;
	f->jm = j0;
	f->order = -1;
	f->partial = 2;
	f->code = vote(code, pflag, norm, j0, j1, kk, &ncen);
}

/* Splits the line into fringes (trough to trough, plus partial ones at the
 * ends), checks their width and modulation, and votes their colour. The
 * pixels [jf, je) are demodulated; those beyond the end extrema join the end
 * fringe they belong to, or make a fragment (partial = 2) of the fringe
 * beyond. */
static uint32_t make_fringes(const struct fringe_decoder *dec, const int32_t *pos, const uint16_t *val,
			     const uint8_t *is_max, uint32_t ne, const uint8_t *code, const uint8_t *pflag,
			     const uint16_t *norm, uint32_t jf, uint32_t je, struct fringe__fringe *fr)
{
	const struct fringe_decode_config *c = &dec->cfg;
	uint32_t len = dec->line_len, nf = 0, m, kk = c->classify.k, j1;
	/* widths in px * 256 against the period P (16.16 >> 8): half in [0.2, 1.0] P,
	 * whole in [0.45, 1.8] P */
	uint32_t P8 = c->period_q16 >> 8;
	uint32_t half_min = P8 / 5u, half_max = P8, whole_min = P8 * 9u / 20u, whole_max = P8 * 9u / 5u;
	uint32_t mod_min = (uint32_t)c->modulation_min << 8;

	if (ne == 0)
		return 0;
	/* before a first minimum: the falling end of the fringe before */
	j1 = ((uint32_t)pos[0] + 255u) >> 8;
	if (!is_max[0] && jf < j1)
		fragment(&fr[nf++], jf, j1, code, pflag, norm, kk);
	for (m = 0; m < ne; m++) {
		uint32_t a, b, e, ncen;
		bool good = true;
		struct fringe__fringe *f;

		if (is_max[m] && m != 0)
			continue;
		if (m + 1 >= ne)
			break; /* a last minimum bounds no pixel */
		/* extrema of this fringe: a = its first, e = its last */
		a = m;
		if (is_max[m]) {
			e = m + 1; /* leading partial: max -> min */
		} else {
			e = m + 2 < ne ? m + 2 : m + 1;
		}
		f = &fr[nf++];
		f->j0 = ((uint32_t)pos[a] + 255u) >> 8;
		f->j1 = FRINGE__MIN(((uint32_t)pos[e] + 255u) >> 8, len);
		f->partial = (uint8_t)(e - a == 1);
		f->order = -1;
		f->proven = f->edge = 0;
		f->shaped = (uint8_t)(e - a == 2);
		f->half_mod = 0;
		f->only = 0;
		f->hw[0] = f->hw[1] = 0;
		f->hm[0] = f->hm[1] = 0;
		f->jm = is_max[a] ? f->j0 : FRINGE__MIN(((uint32_t)pos[a + 1] + 255u) >> 8, len);
		for (b = a; b < e; b++) {
			uint32_t w = (uint32_t)(pos[b + 1] - pos[b]);
			uint32_t mv = val[b] > val[b + 1] ? val[b] - val[b + 1] : val[b + 1] - val[b];
			bool near_prev = false, near_next = false, has_ref = false;

			f->hw[is_max[b]] = (uint16_t)FRINGE__MIN(w, 65535u);
			f->hm[is_max[b]] = (uint16_t)mv; /* at most 255 * 256 */
			if (mv >= mod_min)
				f->half_mod |= (uint8_t)(1u << is_max[b]);

			if (w < half_min || w > half_max || mv < mod_min)
				good = false;
			if (mv < mod_min || w < half_min || w > 3u * P8)
				f->shaped = 0;
			/* against the neighbouring half periods (the local period, which
			 * follows a smooth change of scale): a half cut by a depth step is
			 * off by more than 30 % from both (most are); agreeing with one
			 * is enough, so a fringe beside a cut one stays good */
			if (b >= 1) {
				uint32_t ref = (uint32_t)(pos[b] - pos[b - 1]);

				has_ref = true;
				near_prev = 10u * w <= 13u * ref && 10u * w >= 7u * ref;
			}
			if (b + 2 < ne) {
				uint32_t ref = (uint32_t)(pos[b + 2] - pos[b + 1]);

				has_ref = true;
				near_next = 10u * w <= 13u * ref && 10u * w >= 7u * ref;
			}
			if (has_ref && !near_prev && !near_next)
				good = false;
		}
		if (e - a == 2) {
			uint32_t w = (uint32_t)(pos[e] - pos[a]);

			if (w < whole_min || w > whole_max)
				good = false;
		}
		if (m == 0 && is_max[0] && jf < f->j0) {
			f->j0 = jf; /* the rising pixels before the first maximum */
			f->jm = ((uint32_t)pos[0] + 255u) >> 8;
		}
		if (e == ne - 1 && is_max[e] && je > f->j1)
			f->j1 = je; /* the falling pixels after the last maximum */
		f->code = vote(code, pflag, norm, f->j0, f->j1, kk, &ncen);
		/* a sinusoid is above its middle on half its period; a half cut by
		 * a shadow or a step keeps much less */
		if (10u * ncen < 3u * (f->j1 - f->j0))
			f->shaped = 0;
		f->good = (uint8_t)good;
	}
	/* after a last minimum: the rising start of the fringe after */
	j1 = FRINGE__MIN(((uint32_t)pos[ne - 1] + 255u) >> 8, len);
	if (!is_max[ne - 1] && j1 < je)
		fragment(&fr[nf++], j1, je, code, pflag, norm, kk);
	return nf;
}

/* Adds the optional correction table to a wrapped phase: correction in
 * turn16, interpolated between entries i = w >> 8 and i + 1 (mod 256). */
static int32_t corrected(const int16_t *corr, uint32_t w)
{
	uint32_t i = w >> 8, fr = w & 255u;
	int32_t a, b;

	if (!corr)
		return (int32_t)w;
	a = corr[i];
	b = corr[(i + 1u) & (FRINGE_PHASE_CORR_SIZE - 1u)];
	return (int32_t)w + a + (((b - a) * (int32_t)fr + 128) >> 8);
}

/* Writes line's pixels into the output planes and returns its valid count.
 * Outside [jf, je) (before the first or after the last extremum) a pixel is
 * EDGE. Inside, it belongs to the first fringe whose end is beyond it, if it
 * lies in [j0, j1); it has that fringe's order when the fringe is proven
 * (only its valid half when the fringe is cut) and its own colour, where
 * classified away from the troughs, agrees with the fringe's. */
static int32_t write_line(const struct fringe_decoder *dec, uint32_t line, uint32_t jf, uint32_t je,
			  const struct fringe__fringe *fr, uint32_t nf, const uint8_t *code, const uint8_t *pflag,
			  const uint8_t *mod, const uint16_t *wrapped, const uint16_t *norm,
			  const struct fringe_decode_out *out)
{
	const struct fringe_decode_config *c = &dec->cfg;
	/* local copies: the compiler cannot know that the planes do not alias *out */
	uint32_t *o_phase = out->phase_q16;
	uint8_t *o_flags = out->flags, *o_quality = out->quality, *o_code = out->code;
	uint16_t *o_norm = out->norm_q15, *o_wrapped = out->wrapped_turn16, *o_order = out->order;
	const int16_t *corr = c->phase_corr_turn16;
	uint32_t len = dec->line_len, kk = c->classify.k, mod_min = c->modulation_min, j, fi = 0;
	uint32_t f_end = 0, v_lo = 0, v_hi = 0, f_order = FRINGE_ORDER_UNKNOWN, f_code = 0, f_edge = 0;
	bool grey = c->mode == FRINGE_MODE_GREY;
	size_t o, istep;
	int32_t valid = 0;

	if (c->orientation == FRINGE_VERTICAL) {
		o = (size_t)line * c->width;
		istep = 1;
	} else {
		o = line;
		istep = c->width;
	}
	for (j = 0; j < len; j++, o += istep) {
		uint32_t fl = 0, ph = FRINGE_PHASE_INVALID, ord = FRINGE_ORDER_UNKNOWN, q = 0, w = 0, n = 0;

		if (pflag[j])
			fl |= FRINGE_PX_SATURATED;
		if (j < jf || j >= je) {
			fl |= FRINGE_PX_EDGE;
		} else {
			q = mod[j];
			w = wrapped[j];
			n = norm[j];
			if (q < mod_min)
				fl |= FRINGE_PX_DARK;
			if (!grey) {
				if (nf && (j == jf || (j >= f_end && fi + 1 < nf))) {
					const struct fringe__fringe *f;

					while (fi + 1 < nf && j >= fr[fi].j1)
						fi++;
					f = &fr[fi];
					f_end = f->j1;
					/* the pixels with the fringe's order: [v_lo, v_hi) */
					v_lo = v_hi = 0;
					if (f->proven) {
						v_lo = f->only == 2 ? f->jm : f->j0;
						v_hi = f->only == 1 ? f->jm : f->j1;
					}
					f_order = (uint32_t)f->order;
					f_code = f->code;
					f_edge = f->edge ? FRINGE_PX_EDGE : 0u;
				}
				if (j < v_lo || j >= v_hi) {
					fl |= FRINGE_PX_NO_ORDER;
				} else {
					ord = f_order;
					fl |= f_edge;
					/* pixel-level colour check away from the troughs */
					if (code[j] < kk && code[j] != f_code && n >= 8192)
						fl |= FRINGE_PX_NO_ORDER;
				}
			}
		}
		if (fl == 0) {
			int64_t a = ((int64_t)(grey ? 0u : ord) << 16) + corrected(corr, w);

			if (grey) /* the wrapped phase stays wrapped (decode.h: < 65536) after the correction */
				a &= 0xFFFF;
			if (a >= 0 && a < (int64_t)FRINGE_PHASE_INVALID) {
				fl = FRINGE_PX_VALID;
				ph = (uint32_t)a;
				w = (uint32_t)a & 0xFFFFu;
				valid++;
			} else {
				fl = FRINGE_PX_EDGE;
			}
		}
		if (o_phase)
			o_phase[o] = ph;
		if (o_flags)
			o_flags[o] = (uint8_t)fl;
		if (o_quality)
			o_quality[o] = (uint8_t)q;
		if (o_code)
			o_code[o] = code[j];
		if (o_norm)
			o_norm[o] = (uint16_t)n;
		if (o_wrapped)
			o_wrapped[o] = (uint16_t)w;
		if (o_order)
			o_order[o] = (uint16_t)ord;
	}
	return valid;
}

static int32_t decode_line(const struct fringe_decoder *dec, const struct fringe__classifier *cls,
			   const struct fringe_image *img, uint32_t line, uint8_t *ws, const struct layout *l,
			   const struct fringe_decode_out *out)
{
	const struct fringe_decode_config *c = &dec->cfg;
	uint32_t len = dec->line_len, ne, nf = 0, jf, je, fi;
	uint8_t *v_pad = ws + l->v_pad, *code = ws + l->code, *pflag = ws + l->pflag, *mod = ws + l->mod;
	uint16_t *vf = (uint16_t *)(void *)(ws + l->vf), *norm = (uint16_t *)(void *)(ws + l->norm);
	uint16_t *wrapped = (uint16_t *)(void *)(ws + l->wrapped), *ext_val = (uint16_t *)(void *)(ws + l->ext_val);
	int32_t *ext_pos = (int32_t *)(void *)(ws + l->ext_pos);
	uint8_t *ext_max = ws + l->ext_max;
	struct fringe__fringe *fr = (struct fringe__fringe *)(void *)(ws + l->fr);
	bool grey = c->mode == FRINGE_MODE_GREY;

	gather(dec, grey ? NULL : cls, img, line, v_pad, code, pflag);
	fringe__filter_q8(v_pad, len, dec->kernel_q15, dec->taps, (uint32_t *)(void *)(ws + l->acc), vf);
	/* the thesis's extremum values are the filtered samples' (period 0: no sinusoid fit) */
	ne = fringe__extrema(vf, len, (uint32_t)c->prominence_u8 << 8,
			     c->demod == FRINGE_DEMOD_THESIS ? 0 : c->period_q16, ext_pos, ext_val, ext_max);
	fringe__demod_line(vf, len, ext_pos, ext_val, ext_max, ne, c->demod, FRINGE__EXT_ZONE_TURN16, norm, wrapped,
			   mod, &jf, &je);
	if (!grey && je > jf) {
		nf = make_fringes(dec, ext_pos, ext_val, ext_max, ne, code, pflag, norm, jf, je, fr);
		fringe__order_line(c->pattern, dec->window_pos, fr, nf,
				   c->edge_guard == FRINGE_EDGE_GUARD_OFF ? 0u : c->edge_guard,
				   (int32_t *)(void *)(ws + l->cand), ws + l->bp);
		if (out->stats) {
			out->stats->fringes += nf;
			for (fi = 0; fi < nf; fi++) {
				out->stats->proven += fr[fi].proven;
				out->stats->anchored += fr[fi].anchored;
			}
		}
	}

	return write_line(dec, line, jf, je, fr, nf, code, pflag, mod, wrapped, norm, out);
}

FRINGE_API int32_t fringe_decode_lines(const struct fringe_decoder *dec, const struct fringe_image *img,
				       uint32_t line0, uint32_t line1, void *work, size_t work_size,
				       const struct fringe_decode_out *out)
{
	struct fringe__classifier cls;
	struct layout l;
	uint32_t line, bpp, i;
	int32_t total = 0;

	if (!dec || !img || !out || !img->data || dec->line_len == 0 || line0 > line1 || line1 > dec->lines)
		return FRINGE_ERR_INVAL;
	if (img->width != dec->cfg.width || img->height != dec->cfg.height)
		return FRINGE_ERR_INVAL;
	bpp = bpp_of(img->format);
	if (bpp == 0 || (dec->cfg.mode == FRINGE_MODE_COLOUR && bpp != 3))
		return FRINGE_ERR_FORMAT;
	if (img->stride < img->width * bpp)
		return FRINGE_ERR_INVAL;
	if (!work || ((uintptr_t)work & 7u))
		return FRINGE_ERR_INVAL;
	layout_of(dec->line_len, dec->taps, &l);
	if (work_size < l.total)
		return FRINGE_ERR_NOMEM;
	if (dec->cfg.mode == FRINGE_MODE_COLOUR) {
		cls.k = dec->cfg.classify.k;
		for (i = 0; i < cls.k; i++)
			cls.centre[i] = dec->cfg.classify.centre_turn16[i];
		cls.sat_min = dec->cfg.classify.sat_min;
		cls.val_min = dec->cfg.classify.val_min;
		cls.max_dist = dec->cfg.classify.max_dist_turn16;
	}
	for (line = line0; line < line1; line++)
		total += decode_line(dec, &cls, img, line, (uint8_t *)work, &l, out);
	return total;
}

FRINGE_API int fringe_decode_check(const struct fringe_decode_stats *stats)
{
	if (!stats)
		return FRINGE_ERR_INVAL;
	return stats->anchored * 2 < stats->proven ? FRINGE_ERR_MISMATCH : 0;
}

/* --- period estimate ----------------------------------------------------- */

struct period_layout {
	size_t v_pad, vf, pos, val, max, sp, hist, acc, total;
};

#define PERIOD_TAPS_MAX 7 /* sigma 1 px -> 7 taps */

static void period_layout_of(uint32_t len, struct period_layout *l)
{
	size_t o = 0;

	l->v_pad = o;
	o = ALIGN8(o + len + PERIOD_TAPS_MAX);
	l->vf = o;
	o = ALIGN8(o + 2u * len);
	l->pos = o;
	o = ALIGN8(o + 4u * (len + 1u));
	l->val = o;
	o = ALIGN8(o + 2u * (len + 1u));
	l->max = o;
	o = ALIGN8(o + len + 1u);
	l->sp = o;
	o = ALIGN8(o + 4u * (len / 2u + 2u));
	l->hist = o; /* pass 1: len + 1 whole-pixel bins; pass 2: 256 sub-pixel bins */
	o = ALIGN8(o + 4u * FRINGE__MAX(len + 1u, 256u));
	l->acc = o;
	o = ALIGN8(o + 4u * len);
	l->total = o;
}

FRINGE_API size_t fringe_estimate_period_workspace_size(uint32_t line_len)
{
	struct period_layout l;

	if (line_len == 0 || line_len > FRINGE_MAX_SIDE)
		return 0;
	period_layout_of(line_len, &l);
	return l.total;
}

/* k-th smallest of a[0..n) (0-based), reordering a (quickselect). */
static int32_t select_kth(int32_t *a, uint32_t n, uint32_t k)
{
	uint32_t lo = 0, hi = n - 1;

	while (lo < hi) {
		int32_t pivot = a[lo + (hi - lo) / 2], t;
		uint32_t i = lo, j = hi;

		while (i <= j) {
			while (a[i] < pivot)
				i++;
			while (a[j] > pivot)
				j--;
			if (i <= j) {
				t = a[i];
				a[i] = a[j];
				a[j] = t;
				i++;
				if (j == 0)
					break;
				j--;
			}
		}
		if (k <= j)
			hi = j;
		else if (k >= i)
			lo = i;
		else
			break;
	}
	return a[k];
}

/* Median trough spacing of one line (px * 256), or -1 with fewer than 4 fringes. */
static int32_t line_period(const struct fringe_image *img, uint32_t orientation, uint32_t line, uint32_t len,
			   const uint16_t *kernel, uint32_t taps, uint8_t *ws, const struct period_layout *l)
{
	uint32_t bpp = bpp_of(img->format), r = taps / 2u, j, step, ne, nm = 0, m, mx;
	uint8_t *v_pad = ws + l->v_pad, *v = v_pad + r, *is_max = ws + l->max;
	uint16_t *vf = (uint16_t *)(void *)(ws + l->vf), *val = (uint16_t *)(void *)(ws + l->val);
	int32_t *pos = (int32_t *)(void *)(ws + l->pos), *sp = (int32_t *)(void *)(ws + l->sp), last = -1;
	const uint8_t *p;

	if (orientation == FRINGE_VERTICAL) {
		p = img->data + (size_t)line * img->stride;
		step = bpp;
	} else {
		p = img->data + (size_t)line * bpp;
		step = img->stride;
	}
	for (j = 0; j < len; j++, p += step) {
		mx = p[0];
		if (bpp == 3)
			mx = FRINGE__MAX(FRINGE__MAX(p[0], p[1]), p[2]);
		v[j] = (uint8_t)mx;
	}
	for (j = 0; j < r; j++) {
		v_pad[j] = v[0];
		v[len + j] = v[len - 1];
	}
	fringe__filter_q8(v_pad, len, kernel, taps, (uint32_t *)(void *)(ws + l->acc), vf);
	ne = fringe__extrema(vf, len, DEFAULT_PROMINENCE << 8, 0, pos, val, is_max);
	for (m = 0; m < ne; m++) {
		if (is_max[m])
			continue;
		if (last >= 0)
			sp[nm++] = pos[m] - last;
		last = pos[m];
	}
	if (nm < 4)
		return -1;
	return select_kth(sp, nm, (nm - 1) / 2);
}

FRINGE_API int fringe_estimate_period(const struct fringe_image *img, uint32_t orientation, void *work,
				      size_t work_size, uint32_t *period_q16)
{
	struct period_layout l;
	uint16_t kernel[FRINGE_MAX_TAPS];
	uint32_t len, lines, taps, line, total = 0, rank, acc, b, bin = 0, sub, bpp;
	uint32_t *hist;
	int32_t e;

	if (!img || !img->data || !work || !period_q16 || img->width == 0 || img->height == 0 ||
	    img->width > FRINGE_MAX_SIDE || img->height > FRINGE_MAX_SIDE || orientation > FRINGE_HORIZONTAL ||
	    ((uintptr_t)work & 7u))
		return FRINGE_ERR_INVAL;
	bpp = bpp_of(img->format);
	if (bpp == 0)
		return FRINGE_ERR_FORMAT;
	if (img->stride < img->width * bpp)
		return FRINGE_ERR_INVAL;
	len = orientation == FRINGE_VERTICAL ? img->width : img->height;
	lines = orientation == FRINGE_VERTICAL ? img->height : img->width;
	period_layout_of(len, &l);
	if (work_size < l.total)
		return FRINGE_ERR_NOMEM;
	taps = fringe__gauss_kernel(1u << 16, kernel);
	hist = (uint32_t *)(void *)((uint8_t *)work + l.hist);
	/* pass 1: histogram of whole pixels */
	memset(hist, 0, 4u * (len + 1u));
	for (line = 0; line < lines; line++) {
		e = line_period(img, orientation, line, len, kernel, taps, (uint8_t *)work, &l);
		if (e < 0)
			continue;
		hist[FRINGE__MIN((uint32_t)e >> 8, len)]++;
		total++;
	}
	if (total == 0)
		return FRINGE_ERR_NOFRINGE;
	rank = (total - 1) / 2;
	for (acc = 0, b = 0; b <= len; b++) {
		if (acc + hist[b] > rank) {
			bin = b;
			break;
		}
		acc += hist[b];
	}
	rank -= acc;
	/* pass 2: the 1/256 px histogram inside that bin */
	memset(hist, 0, 4u * 256u);
	for (line = 0; line < lines; line++) {
		e = line_period(img, orientation, line, len, kernel, taps, (uint8_t *)work, &l);
		if (e < 0 || FRINGE__MIN((uint32_t)e >> 8, len) != bin)
			continue;
		hist[(uint32_t)e & 255u]++;
	}
	for (acc = 0, sub = 0; sub < 256; sub++) {
		if (acc + hist[sub] > rank)
			break;
		acc += hist[sub];
	}
	*period_q16 = ((bin << 8) | (sub & 255u)) << 8;
	return 0;
}
