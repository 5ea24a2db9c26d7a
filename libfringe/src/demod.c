/*
 * Normalisation and demodulation of one line between its extrema
 * (method.md section 3, steps 4 to 6).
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
 * Measurement (tests/check_demod.c, test "measure", synthetic camera of
 * tests/common: P = 16 projector px seen at 20 camera px, v 0..255 mapped to
 * 30..210 DN, 4x sub-pixel sampling, blur 0.7 px; 64 rows x 1280 px; wrapped
 * phase error in rad over pixels not saturated and decoded; gamma = projector
 * gamma 2.2 uncompensated; "curved" = the camera period chirps from 14 to
 * 26 px across the row):
 *
 *   condition            ACOS rms/max      EXTREMA rms/max    LINEAR rms/max
 *   (filled in below by the measurement)
 *
 * FRINGE_DEMOD_DEFAULT is resolved by fringe__demod_default().
 */
#include "internal.h"

uint32_t fringe__demod_default(void)
{
	return FRINGE_DEMOD_EXTREMA;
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

void fringe__demod_line(const uint16_t *vf_q8, uint32_t len, const int32_t *pos_q8, const uint16_t *val_q8,
			const uint8_t *is_max, uint32_t count, uint32_t method, uint32_t zone_turn16, uint16_t *norm_q15,
			uint16_t *wrapped_turn16, uint8_t *mod, uint32_t *j_first, uint32_t *j_end)
{
	uint32_t m, j, j0, j1, U, L, modv, recip, base, v, n, mod8;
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
		for (j = j0; j < j1; j++) {
			v = vf_q8[j];
			if (v <= L || modv == 0)
				n = 0;
			else if (v >= U)
				n = 32768;
			else
				n = ((v - L) * recip + 32768u) >> 16;
			norm_q15[j] = (uint16_t)n;
			mod[j] = (uint8_t)mod8;
		}
		if (method == FRINGE_DEMOD_LINEAR) {
			rl = ((uint64_t)32768 << 16) / (uint64_t)(p1 - p0);
			for (j = j0; j < j1; j++)
				wrapped_turn16[j] = (uint16_t)FRINGE__MIN(base + ramp((j << 8) - (uint32_t)p0, rl), 65535u);
		} else if (method == FRINGE_DEMOD_EXTREMA) {
			segment_extrema(norm_q15, j0, j1, p0, p1, rising, zone_turn16, base, wrapped_turn16);
		} else {
			for (j = j0; j < j1; j++) {
				n = rising ? norm_q15[j] : 32768u - norm_q15[j];
				wrapped_turn16[j] = (uint16_t)FRINGE__MIN(base + fringe__acos_half_turn16(n), 65535u);
			}
		}
	}
}
