/*
 * Normalisation and demodulation of one line between its extrema
 * (docs/method.md §3.4 to §3.6).
 *
 * Between consecutive extrema at p0 < p1 (px * 256) with filtered values
 * U (the maximum) and L (the minimum), each pixel gets
 *     N = (V - L) / (U - L), clamped to [0, 1], Q15,
 * and the progress q = N on a rising half (minimum -> maximum), 1 - N on a
 * falling one. Its wrapped phase is base + half, base 0 (rising) or half a
 * turn (falling), with half in [0, 1/2 turn] from one of:
 *   FRINGE_DEMOD_ACOS     half = acos(1 - 2q)                  (the thesis)
 *   FRINGE_DEMOD_LINEAR   half = (x - p0) / (p1 - p0) / 2      (position only)
 *   FRINGE_DEMOD_EXTREMA  acos(1 - 2q) where q lies in [qz, 1 - qz], qz =
 *                         (1 - cos z) / 2, z = FRINGE__EXT_ZONE_TURN16; near
 *                         each extremum the phase runs linearly in position
 *                         from the extremum's known phase (0 or 1/2 turn at
 *                         its sub-pixel position) to z at the point where q
 *                         crosses qz (interpolated between samples), where
 *                         arccos would multiply the noise by 1 / sin(phase).
 *
 * Measurement (tests/check_demod.c, test_measure_methods with
 * FRINGE_MEASURE=1: synthetic camera of tests/common, pattern 1024 px wide,
 * P = 16 projector px seen at 20 camera px, projector 0..255 -> 30..210 DN,
 * blur 0.7 px; 64 rows x 1280 px; error of the absolute phase of every
 * valid pixel in rad, rms / max; "gamma" = projector gamma 2.2 left
 * uncompensated; "curved" = camera period chirping from 17 to 24 px;
 * "wavy" = surface whose local scale swings +-26 % every 60 px):
 *
 *   scene   gamma sigma   ACOS            EXTREMA         LINEAR
 *   plane   1.0   0 DN    0.0026 / 0.051  0.0041 / 0.070  0.0040 / 0.077
 *   plane   1.0   2 DN    0.0098 / 0.064  0.0100 / 0.083  0.0089 / 0.089
 *   plane   2.2   0 DN    0.1575 / 0.231  0.1490 / 0.231  0.0028 / 0.046
 *   plane   2.2   2 DN    0.1625 / 0.266  0.1533 / 0.266  0.0104 / 0.064
 *   curved  1.0   2 DN    0.0104 / 0.117  0.0107 / 0.147  0.0100 / 0.160
 *   wavy    1.0   0 DN    0.0573 / 0.180  0.0603 / 0.184  0.0942 / 0.186
 *   wavy    1.0   2 DN    0.0579 / 0.181  0.0608 / 0.185  0.0947 / 0.198
 *   wavy    2.2   2 DN    0.1852 / 0.396  0.1756 / 0.387  0.1040 / 0.231
 *
 * RMS against N (plane, sigma 2 DN) is flat for every method, e.g. ACOS
 * 0.0099 0.0098 0.0097 0.0101 0.0104 rad for N in [0, .05) [.05, .25)
 * [.25, .75) [.75, .95) [.95, 1]: after the low-pass filter the arccos's
 * 1 / sin(phase) noise gain near the extrema does not show. What did show
 * near the extrema was the extremum value: with the parabola's vertex (and
 * plateau values for two equal samples) plain arccos measured 0.0093 /
 * 0.158 rad on the ideal plane; fitting the extremum by a sinusoid of the
 * known period (extrema.c) brought it to 0.0026 / 0.051, for every method.
 *
 * FRINGE_DEMOD_THESIS (arccos with the sampled extremum values, as the thesis
 * does) measured, after the segment-wise decoder landed (64 rows, rms/max):
 * plane sigma 0: 0.0030/0.051 against ACOS 0.0028/0.051; sigma 1: 0.0056
 * against 0.0055; sigma 2 and 5, curved and wavy: equal to 4 digits. So the
 * fitted extremum values never hurt and help only on clean frames; the
 * error near the extrema is not where this camera model's phase error is
 * (docs/method.md §3.6 says the same).
 *
 * Choice: FRINGE_DEMOD_DEFAULT = FRINGE_DEMOD_ACOS. It is the best or within
 * 10 % of the best without gamma on every scene at sigma 0 and 2 DN, and the
 * best by 40 % on the wavy surface, where LINEAR's assumption (phase linear
 * between extrema) breaks. LINEAR wins by far with uncompensated gamma on
 * planes (the extrema do not move); with gamma, compensate it (docs/method.md
 * §7, or the decoder's phase_corr_turn16 table, which removes a bias
 * that is a function of the wrapped phase) or select LINEAR for flat scenes.
 * EXTREMA (zone 60 degrees) never beat ACOS by more than the run-to-run
 * spread and is kept as an option.
 *
 * FRINGE_DEMOD_DEFAULT is resolved by fringe__demod_default().
 */
