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

/* Writes line's pixels into the output planes and returns its valid count.
 * Outside [jf, je) (not demodulated) a pixel is EDGE; inside but before the
 * first or after the last extremum (a partial fringe, its phase extrapolated
 * from one extremum and the period) it is LINE_END unless cfg.keep_line_ends. Inside, it belongs to the first fringe whose end is beyond it, if it
 * lies in [j0, j1); it has that fringe's order when the fringe is proven
 * (only its valid half when the fringe is cut) and its own colour, where
 * classified away from the troughs, agrees with the fringe's. */
int32_t fringe__write(const struct fringe_decoder *dec, const struct fringe__line *line)
{
	const struct fringe_decode_config *c = &dec->cfg;
	const struct fringe_decode_out *out = line->out;
	const struct fringe__fringe *fr = line->fr;
	const uint8_t *code = line->code, *pflag = line->pflag, *mod = line->mod;
	const uint16_t *wrapped = line->wrapped_turn16, *norm = line->norm_q15;
	uint32_t jf = line->jf, je = line->je, nf = line->nf;
	/* local copies: the compiler cannot know that the planes do not alias *out */
	uint32_t *o_phase = out->phase_q16;
	uint8_t *o_flags = out->flags, *o_quality = out->quality, *o_code = out->code;
	uint16_t *o_norm = out->norm_q15, *o_wrapped = out->wrapped_turn16, *o_order = out->order;
	const int16_t *corr = c->phase_corr_turn16;
	uint32_t len = line->len, kk = c->classify.k, mod_min = c->modulation_min, j, fi = 0;
	uint32_t f_end = 0, v_lo = 0, v_hi = 0, f_order = FRINGE_ORDER_UNKNOWN, f_code = 0, f_edge = 0;
	bool grey = c->mode == FRINGE_MODE_GREY;
	size_t o, istep;
	int32_t valid = 0;
	/* the interior: pixels j with ext_pos[0] <= 256 j < ext_pos[ne - 1] */
	uint32_t jlo = 0, jhi = len;

	if (!c->keep_line_ends && line->ne >= 2) {
		int32_t p0 = line->ext_pos_q8[0], p1 = line->ext_pos_q8[line->ne - 1];

		jlo = p0 > 0 ? (uint32_t)((p0 + 255) >> 8) : 0u;
		jhi = p1 > 0 ? (uint32_t)((p1 + 255) >> 8) : 0u;
	} else if (!c->keep_line_ends) {
		jlo = len; /* one extremum or none: nothing is between two */
	}

	if (c->orientation == FRINGE_VERTICAL) {
		o = (size_t)line->index * c->width;
		istep = 1;
	} else {
		o = line->index;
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
			if (j < jlo || j >= jhi)
				fl |= FRINGE_PX_LINE_END;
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

