/* Extrema of the filtered V with hysteresis and sub-pixel location. */
#include "internal.h"

/*
 * Stores one extremum whose samples span [i, l] (a plateau when l > i + 1).
 * A single sample (or a pair of equal ones) gets its sub-pixel offset from the vertex of the
 * parabola through its neighbours a, b, c: t = (a - c) / (2 (a - 2b + c))
 * in [-1/2, 1/2] px; in q8, off_q8 = 128 (a - c) / den.
 * Its value: when the sinusoid's angular step per pixel w is known (co =
 * cos w, si = sin w in Q15, from the period), the three samples of
 * C + A cos(w (x - t)) give exactly
 *     b - C = (a + c - 2b) / (2 (cos w - 1)),   A sin(w t) = (c - a) / (2 sin w),
 *     extremum = C +- A = b - (b - C) +- sqrt((b - C)^2 + (A sin w t)^2)
 * (the root by its first-order expansion, A sin w t being small next to b - C),
 * which a parabola underestimates by up to ~1e-3 of the amplitude at 20 px
 * per period (enough to bend arccos near the extremum by 0.04 rad).
 * Otherwise (co == 0) the parabola's vertex b - (a - c) off_q8 / 1024.
 */
static uint32_t emit(const uint16_t *vf, uint32_t len, uint32_t i, uint32_t l, uint8_t max, int32_t *pos,
		     uint16_t *val, uint8_t *is_max, uint32_t cnt, int32_t fbc, int32_t fq)
{
	int32_t a, b, c, den, off = 0, v;
	int64_t bc, q, amp;

	if (i == 0 || l >= len - 1)
		return cnt; /* touches the line's end: not a true extremum */
	b = vf[i];
	v = b;
	if (l <= i + 1) { /* one sample, or two equal ones (the parabola then puts it half-way) */
		a = vf[i - 1];
		c = vf[i + 1];
		den = a - 2 * b + c;
		if (den != 0) {
			off = (a - c) * 128 / den;
			off = off > 128 ? 128 : off < -128 ? -128 : off;
			v = b - (a - c) * off / 1024;
			if (fbc != 0 && fq != 0) {
				/* q8 values; fbc = 2^16 / (2 (cos w - 1)), fq = 2^16 / (2 sin w) */
				bc = ((int64_t)den * fbc) / 65536;
				q = ((int64_t)(c - a) * fq) / 65536;
				/* sqrt(bc^2 + q^2) = |bc| (1 + r / 2 - r^2 / 8 ...), r = (q / bc)^2 <= tan^2(w / 2):
				 * the first term leaves under 1e-4 of the amplitude at P >= 12 px */
				amp = bc ? (bc < 0 ? -bc : bc) + (q * q) / (2 * (bc < 0 ? -bc : bc)) : 0;
				/* accept only a small correction of the parabola (a sane sinusoid) */
				if ((max && bc > 0) || (!max && bc < 0)) {
					int64_t e = b - bc + (max ? amp : -amp);

					if (e - v < 256 && v - e < 256)
						v = (int32_t)e;
				}
			}
			v = v < 0 ? 0 : v > 65535 ? 65535 : v;
		}
		pos[cnt] = (int32_t)(i << 8) + off;
	} else {
		pos[cnt] = (int32_t)((i + l) << 7);
	}
	val[cnt] = (uint16_t)v;
	is_max[cnt] = max;
	return cnt + 1;
}

uint32_t fringe__extrema(const uint16_t *vf_q8, uint32_t len, uint32_t prom_q8, uint32_t period_q16, int32_t *pos_q8,
			 uint16_t *val_q8, uint8_t *is_max)
{
	uint32_t j, cnt = 0, hi, lo, hi_i = 0, hi_l = 0, lo_i = 0, lo_l = 0, v;
	int dir = 0; /* +1 looking for a maximum, -1 for a minimum, 0 not yet known */
	int32_t co = 0, si = 0, fbc = 0, fq = 0;

	if (len < 3)
		return 0;
	if (prom_q8 == 0)
		prom_q8 = 1;
	/* cos and sin of one pixel's phase step 1 / P turn, from the raised
	 * cosine table: cos x = 1 - 2 rcos(x), sin x = cos(x - 1/4 turn); only
	 * for 4 <= P <= 48 px (beyond, 1 - cos w is too small to divide by). */
	if (period_q16 >= (4u << 16) && period_q16 <= (48u << 16)) {
		uint32_t t = (uint32_t)(((uint64_t)1 << 32) / period_q16); /* turn16 per px */

		co = 32768 - 2 * (int32_t)fringe__rcos_q15_of_turn16(t);
		si = 32768 - 2 * (int32_t)fringe__rcos_q15_of_turn16((t - 16384u) & 0xFFFFu);
		if (co > 0 && co < 32768 && si > 0) {
			fbc = (int32_t)(((int64_t)32768 << 16) / (2 * (int64_t)(co - 32768)));
			fq = (int32_t)(((int64_t)32768 << 16) / (2 * (int64_t)si));
		}
	}
	hi = lo = vf_q8[0];
	for (j = 1; j < len; j++) {
		v = vf_q8[j];
		if (dir >= 0) {
			if (v > hi) {
				hi = v;
				hi_i = hi_l = j;
			} else if (v == hi && hi_l == j - 1) {
				hi_l = j;
			}
		}
		if (dir <= 0) {
			if (v < lo) {
				lo = v;
				lo_i = lo_l = j;
			} else if (v == lo && lo_l == j - 1) {
				lo_l = j;
			}
		}
		if (dir >= 0 && v + prom_q8 <= hi) {
			cnt = emit(vf_q8, len, hi_i, hi_l, 1, pos_q8, val_q8, is_max, cnt, fbc, fq);
			dir = -1;
			lo = v;
			lo_i = lo_l = j;
		} else if (dir <= 0 && v >= lo + prom_q8) {
			cnt = emit(vf_q8, len, lo_i, lo_l, 0, pos_q8, val_q8, is_max, cnt, fbc, fq);
			dir = 1;
			hi = v;
			hi_i = hi_l = j;
		}
	}
	return cnt;
}

void fringe__find_extrema(const struct fringe_decoder *dec, struct fringe__line *line)
{
	const struct fringe_decode_config *c = &dec->cfg;

	/* the thesis's extremum values are the filtered samples' (period 0: no sinusoid fit) */
	line->ne = fringe__extrema(line->vf_q8, line->len, (uint32_t)c->prominence_u8 << 8,
				   c->demod == FRINGE_DEMOD_THESIS ? 0 : c->period_q16, line->ext_pos_q8,
				   line->ext_val_q8, line->ext_max);
}