#include "internal.h"

uint32_t fringe__demod_default(void)
{
	return FRINGE_DEMOD_ACOS;
}

/* half-turn position ratio: ((x - p0) / (p1 - p0)) * span, for 0 <= x - p0 < p1 - p0 */
static inline uint32_t ramp(uint32_t dx, uint64_t recip_q16)
{
	return (uint32_t)(((uint64_t)dx * recip_q16) >> 16);
}

static void segment_extrema(const uint16_t *norm, uint32_t j0, uint32_t j1, int32_t p0, int32_t p1, bool rising,
			    uint32_t zone, uint32_t base, uint16_t *wrapped)
{
	uint32_t qz = fringe__rcos_q15_of_turn16(zone), qh = 32768u - qz, j, q, qp, half;
	int64_t xa = -1, xb = -1, xp, xn;
	int32_t ja = -1, jb = -1;
	uint64_t ra, rb, rl;

	for (j = j0; j < j1; j++) {
		q = rising ? norm[j] : 32768u - norm[j];
		if (q >= qz) {
			ja = (int32_t)j;
			break;
		}
	}
	for (j = j1; j-- > j0;) {
		q = rising ? norm[j] : 32768u - norm[j];
		if (q <= qh) {
			jb = (int32_t)j;
			break;
		}
	}
	if (ja >= 0 && jb >= 0) {
		/* crossing of qz: between the previous sample (or the extremum) and ja */
		q = rising ? norm[ja] : 32768u - norm[ja];
		if ((uint32_t)ja > j0) {
			xp = (int64_t)(ja - 1) << 8;
			qp = rising ? norm[ja - 1] : 32768u - norm[ja - 1];
		} else {
			xp = p0;
			qp = 0;
		}
		xa = xp + ((int64_t)(qz - qp) * (((int64_t)ja << 8) - xp)) / (int64_t)(q - qp);
		/* crossing of 1 - qz: between jb and the next sample (or the extremum) */
		q = rising ? norm[jb] : 32768u - norm[jb];
		if ((uint32_t)jb + 1 < j1) {
			xn = (int64_t)(jb + 1) << 8;
			qp = rising ? norm[jb + 1] : 32768u - norm[jb + 1];
		} else {
			xn = p1;
			qp = 32768;
		}
		xb = ((int64_t)jb << 8) + ((int64_t)(qh - q) * (xn - ((int64_t)jb << 8))) / (int64_t)(qp - q);
	}
	if (xa < 0 || xb < 0 || xb <= xa || xa <= p0 || xb >= p1) {
		/* no clean crossings (a short or flat half): position only */
		rl = ((uint64_t)32768 << 16) / (uint64_t)(p1 - p0);
		for (j = j0; j < j1; j++)
			wrapped[j] = (uint16_t)FRINGE__MIN(base + ramp((j << 8) - (uint32_t)p0, rl), 65535u);
		return;
	}
	ra = ((uint64_t)zone << 16) / (uint64_t)(xa - p0);
	rb = ((uint64_t)zone << 16) / (uint64_t)(p1 - xb);
	for (j = j0; j < j1; j++) {
		int64_t x = (int64_t)j << 8;

		if (x < xa)
			half = ramp((uint32_t)(x - p0), ra);
		else if (x > xb)
			half = 32768u - zone + ramp((uint32_t)(x - xb), rb);
		else
			half = fringe__acos_half_turn16(rising ? norm[j] : 32768u - norm[j]);
		wrapped[j] = (uint16_t)FRINGE__MIN(base + half, 65535u);
	}
}

/*
 * The pixels between a line's end and its first (last) extremum: the mirror
 * of the neighbouring half period, normalised by that half's extrema (the
 * missing extremum is the opposite one of that half). Up to one half width
 * from the extremum: [j0, j1) with j1 = ceil(pos) (leading) or from
 * ceil(pos) to j1 (trailing). rising: the intensity rises towards the
 * extremum's right. Plain arccos, or position for LINEAR.
 */
#ifndef END_BY_POSITION
#define END_BY_POSITION 1
#endif
#define END_N_MAX 24576 /* 0.75 in Q15 (measured: 0.9 doubled the max error of the grey-mode test) */

