/*
 * SSE4.1 row kernels (x86-64 CPUs without AVX2). Each function carries
 * target("sse4.1"), so this file builds with the baseline x86-64 flags and
 * its code runs only where fringe_decoder_init() found SSE4.1. Bit-exact
 * with the C kernels, which also take the tails, the cases a kernel leaves
 * to them, and the stages without a version here: the gather and the
 * arccos read tables per pixel, which SSE4.1 cannot gather.
 */
#include "internal.h"

#if FRINGE__HAVE_SSE41
#include <smmintrin.h>

#define SSE41 __attribute__((target("sse4.1")))

/* Low-pass filter, 8 pixels a step: the folded taps two at a time by
 * pmaddwd on (v[j - t] + v[j + t], v[j - t - 1] + v[j + t + 1]) pairs (at
 * most 510 each, taps below 2^14), the centre tap split in two halves
 * below 2^15 on the pair (v[j], v[j]). The same integer sum as C. */
SSE41 static void filter_row_sse41(const uint8_t *v_pad, uint32_t len, const uint16_t *kernel_q15, uint32_t taps,
				   uint32_t *acc, uint16_t *out_q8)
{
	uint32_t r = (taps - 1) / 2, j = 0, t, kc = kernel_q15[r];
	const uint8_t *c = v_pad + r;
	const __m128i kc2 = _mm_set1_epi32((int)((kc / 2u) | ((kc - kc / 2u) << 16))), round = _mm_set1_epi32(64);

	if (taps == 1) {
		fringe__filter_q8(v_pad, len, kernel_q15, taps, acc, out_q8);
		return;
	}
	for (; j + 8 <= len; j += 8) {
		__m128i x = _mm_cvtepu8_epi16(_mm_loadl_epi64((const __m128i *)(const void *)(c + j)));
		__m128i a0 = _mm_add_epi32(_mm_madd_epi16(_mm_unpacklo_epi16(x, x), kc2), round);
		__m128i a1 = _mm_add_epi32(_mm_madd_epi16(_mm_unpackhi_epi16(x, x), kc2), round);

		for (t = 1; t <= r; t += 2) {
			const uint8_t *lo = c + j - t, *hi = c + j + t;
			__m128i s0 = _mm_add_epi16(_mm_cvtepu8_epi16(_mm_loadl_epi64((const __m128i *)(const void *)lo)),
						   _mm_cvtepu8_epi16(_mm_loadl_epi64((const __m128i *)(const void *)hi)));
			__m128i s1 = _mm_setzero_si128(), k;
			uint32_t k1 = 0;

			if (t + 1 <= r) {
				s1 = _mm_add_epi16(_mm_cvtepu8_epi16(_mm_loadl_epi64((const __m128i *)(const void *)(lo - 1))),
						   _mm_cvtepu8_epi16(_mm_loadl_epi64((const __m128i *)(const void *)(hi + 1))));
				k1 = kernel_q15[r + t + 1];
			}
			k = _mm_set1_epi32((int)(kernel_q15[r + t] | (k1 << 16)));
			a0 = _mm_add_epi32(a0, _mm_madd_epi16(_mm_unpacklo_epi16(s0, s1), k));
			a1 = _mm_add_epi32(a1, _mm_madd_epi16(_mm_unpackhi_epi16(s0, s1), k));
		}
		x = _mm_packus_epi32(_mm_srli_epi32(a0, 7), _mm_srli_epi32(a1, 7));
		_mm_storeu_si128((__m128i *)(void *)(out_q8 + j), x);
	}
	if (j < len)
		fringe__filter_q8(v_pad + j, len - j, kernel_q15, taps, acc, out_q8 + j);
}

/* 2-D order check votes (the walks of internal.h), 8 positions a step:
 * each neighbour's near and valid masks (-1 / 0 per 32-bit lane) are
 * subtracted from u32 counts, which pack to bytes at the end; near lanes
 * take the neighbour as their reference. Left to C: strided lines. */
SSE41 static void order_votes_sse41(const uint32_t *own, const uint32_t *const *nb, uint32_t nnb, uint32_t nfirst,
				    size_t step, uint32_t j0, uint32_t j1, uint8_t *agree, uint8_t *disagree)
{
	const __m128i half = _mm_set1_epi32(FRINGE__ORDER_STEP_Q16 - 1u);
	const __m128i win = _mm_set1_epi32(2u * FRINGE__ORDER_STEP_Q16 - 2u), ones = _mm_set1_epi32(-1);
	uint32_t j = j0, i;

	if (step != 1) {
		fringe__order_votes_c(own, nb, nnb, nfirst, step, j0, j1, agree, disagree);
		return;
	}
	for (; j + 8 <= j1; j += 8) {
		__m128i p0 = _mm_loadu_si128((const __m128i *)(const void *)(own + j));
		__m128i p1 = _mm_loadu_si128((const __m128i *)(const void *)(own + j + 4));
		__m128i r0 = p0, r1 = p1, a0 = _mm_setzero_si128(), a1 = a0, d0 = a0, d1 = a0, a, d;

		for (i = 0; i < nnb; i++) {
			__m128i q0 = _mm_loadu_si128((const __m128i *)(const void *)(nb[i] + j));
			__m128i q1 = _mm_loadu_si128((const __m128i *)(const void *)(nb[i] + j + 4));
			__m128i t0, t1, n0, n1;

			if (i == nfirst) { /* the second walk starts at the pixel */
				r0 = p0;
				r1 = p1;
			}
			/* near: q - ref + STEP - 1 < 2 STEP - 1 (unsigned), as min(t, 2 STEP - 2) == t */
			t0 = _mm_add_epi32(_mm_sub_epi32(q0, r0), half);
			t1 = _mm_add_epi32(_mm_sub_epi32(q1, r1), half);
			n0 = _mm_cmpeq_epi32(_mm_min_epu32(t0, win), t0);
			n1 = _mm_cmpeq_epi32(_mm_min_epu32(t1, win), t1);
			a0 = _mm_sub_epi32(a0, n0);
			a1 = _mm_sub_epi32(a1, n1);
			/* neither near nor invalid */
			d0 = _mm_sub_epi32(d0, _mm_andnot_si128(_mm_or_si128(n0, _mm_cmpeq_epi32(q0, ones)), ones));
			d1 = _mm_sub_epi32(d1, _mm_andnot_si128(_mm_or_si128(n1, _mm_cmpeq_epi32(q1, ones)), ones));
			r0 = _mm_blendv_epi8(r0, q0, n0);
			r1 = _mm_blendv_epi8(r1, q1, n1);
		}
		a = _mm_packs_epi32(a0, a1);
		d = _mm_packs_epi32(d0, d1);
		_mm_storel_epi64((__m128i *)(void *)(agree + j), _mm_packus_epi16(a, a));
		_mm_storel_epi64((__m128i *)(void *)(disagree + j), _mm_packus_epi16(d, d));
	}
	fringe__order_votes_c(own, nb, nnb, nfirst, step, j, j1, agree, disagree);
}

const struct fringe__kernels fringe__kernels_sse41 = {
	FRINGE_SIMD_SSE41,
	"sse4.1",
	fringe__gather_row_c,
	filter_row_sse41,
	fringe__demod_seg_c,
	fringe__px_row_c,
	order_votes_sse41,
};
#else
typedef int fringe__no_sse41; /* ISO C: a translation unit is not empty */
#endif
