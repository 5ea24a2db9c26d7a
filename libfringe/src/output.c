/* The last stage of a line: its pixels into the caller's output planes. */
#include "internal.h"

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

/* The output row kernel, C reference: pixels [j0, j1) of the line (all
 * demodulated) into the output planes; returns the valid count. */
int32_t fringe__px_row_c(const struct fringe__px_row *r, uint32_t j0, uint32_t j1)
{
	/* local copies: the compiler cannot know that the planes do not alias *r */
	uint32_t *o_phase = r->phase;
	uint8_t *o_flags = r->flags, *o_quality = r->quality, *o_code = r->code_out;
	uint16_t *o_norm = r->norm_out, *o_wrapped = r->wrapped_out, *o_order = r->order_out;
	const uint8_t *pflag = r->pflag, *mod = r->mod, *code = r->code, *fx = r->fx, *fc = r->fc;
	const uint16_t *norm = r->norm, *wrapped = r->wrapped, *ordp = r->ord;
	const int16_t *corr = r->corr;
	uint32_t mod_min = r->mod_min, kk = r->kk, j;
	size_t o, step = r->step;
	bool grey = r->grey;
	int32_t valid = 0;

	for (j = j0, o = j0 * step; j < j1; j++, o += step) {
		uint32_t fl = fx[j], ph = FRINGE_PHASE_INVALID, ord = ordp[j], q = mod[j], w = wrapped[j], n = norm[j];

		if (pflag[j])
			fl |= FRINGE_PX_SATURATED;
		if (q < mod_min)
			fl |= FRINGE_PX_DARK;
		/* pixel-level colour check away from the troughs (where fx has no
		 * NO_ORDER the pixel has its fringe's order) */
		if (code[j] < kk && code[j] != fc[j] && n >= 8192)
			fl |= FRINGE_PX_NO_ORDER;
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

/* Pixels [j0, j1) outside the demodulated span: EDGE (and SATURATED). */
static void write_edge(const struct fringe__px_row *r, const uint8_t *pflag, uint32_t j0, uint32_t j1)
{
	uint32_t j;
	size_t o;

	for (j = j0, o = j0 * r->step; j < j1; j++, o += r->step) {
		if (r->phase)
			r->phase[o] = FRINGE_PHASE_INVALID;
		if (r->flags)
			r->flags[o] = (uint8_t)(FRINGE_PX_EDGE | (pflag[j] ? FRINGE_PX_SATURATED : 0u));
		if (r->quality)
			r->quality[o] = 0;
		if (r->code_out)
			r->code_out[o] = r->code[j];
		if (r->norm_out)
			r->norm_out[o] = 0;
		if (r->wrapped_out)
			r->wrapped_out[o] = 0;
		if (r->order_out)
			r->order_out[o] = FRINGE_ORDER_UNKNOWN;
	}
}

static void fill_u16(uint16_t *p, uint32_t n, uint16_t v)
{
	uint32_t i;

	for (i = 0; i < n; i++)
		p[i] = v;
}

/* Pixels [j0, j1) of one fringe whose order holds on [v_lo, v_hi): px_fx,
 * px_fc and px_order (three runs each). */
static void fill_fringe(struct fringe__line *line, uint32_t j0, uint32_t j1, uint32_t v_lo, uint32_t v_hi,
			uint32_t order, uint8_t code, uint8_t edge)
{
	uint32_t lo = FRINGE__MIN(FRINGE__MAX(v_lo, j0), j1), hi = FRINGE__MIN(FRINGE__MAX(v_hi, lo), j1);

	memset(line->px_fx + j0, FRINGE_PX_NO_ORDER, lo - j0);
	memset(line->px_fx + lo, edge, hi - lo);
	memset(line->px_fx + hi, FRINGE_PX_NO_ORDER, j1 - hi);
	memset(line->px_fc + j0, code, j1 - j0);
	fill_u16(line->px_order + j0, lo - j0, FRINGE_ORDER_UNKNOWN);
	fill_u16(line->px_order + lo, hi - lo, (uint16_t)order);
	fill_u16(line->px_order + hi, j1 - hi, FRINGE_ORDER_UNKNOWN);
}

/* Writes the line's pixels into the output planes and returns its valid
 * count. Outside [jf, je) (not demodulated) a pixel is EDGE; inside but
 * before the first or after the last extremum (a partial fringe, its phase
 * extrapolated from one extremum and the period) it is LINE_END unless
 * cfg.keep_line_ends. Inside, it belongs to the first fringe whose end is beyond
 * it, if it lies in [j0, j1); it has that fringe's order when the fringe is
 * proven (only its valid half when the fringe is cut) and its own colour,
 * where classified away from the troughs, agrees with the fringe's. The
 * fringes are spread into per-pixel planes first (px_fx, px_fc, px_order),
 * so that the row kernel sees only pixels. */
int32_t fringe__write(const struct fringe_decoder *dec, struct fringe__line *line)
{
	const struct fringe_decode_config *c = &dec->cfg;
	const struct fringe_decode_out *out = line->out;
	const struct fringe__fringe *fr = line->fr;
	uint32_t jf = line->jf, je = line->je, nf = line->nf, j, fi = 0;
	struct fringe__px_row r;
	size_t o;

	if (c->orientation == FRINGE_VERTICAL) {
		o = (size_t)line->index * c->width;
		r.step = 1;
	} else {
		o = line->index;
		r.step = c->width;
	}
	r.pflag = line->pflag;
	r.mod = line->mod;
	r.code = line->code;
	r.fx = line->px_fx;
	r.fc = line->px_fc;
	r.norm = line->norm_q15;
	r.wrapped = line->wrapped_turn16;
	r.ord = line->px_order;
	r.mod_min = c->modulation_min;
	r.kk = c->classify.k;
	r.grey = c->mode == FRINGE_MODE_GREY;
	r.corr = c->phase_corr_turn16;
	r.phase = out->phase_q16 ? out->phase_q16 + o : NULL;
	r.flags = out->flags ? out->flags + o : NULL;
	r.quality = out->quality ? out->quality + o : NULL;
	r.code_out = out->code ? out->code + o : NULL;
	r.norm_out = out->norm_q15 ? out->norm_q15 + o : NULL;
	r.wrapped_out = out->wrapped_turn16 ? out->wrapped_turn16 + o : NULL;
	r.order_out = out->order ? out->order + o : NULL;
	if (r.grey) {
		fill_fringe(line, jf, je, 0, 0xFFFFFFFFu, FRINGE_ORDER_UNKNOWN, FRINGE_CODE_UNKNOWN, 0);
	} else {
		for (j = jf; j < je;) {
			const struct fringe__fringe *f;
			uint32_t end, v_lo = 0, v_hi = 0;

			if (nf == 0) {
				fill_fringe(line, j, je, 0, 0, FRINGE_ORDER_UNKNOWN, 0, 0);
				break;
			}
			while (fi + 1 < nf && j >= fr[fi].j1)
				fi++;
			f = &fr[fi];
			/* the next fringe takes over at this one's end; the last keeps the rest */
			end = fi + 1 < nf ? FRINGE__MIN(f->j1, je) : je;
			/* the pixels with the fringe's order: [v_lo, v_hi) */
			if (f->proven) {
				v_lo = f->only == 2 ? f->jm : f->j0;
				v_hi = f->only == 1 ? f->jm : f->j1;
			}
			fill_fringe(line, j, end, v_lo, v_hi, (uint32_t)f->order, f->code,
				    f->edge ? (uint8_t)FRINGE_PX_EDGE : 0u);
			j = end;
		}
	}
	if (!c->keep_line_ends && je > jf) {
		/* the interior: pixels j with ext_pos[0] <= 256 j < ext_pos[ne - 1];
		 * one extremum or none: nothing is between two */
		uint32_t jlo = je, jhi = je;

		if (line->ne >= 2) {
			int32_t p0 = line->ext_pos_q8[0], p1 = line->ext_pos_q8[line->ne - 1];

			jlo = p0 > 0 ? (uint32_t)((p0 + 255) >> 8) : 0u;
			jhi = p1 > 0 ? (uint32_t)((p1 + 255) >> 8) : 0u;
		}
		for (j = jf; j < je; j++)
			if (j < jlo || j >= jhi)
				line->px_fx[j] |= FRINGE_PX_LINE_END;
	}
	write_edge(&r, line->pflag, 0, FRINGE__MIN(jf, je));
	write_edge(&r, line->pflag, FRINGE__MAX(jf, je), line->len);
	if (je <= jf)
		return 0;
	return line->k->px_row(&r, jf, je);
}