/* N of filtered value v between L and U, Q15, clamped; recip = 2^31 / (U - L)
 * ((V - L) < U - L keeps the product below 2^31) */
static inline uint32_t norm_of(uint32_t v, uint32_t U, uint32_t L, uint32_t modv, uint32_t recip)
{
	if (v <= L || modv == 0)
		return 0;
	if (v >= U)
		return 32768;
	return ((v - L) * recip + 32768u) >> 16;
}

struct end_span {
	uint32_t j0, j1; /* the pixels that may be filled; narrowed to those filled */
	int32_t p, hw;   /* the end extremum's position and the neighbouring half's width, px * 256 */
	uint32_t U, L;   /* that half's maximum and minimum, q8 */
	bool leading;    /* the line's start (pixels before the first extremum) */
	bool rising;     /* the intensity rises towards the extremum's right */
};

/* Fills the pixels of one end, from the extremum outwards while the
 * progress away from the extremum (N, or 1 - N) grows and stays below
 * END_N_MAX: beyond, the missing extremum is near, where a borrowed U or L
 * decides the phase. Leading ends fill [e->j0, j1) with e->j0 raised,
 * trailing ends [j0, e->j1) with e->j1 lowered. */
static void end_half(struct fringe__line *line, uint32_t method, struct end_span *e)
{
	const uint16_t *vf_q8 = line->vf_q8;
	uint16_t *norm_q15 = line->norm_q15, *wrapped_turn16 = line->wrapped_turn16;
	uint8_t *mod = line->mod;
	uint32_t U = e->U, L = e->L, j, n, modv = U > L ? U - L : 0, mod8 = FRINGE__MIN((modv + 128u) >> 8, 255u);
	uint32_t recip = modv ? (1u << 31) / modv : 0, base = e->rising ? 0 : 32768u, half, j0 = e->j0, j1 = e->j1;
	uint32_t away, last = 0, i;
	int32_t p = e->p;
	uint64_t rl = ((uint64_t)32768 << 16) / (uint64_t)e->hw;
	bool leading = e->leading, rising = e->rising;
	/* the extremum the pixels run away from: a maximum when the intensity
	 * falls away from it, i.e. rising towards it on the leading side */
	bool from_max = leading ? rising : !rising;

	for (i = 0; i < j1 - j0; i++) {
		j = leading ? j1 - 1 - i : j0 + i;
		n = norm_of(vf_q8[j], U, L, modv, recip);
		away = from_max ? 32768u - n : n;
		if (away > END_N_MAX || away + 655u < last) /* 655: 2 % of noise allowed */
			break;
		last = FRINGE__MAX(last, away);
	}
	if (leading)
		j0 = e->j0 = j1 - i;
	else
		j1 = e->j1 = j0 + i;
	for (j = j0; j < j1; j++) {
		int32_t dx = (int32_t)(j << 8) - p; /* signed distance from the extremum, px * 256 */

		n = norm_of(vf_q8[j], U, L, modv, recip);
		norm_q15[j] = (uint16_t)n;
		mod[j] = (uint8_t)mod8;
		if (method == FRINGE_DEMOD_LINEAR || END_BY_POSITION) {
			/* phase runs on from the extremum's own: dx < 0 before it */
			uint32_t r = ramp((uint32_t)(dx < 0 ? -dx : dx), rl);

			r = FRINGE__MIN(r, 32768u);
			half = dx < 0 ? 32768u - r : r;
		} else {
			half = fringe__acos_half_turn16(rising ? n : 32768u - n);
		}
		wrapped_turn16[j] = (uint16_t)FRINGE__MIN(base + half, 65535u);
	}
}

/* The arccos row kernel, C reference: N, the wrapped phase and the
 * modulation of pixels [j0, j1) of one half period. */
void fringe__demod_seg_c(const struct fringe__demod_seg *s, const uint16_t *vf_q8, uint32_t j0, uint32_t j1,
			 uint16_t *norm_q15, uint16_t *wrapped_turn16, uint8_t *mod)
{
	/* local copies: the stores below could alias *s */
	uint32_t U = s->U, L = s->L, modv = s->modv, recip = s->recip, mod8 = s->mod8, j, n;
	bool rising = s->rising;
	uint32_t base = rising ? 0 : 32768u;

	for (j = j0; j < j1; j++) {
		n = norm_of(vf_q8[j], U, L, modv, recip);
		norm_q15[j] = (uint16_t)n;
		mod[j] = (uint8_t)mod8;
		wrapped_turn16[j] = (uint16_t)FRINGE__MIN(base + fringe__acos_half_turn16(rising ? n : 32768u - n), 65535u);
	}
}

