/* Low-pass filter along a line: a Gaussian built at init from the table. */
#include "internal.h"

/*
 * Tap t (t = 0..r) is exp(-(t / sigma)^2 / 2), read from fringe__gauss_q15
 * at index t / sigma * 64 (16.16, linear interpolation), r = ceil(3 sigma)
 * clamped to FRINGE_MAX_TAPS / 2. The taps are then scaled to sum to 32768
 * (rounded) and the centre tap takes the rounding residue, so a constant
 * line passes unchanged.
 */
uint32_t fringe__gauss_kernel(uint32_t sigma_px_q16, uint16_t *kernel_q15)
{
	uint32_t raw[FRINGE_MAX_TAPS / 2 + 1];
	uint32_t r, t, taps, total, sum_side = 0;
	uint64_t pos;

	if (sigma_px_q16 < (1u << 14)) { /* sigma < 0.25 px: no filtering */
		kernel_q15[0] = 32768;
		return 1;
	}
	r = (uint32_t)((3ull * sigma_px_q16 + 65535u) >> 16);
	if (r > FRINGE_MAX_TAPS / 2)
		r = FRINGE_MAX_TAPS / 2;
	taps = 2 * r + 1;
	total = 0;
	for (t = 0; t <= r; t++) {
		uint32_t idx, fr;

		pos = ((uint64_t)t << 38) / sigma_px_q16; /* t / sigma * 64, 16.16 */
		idx = (uint32_t)(pos >> 16);
		fr = (uint32_t)(pos & 0xFFFF);
		if (idx >= FRINGE__GAUSS_N - 1) {
			raw[t] = 0;
		} else {
			int32_t a = fringe__gauss_q15[idx], b = fringe__gauss_q15[idx + 1];

			raw[t] = (uint32_t)(a + (int32_t)(((int64_t)(b - a) * fr + 32768) >> 16));
		}
		total += t ? 2 * raw[t] : raw[t];
	}
	for (t = 1; t <= r; t++) {
		uint32_t w = (uint32_t)(((uint64_t)raw[t] * 32768u + total / 2) / total);

		kernel_q15[r + t] = kernel_q15[r - t] = (uint16_t)w;
		sum_side += w;
	}
	kernel_q15[r] = (uint16_t)(32768u - 2 * sum_side);
	return taps;
}

/* Q15 taps times DN give DN * 2^15; rounding >> 7 leaves DN * 2^8 (q8),
 * at most 255 * 32768 >> 7 = 65280. Symmetric taps are folded; the loops
 * run tap by tap over the whole line (acc, len uint32) so they vectorise. */
void fringe__filter_q8(const uint8_t *v_pad, uint32_t len, const uint16_t *kernel_q15, uint32_t taps,
		       uint32_t *acc, uint16_t *out_q8)
{
	uint32_t r = (taps - 1) / 2, j, t;
	const uint8_t *c = v_pad + r;

	if (taps == 1) {
		for (j = 0; j < len; j++)
			out_q8[j] = (uint16_t)(v_pad[j] << 8);
		return;
	}
	for (j = 0; j < len; j++)
		acc[j] = kernel_q15[r] * (uint32_t)c[j] + 64u;
	for (t = 1; t <= r; t++) {
		const uint8_t *lo = c - t, *hi = c + t;
		uint32_t k = kernel_q15[r + t];

		for (j = 0; j < len; j++)
			acc[j] += k * (uint32_t)(lo[j] + hi[j]);
	}
	for (j = 0; j < len; j++)
		out_q8[j] = (uint16_t)(acc[j] >> 7);
}

void fringe__lowpass(const struct fringe_decoder *dec, struct fringe__line *line)
{
	fringe__filter_q8(line->v_pad, line->len, dec->kernel_q15, dec->taps, line->acc, line->vf_q8);
}
