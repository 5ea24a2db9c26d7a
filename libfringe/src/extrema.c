/* Extrema of the filtered V with hysteresis and sub-pixel location. */
#include "internal.h"

/*
 * Stores one extremum whose samples span [i, l] (a plateau when l > i).
 * A single sample gets the vertex of the parabola through its neighbours
 * a, b, c: offset t = (a - c) / (2 (a - 2b + c)) in [-1/2, 1/2] px,
 * value b - (a - c) t / 4. In q8: off_q8 = 128 (a - c) / den and
 * value = b - (a - c) off_q8 / 1024.
 */
static uint32_t emit(const uint16_t *vf, uint32_t len, uint32_t i, uint32_t l, uint8_t max, int32_t *pos,
		     uint16_t *val, uint8_t *is_max, uint32_t cnt)
{
	int32_t a, b, c, den, off = 0, v;

	if (i == 0 || l >= len - 1)
		return cnt; /* touches the line's end: not a true extremum */
	b = vf[i];
	v = b;
	if (i == l) {
		a = vf[i - 1];
		c = vf[i + 1];
		den = a - 2 * b + c;
		if (den != 0) {
			off = (a - c) * 128 / den;
			off = off > 128 ? 128 : off < -128 ? -128 : off;
			v = b - (a - c) * off / 1024;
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

uint32_t fringe__extrema(const uint16_t *vf_q8, uint32_t len, uint32_t prom_q8, int32_t *pos_q8,
			 uint16_t *val_q8, uint8_t *is_max)
{
	uint32_t j, cnt = 0, hi, lo, hi_i = 0, hi_l = 0, lo_i = 0, lo_l = 0, v;
	int dir = 0; /* +1 looking for a maximum, -1 for a minimum, 0 not yet known */

	if (len < 3)
		return 0;
	if (prom_q8 == 0)
		prom_q8 = 1;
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
			cnt = emit(vf_q8, len, hi_i, hi_l, 1, pos_q8, val_q8, is_max, cnt);
			dir = -1;
			lo = v;
			lo_i = lo_l = j;
		} else if (dir <= 0 && v >= lo + prom_q8) {
			cnt = emit(vf_q8, len, lo_i, lo_l, 0, pos_q8, val_q8, is_max, cnt);
			dir = 1;
			hi = v;
			hi_i = hi_l = j;
		}
	}
	return cnt;
}