void fringe__demod(const struct fringe_decoder *dec, struct fringe__line *line)
{
	const uint16_t *vf_q8 = line->vf_q8, *val_q8 = line->ext_val_q8;
	const int32_t *pos_q8 = line->ext_pos_q8;
	const uint8_t *is_max = line->ext_max;
	uint16_t *norm_q15 = line->norm_q15, *wrapped_turn16 = line->wrapped_turn16;
	uint8_t *mod = line->mod;
	uint32_t len = line->len, count = line->ne, method = dec->cfg.demod, *j_first = &line->jf, *j_end = &line->je;
	uint32_t m, j, j0, j1, U, L, modv, recip, base, mod8;
	int32_t p0, p1;
	bool rising;
	uint64_t rl;

	*j_first = *j_end = 0;
	for (m = 0; m + 1 < count; m++) {
		p0 = pos_q8[m];
		p1 = pos_q8[m + 1];
		if (p1 <= p0 || p0 < 0)
			continue;
		rising = !is_max[m];
		U = rising ? val_q8[m + 1] : val_q8[m];
		L = rising ? val_q8[m] : val_q8[m + 1];
		j0 = ((uint32_t)p0 + 255u) >> 8;
		j1 = FRINGE__MIN(((uint32_t)p1 + 255u) >> 8, len);
		if (j0 >= j1)
			continue;
		if (*j_end == 0)
			*j_first = j0;
		*j_end = j1;
		modv = U > L ? U - L : 0;
		mod8 = FRINGE__MIN((modv + 128u) >> 8, 255u);
		/* 2^31 / (U - L): (V - L) < U - L keeps the product below 2^31 */
		recip = modv ? (1u << 31) / modv : 0;
		base = rising ? 0 : 32768u;
		if (method == FRINGE_DEMOD_ACOS || method == FRINGE_DEMOD_THESIS) {
			struct fringe__demod_seg seg = {U, L, modv, recip, mod8, rising};

			line->k->demod_seg(&seg, vf_q8, j0, j1, norm_q15, wrapped_turn16, mod);
			continue;
		}
		for (j = j0; j < j1; j++) {
			norm_q15[j] = (uint16_t)norm_of(vf_q8[j], U, L, modv, recip);
			mod[j] = (uint8_t)mod8;
		}
		if (method == FRINGE_DEMOD_LINEAR) {
			rl = ((uint64_t)32768 << 16) / (uint64_t)(p1 - p0);
			for (j = j0; j < j1; j++)
				wrapped_turn16[j] = (uint16_t)FRINGE__MIN(base + ramp((j << 8) - (uint32_t)p0, rl), 65535u);
		} else if (method == FRINGE_DEMOD_EXTREMA) {
			segment_extrema(norm_q15, j0, j1, p0, p1, rising, FRINGE__EXT_ZONE_TURN16, base, wrapped_turn16);
		}
	}
	if (*j_end <= *j_first || count < 2)
		return;
	/* the line's ends, as far as one half width from the end extremum */
	{
		int32_t hw = pos_q8[1] - pos_q8[0], p = pos_q8[0], lim = p - hw;
		uint32_t ja = lim <= 0 ? 0u : ((uint32_t)lim + 255u) >> 8;
		bool max0 = is_max[0] != 0;

		if (hw > 0 && ja < *j_first) {
			/* before a maximum the intensity rises, before a minimum it falls */
			struct end_span e = {ja, *j_first, p, hw, max0 ? val_q8[0] : val_q8[1],
					     max0 ? val_q8[1] : val_q8[0], true, max0};

			end_half(line, method, &e);
			*j_first = e.j0;
		}
	}
	{
		int32_t hw = pos_q8[count - 1] - pos_q8[count - 2], p = pos_q8[count - 1];
		int64_t lim = (int64_t)p + hw;
		uint32_t jb = (uint32_t)FRINGE__MIN((lim + 255) >> 8, (int64_t)len);
		bool maxl = is_max[count - 1] != 0;

		if (hw > 0 && jb > *j_end) {
			/* after a maximum the intensity falls, after a minimum it rises */
			struct end_span e = {*j_end, jb, p, hw, maxl ? val_q8[count - 1] : val_q8[count - 2],
					     maxl ? val_q8[count - 2] : val_q8[count - 1], false, !maxl};

			end_half(line, method, &e);
			*j_end = e.j1;
		}
	}
}
