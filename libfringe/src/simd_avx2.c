/*
 * AVX2 row kernels (x86-64). Each function carries target("avx2"), so this
 * file builds with the baseline x86-64 flags and its code runs only where
 * fringe_decoder_init() found AVX2. Bit-exact with the C kernels, which
 * also take the tails (fewer pixels than one vector) and the cases a
 * kernel leaves to them (noted at each).
 */
#include "internal.h"

#if FRINGE__HAVE_AVX2
#include <immintrin.h>

#define AVX2 __attribute__((target("avx2")))

/* Output row, 16 pixels a step. Left to C: the phase correction table and
 * strided outputs (FRINGE_HORIZONTAL). Without a correction a pixel that
 * passes every flag is valid with phase order << 16 | wrapped (grey: the
 * wrapped phase) and its wrapped output is its own. */
AVX2 static int32_t px_row_avx2(const struct fringe__px_row *r, uint32_t j0, uint32_t j1)
{
	const __m128i sat = _mm_set1_epi8(FRINGE_PX_SATURATED), dark = _mm_set1_epi8(FRINGE_PX_DARK);
	const __m128i no_order = _mm_set1_epi8(FRINGE_PX_NO_ORDER), valid_fl = _mm_set1_epi8(FRINGE_PX_VALID);
	const __m128i mod_min = _mm_set1_epi8((char)r->mod_min), zero = _mm_setzero_si128();
	const __m128i kk1 = _mm_set1_epi8((char)(r->kk ? r->kk - 1u : 0u));
	const __m128i kk_on = _mm_set1_epi8(r->kk ? (char)0xFF : 0);
	const __m256i ord_on = _mm256_set1_epi16(r->grey ? 0 : (short)0xFFFF);
	int32_t valid = 0;
	uint32_t j = j0;

	if (r->corr || r->step != 1)
		return fringe__px_row_c(r, j0, j1);
	for (; j + 16 <= j1; j += 16) {
		__m128i pf = _mm_loadu_si128((const __m128i *)(const void *)(r->pflag + j));
		__m128i q = _mm_loadu_si128((const __m128i *)(const void *)(r->mod + j));
		__m128i code = _mm_loadu_si128((const __m128i *)(const void *)(r->code + j));
		__m128i fl = _mm_loadu_si128((const __m128i *)(const void *)(r->fx + j));
		__m128i fc = _mm_loadu_si128((const __m128i *)(const void *)(r->fc + j));
		__m256i n = _mm256_loadu_si256((const __m256i *)(const void *)(r->norm + j));
		__m256i w = _mm256_loadu_si256((const __m256i *)(const void *)(r->wrapped + j));
		__m256i ord = _mm256_loadu_si256((const __m256i *)(const void *)(r->ord + j));
		__m256i n13 = _mm256_srli_epi16(n, 13), m16, lo, hi;
		__m128i n_hi, code_lt, mis, ok;

		fl = _mm_or_si128(fl, _mm_andnot_si128(_mm_cmpeq_epi8(pf, zero), sat));
		/* q < mod_min: max(q, mod_min) != q */
		fl = _mm_or_si128(fl, _mm_andnot_si128(_mm_cmpeq_epi8(_mm_max_epu8(q, mod_min), q), dark));
		/* code < kk && code != fc && n >= 8192 */
		n_hi = _mm_packus_epi16(_mm256_castsi256_si128(n13), _mm256_extracti128_si256(n13, 1));
		code_lt = _mm_and_si128(_mm_cmpeq_epi8(_mm_min_epu8(code, kk1), code), kk_on);
		mis = _mm_andnot_si128(_mm_cmpeq_epi8(code, fc), code_lt);
		mis = _mm_andnot_si128(_mm_cmpeq_epi8(n_hi, zero), mis);
		fl = _mm_or_si128(fl, _mm_and_si128(mis, no_order));
		ok = _mm_cmpeq_epi8(fl, zero);
		valid += __builtin_popcount((unsigned)_mm_movemask_epi8(ok));
		if (r->flags)
			_mm_storeu_si128((__m128i *)(void *)(r->flags + j), _mm_blendv_epi8(fl, valid_fl, ok));
		if (r->phase) {
			/* invalid: all ones in both halves */
			m16 = _mm256_cvtepi8_epi16(ok);
			lo = _mm256_or_si256(w, _mm256_xor_si256(m16, _mm256_set1_epi8(-1)));
			hi = _mm256_or_si256(_mm256_and_si256(ord, ord_on), _mm256_xor_si256(m16, _mm256_set1_epi8(-1)));
			/* interleave (w, order) pairs into uint32 pixels; unpack works per 128-bit lane */
			m16 = _mm256_unpacklo_epi16(lo, hi); /* pixels 0-3, 8-11 */
			lo = _mm256_unpackhi_epi16(lo, hi);  /* pixels 4-7, 12-15 */
			_mm256_storeu_si256((__m256i *)(void *)(r->phase + j), _mm256_permute2x128_si256(m16, lo, 0x20));
			_mm256_storeu_si256((__m256i *)(void *)(r->phase + j + 8), _mm256_permute2x128_si256(m16, lo, 0x31));
		}
		if (r->quality)
			_mm_storeu_si128((__m128i *)(void *)(r->quality + j), q);
		if (r->code_out)
			_mm_storeu_si128((__m128i *)(void *)(r->code_out + j), code);
		if (r->norm_out)
			_mm256_storeu_si256((__m256i *)(void *)(r->norm_out + j), n);
		if (r->wrapped_out)
			_mm256_storeu_si256((__m256i *)(void *)(r->wrapped_out + j), w);
		if (r->order_out)
			_mm256_storeu_si256((__m256i *)(void *)(r->order_out + j), ord);
	}
	return valid + fringe__px_row_c(r, j, j1);
}

/* Colour gather, 16 pixels a step (48 bytes, split into R, G, B planes by
 * byte shuffles). Left to C: strided pixels (FRINGE_HORIZONTAL). The hue
 * code is the exact classifier's (fringe__classify, to which the C path's
 * bin table is equal) for every pixel; S and V gate it as in C. */
AVX2 static __m256i hue_class_half(__m128i r8, __m128i g8, __m128i b8, __m128i mx8, __m128i d8, __m256i *s)
{
	__m256i r = _mm256_cvtepu8_epi32(r8), g = _mm256_cvtepu8_epi32(g8), b = _mm256_cvtepu8_epi32(b8);
	__m256i mx = _mm256_cvtepu8_epi32(mx8), d = _mm256_cvtepu8_epi32(d8), num, t, h;
	const __m256i half = _mm256_set1_epi32(32768);

	/* S = (d * round(255 * 2^16 / max) + 2^15) >> 16 */
	t = _mm256_i32gather_epi32((const int *)(const void *)fringe__recip_sat, mx, 4);
	*s = _mm256_srli_epi32(_mm256_add_epi32(_mm256_mullo_epi32(d, t), half), 16);
	/* hue numerator of the largest channel's sector, ties to R then G (fringe__hue) */
	num = _mm256_sub_epi32(_mm256_add_epi32(_mm256_slli_epi32(d, 2), r), g);
	t = _mm256_sub_epi32(_mm256_add_epi32(_mm256_slli_epi32(d, 1), b), r);
	num = _mm256_blendv_epi8(num, t, _mm256_cmpeq_epi32(mx, g));
	num = _mm256_blendv_epi8(num, _mm256_sub_epi32(g, b), _mm256_cmpeq_epi32(mx, r));
	t = _mm256_i32gather_epi32((const int *)(const void *)fringe__recip_hue, d, 4);
	h = _mm256_srli_epi32(_mm256_add_epi32(_mm256_mullo_epi32(num, t), half), 16);
	return _mm256_andnot_si256(_mm256_cmpeq_epi32(d, _mm256_setzero_si256()), h); /* d = 0: hue 0 */
}

AVX2 static void gather_row_avx2(const struct fringe__gather_row *g, const uint8_t *p, size_t step, uint32_t n,
				 uint8_t *v, uint8_t *pflag, uint8_t *code)
{
	const struct fringe__classifier *cls = g->cls;
	/* byte shuffles: R (byte 0 of a pixel) from the three 16-byte blocks, then G, B */
	const __m128i r0 = _mm_setr_epi8(0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
	const __m128i r1 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14, -1, -1, -1, -1, -1);
	const __m128i r2 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 1, 4, 7, 10, 13);
	const __m128i g0 = _mm_setr_epi8(1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
	const __m128i g1 = _mm_setr_epi8(-1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1);
	const __m128i g2 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14);
	const __m128i b0 = _mm_setr_epi8(2, 5, 8, 11, 14, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
	const __m128i b1 = _mm_setr_epi8(-1, -1, -1, -1, -1, 1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1);
	const __m128i b2 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15);
	const __m128i sat = _mm_set1_epi8((char)g->sat_max), one = _mm_set1_epi8(1);
	const __m128i val_min = _mm_set1_epi8((char)cls->val_min), unknown = _mm_set1_epi8((char)FRINGE_CODE_UNKNOWN);
	const __m256i sat_min = _mm256_set1_epi32((int)cls->sat_min - 1), max_dist = _mm256_set1_epi16((short)cls->max_dist);
	uint32_t j = 0, i;

	if (step != 3) {
		fringe__gather_row_c(g, p, step, n, v, pflag, code);
		return;
	}
	for (; j + 16 <= n; j += 16, p += 48) {
		__m128i a = _mm_loadu_si128((const __m128i *)(const void *)p);
		__m128i b = _mm_loadu_si128((const __m128i *)(const void *)(p + 16));
		__m128i c = _mm_loadu_si128((const __m128i *)(const void *)(p + 32));
		__m128i x0 = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a, r0), _mm_shuffle_epi8(b, r1)), _mm_shuffle_epi8(c, r2));
		__m128i gg = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a, g0), _mm_shuffle_epi8(b, g1)), _mm_shuffle_epi8(c, g2));
		__m128i x2 = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a, b0), _mm_shuffle_epi8(b, b1)), _mm_shuffle_epi8(c, b2));
		__m128i rr = g->ri ? x2 : x0, bb = g->ri ? x0 : x2;
		__m128i mx = _mm_max_epu8(_mm_max_epu8(rr, gg), bb), d = _mm_sub_epi8(mx, _mm_min_epu8(_mm_min_epu8(rr, gg), bb));
		__m256i s_lo, s_hi, h_lo, h_hi, h, bd, best, pass32;
		__m128i pass, k8;

		_mm_storeu_si128((__m128i *)(void *)(v + j), mx);
		/* mx >= sat: max(mx, sat) == mx */
		_mm_storeu_si128((__m128i *)(void *)(pflag + j), _mm_and_si128(_mm_cmpeq_epi8(_mm_max_epu8(mx, sat), mx), one));
		h_lo = hue_class_half(rr, gg, bb, mx, d, &s_lo);
		h_hi = hue_class_half(_mm_srli_si128(rr, 8), _mm_srli_si128(gg, 8), _mm_srli_si128(bb, 8), _mm_srli_si128(mx, 8),
				      _mm_srli_si128(d, 8), &s_hi);
		/* 16 hues as uint16 in pixel order (packus works per 128-bit lane) */
		h = _mm256_permute4x64_epi64(_mm256_packus_epi32(h_lo, h_hi), 0xD8);
		/* nearest centre, ties to the first; circular distance |int16(h - c)| */
		bd = _mm256_abs_epi16(_mm256_sub_epi16(h, _mm256_set1_epi16((short)cls->centre[0])));
		best = _mm256_setzero_si256();
		for (i = 1; i < cls->k; i++) {
			__m256i dist = _mm256_abs_epi16(_mm256_sub_epi16(h, _mm256_set1_epi16((short)cls->centre[i])));
			/* dist < bd: not (max(dist, bd) == dist) */
			__m256i closer = _mm256_xor_si256(_mm256_cmpeq_epi16(_mm256_max_epu16(dist, bd), dist),
							  _mm256_set1_epi8(-1));

			bd = _mm256_min_epu16(bd, dist);
			best = _mm256_blendv_epi8(best, _mm256_set1_epi16((short)i), closer);
		}
		/* bd <= max_dist: max(bd, max_dist) == max_dist */
		best = _mm256_blendv_epi8(_mm256_set1_epi16(FRINGE_CODE_UNKNOWN), best,
					  _mm256_cmpeq_epi16(_mm256_max_epu16(bd, max_dist), max_dist));
		k8 = _mm_packus_epi16(_mm256_castsi256_si128(best), _mm256_extracti128_si256(best, 1));
		/* S >= sat_min and V >= val_min, else unknown */
		pass32 = _mm256_permute4x64_epi64(_mm256_packs_epi32(_mm256_cmpgt_epi32(s_lo, sat_min),
								      _mm256_cmpgt_epi32(s_hi, sat_min)), 0xD8);
		pass = _mm_packs_epi16(_mm256_castsi256_si128(pass32), _mm256_extracti128_si256(pass32, 1));
		pass = _mm_and_si128(pass, _mm_cmpeq_epi8(_mm_max_epu8(mx, val_min), mx));
		_mm_storeu_si128((__m128i *)(void *)(code + j), _mm_blendv_epi8(unknown, k8, pass));
	}
	fringe__gather_row_c(g, p, step, n - j, v + j, pflag + j, code + j);
}

/* Half-turn arccos of 8 Q15 values (fringe__acos_half_turn16, q <= 32768):
 * the tables read by 32-bit gathers of entry pairs, no read beyond them. */
AVX2 static __m256i acos_half_avx2(__m256i q)
{
	const __m256i half = _mm256_set1_epi32(16384), full = _mm256_set1_epi32(32768);
	__m256i upper = _mm256_cmpgt_epi32(q, half), m, i, fr, ab, a, b, coarse, fine, fi, r;

	m = _mm256_blendv_epi8(q, _mm256_sub_epi32(full, q), upper); /* fold to [0, 1/2] */
	/* coarse: entries i, i + 1 with i = min(m >> 5, 511), fr = m - 32 i (32 at m = 16384, giving entry 512) */
	i = _mm256_min_epi32(_mm256_srli_epi32(m, 5), _mm256_set1_epi32(511));
	fr = _mm256_sub_epi32(m, _mm256_slli_epi32(i, 5));
	ab = _mm256_i32gather_epi32((const int *)(const void *)fringe__acos_coarse_turn16, i, 2);
	a = _mm256_and_si256(ab, _mm256_set1_epi32(0xFFFF));
	b = _mm256_srli_epi32(ab, 16);
	coarse = _mm256_add_epi32(a, _mm256_srli_epi32(
					     _mm256_add_epi32(_mm256_mullo_epi32(_mm256_sub_epi32(b, a), fr), _mm256_set1_epi32(16)), 5));
	/* fine (m < 257): entry m as the low half of the pair at min(m, 255), the high half at 256 */
	fi = _mm256_min_epi32(m, _mm256_set1_epi32(255));
	ab = _mm256_i32gather_epi32((const int *)(const void *)fringe__acos_fine_turn16, fi, 2);
	fine = _mm256_blendv_epi8(_mm256_and_si256(ab, _mm256_set1_epi32(0xFFFF)), _mm256_srli_epi32(ab, 16),
				  _mm256_cmpeq_epi32(m, _mm256_set1_epi32(256)));
	r = _mm256_blendv_epi8(coarse, fine, _mm256_cmpgt_epi32(_mm256_set1_epi32(FRINGE__ACOS_FINE_N), m));
	return _mm256_blendv_epi8(r, _mm256_sub_epi32(full, r), upper);
}

/* Arccos row, 8 pixels a step; writes up to 7 entries beyond j1. */
AVX2 static void demod_seg_avx2(const struct fringe__demod_seg *s, const uint16_t *vf_q8, uint32_t j0, uint32_t j1,
				uint16_t *norm_q15, uint16_t *wrapped_turn16, uint8_t *mod)
{
	const __m256i U = _mm256_set1_epi32((int)s->U), L = _mm256_set1_epi32((int)s->L);
	const __m256i recip = _mm256_set1_epi32((int)s->recip), full = _mm256_set1_epi32(32768);
	const __m256i base = _mm256_set1_epi32(s->rising ? 0 : 32768), zero = _mm256_setzero_si256();
	const __m128i mod8 = _mm_set1_epi8((char)s->mod8);
	uint32_t j;

	if (s->modv == 0) { /* N = 0 throughout */
		fringe__demod_seg_c(s, vf_q8, j0, j1, norm_q15, wrapped_turn16, mod);
		return;
	}
	for (j = j0; j < j1; j += 8) {
		__m256i v = _mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)(const void *)(vf_q8 + j)));
		/* N = ((v - L) recip + 2^15) >> 16 between L and U; 0 at or below L, 1 at or above U */
		__m256i n = _mm256_srli_epi32(_mm256_add_epi32(_mm256_mullo_epi32(_mm256_sub_epi32(v, L), recip),
							       _mm256_set1_epi32(32768)), 16);
		__m256i w, pk;

		n = _mm256_blendv_epi8(n, zero, _mm256_cmpeq_epi32(_mm256_max_epu32(v, L), L));
		n = _mm256_blendv_epi8(n, full, _mm256_cmpeq_epi32(_mm256_max_epu32(v, U), v));
		w = acos_half_avx2(s->rising ? n : _mm256_sub_epi32(full, n));
		w = _mm256_min_epu32(_mm256_add_epi32(base, w), _mm256_set1_epi32(65535));
		pk = _mm256_permute4x64_epi64(_mm256_packus_epi32(n, w), 0xD8); /* 8 N, then 8 phases */
		_mm_storeu_si128((__m128i *)(void *)(norm_q15 + j), _mm256_castsi256_si128(pk));
		_mm_storeu_si128((__m128i *)(void *)(wrapped_turn16 + j), _mm256_extracti128_si256(pk, 1));
		_mm_storel_epi64((__m128i *)(void *)(mod + j), mod8);
	}
}

/* Low-pass filter, 16 pixels a step: the folded taps two at a time by
 * vpmaddwd on (v[j - t] + v[j + t], v[j - t - 1] + v[j + t + 1]) pairs (at
 * most 510 each, taps below 2^14), the centre tap split in two halves
 * below 2^15 on the pair (v[j], v[j]). The same integer sum as C. */
AVX2 static void filter_row_avx2(const uint8_t *v_pad, uint32_t len, const uint16_t *kernel_q15, uint32_t taps,
				 uint32_t *acc, uint16_t *out_q8)
{
	uint32_t r = (taps - 1) / 2, j = 0, t, kc = kernel_q15[r];
	const uint8_t *c = v_pad + r;
	const __m256i kc2 = _mm256_set1_epi32((int)((kc / 2u) | ((kc - kc / 2u) << 16))), round = _mm256_set1_epi32(64);

	if (taps == 1) {
		fringe__filter_q8(v_pad, len, kernel_q15, taps, acc, out_q8);
		return;
	}
	for (; j + 16 <= len; j += 16) {
		__m256i x = _mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)(const void *)(c + j)));
		__m256i a0 = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpacklo_epi16(x, x), kc2), round);
		__m256i a1 = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpackhi_epi16(x, x), kc2), round);

		for (t = 1; t <= r; t += 2) {
			const uint8_t *lo = c + j - t, *hi = c + j + t;
			__m256i s0 = _mm256_add_epi16(_mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)(const void *)lo)),
						      _mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)(const void *)hi)));
			__m256i s1 = _mm256_setzero_si256(), k;
			uint32_t k1 = 0;

			if (t + 1 <= r) {
				s1 = _mm256_add_epi16(
					_mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)(const void *)(lo - 1))),
					_mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)(const void *)(hi + 1))));
				k1 = kernel_q15[r + t + 1];
			}
			k = _mm256_set1_epi32((int)(kernel_q15[r + t] | (k1 << 16)));
			a0 = _mm256_add_epi32(a0, _mm256_madd_epi16(_mm256_unpacklo_epi16(s0, s1), k));
			a1 = _mm256_add_epi32(a1, _mm256_madd_epi16(_mm256_unpackhi_epi16(s0, s1), k));
		}
		/* a0: pixels 0-3 and 8-11, a1: 4-7 and 12-15; >> 7 then in order */
		x = _mm256_packus_epi32(_mm256_srli_epi32(a0, 7), _mm256_srli_epi32(a1, 7));
		_mm256_storeu_si256((__m256i *)(void *)(out_q8 + j), x);
	}
	if (j < len)
		fringe__filter_q8(v_pad + j, len - j, kernel_q15, taps, acc, out_q8 + j);
}

/* 2-D order check votes (the walks of internal.h), 16 positions a step:
 * each neighbour's near and valid masks (-1 / 0 per 32-bit lane) are
 * subtracted from u32 counts, which pack to bytes at the end; near lanes
 * take the neighbour as their reference. Left to C: strided lines. */
AVX2 static void order_votes_avx2(const uint32_t *own, const uint32_t *const *nb, uint32_t nnb, uint32_t nfirst,
				  size_t step, uint32_t j0, uint32_t j1, uint8_t *agree, uint8_t *disagree)
{
	const __m256i half = _mm256_set1_epi32(FRINGE__ORDER_STEP_Q16 - 1u);
	const __m256i win = _mm256_set1_epi32(2u * FRINGE__ORDER_STEP_Q16 - 2u), ones = _mm256_set1_epi32(-1);
	uint32_t j = j0, i;

	if (step != 1) {
		fringe__order_votes_c(own, nb, nnb, nfirst, step, j0, j1, agree, disagree);
		return;
	}
	for (; j + 16 <= j1; j += 16) {
		__m256i p0 = _mm256_loadu_si256((const __m256i *)(const void *)(own + j));
		__m256i p1 = _mm256_loadu_si256((const __m256i *)(const void *)(own + j + 8));
		__m256i r0 = p0, r1 = p1, a0 = _mm256_setzero_si256(), a1 = a0, d0 = a0, d1 = a0, a, d;

		for (i = 0; i < nnb; i++) {
			__m256i q0 = _mm256_loadu_si256((const __m256i *)(const void *)(nb[i] + j));
			__m256i q1 = _mm256_loadu_si256((const __m256i *)(const void *)(nb[i] + j + 8));
			__m256i t0, t1, n0, n1;

			if (i == nfirst) { /* the second walk starts at the pixel */
				r0 = p0;
				r1 = p1;
			}
			/* near: q - ref + STEP - 1 < 2 STEP - 1 (unsigned), as min(t, 2 STEP - 2) == t */
			t0 = _mm256_add_epi32(_mm256_sub_epi32(q0, r0), half);
			t1 = _mm256_add_epi32(_mm256_sub_epi32(q1, r1), half);
			n0 = _mm256_cmpeq_epi32(_mm256_min_epu32(t0, win), t0);
			n1 = _mm256_cmpeq_epi32(_mm256_min_epu32(t1, win), t1);
			a0 = _mm256_sub_epi32(a0, n0);
			a1 = _mm256_sub_epi32(a1, n1);
			/* neither near nor invalid */
			d0 = _mm256_sub_epi32(d0, _mm256_andnot_si256(_mm256_or_si256(n0, _mm256_cmpeq_epi32(q0, ones)), ones));
			d1 = _mm256_sub_epi32(d1, _mm256_andnot_si256(_mm256_or_si256(n1, _mm256_cmpeq_epi32(q1, ones)), ones));
			r0 = _mm256_blendv_epi8(r0, q0, n0);
			r1 = _mm256_blendv_epi8(r1, q1, n1);
		}
		/* u32 -> u16 (packs works per 128-bit lane; permute restores the order) -> u8 */
		a = _mm256_permute4x64_epi64(_mm256_packs_epi32(a0, a1), 0xD8);
		d = _mm256_permute4x64_epi64(_mm256_packs_epi32(d0, d1), 0xD8);
		_mm_storeu_si128((__m128i *)(void *)(agree + j),
				 _mm_packus_epi16(_mm256_castsi256_si128(a), _mm256_extracti128_si256(a, 1)));
		_mm_storeu_si128((__m128i *)(void *)(disagree + j),
				 _mm_packus_epi16(_mm256_castsi256_si128(d), _mm256_extracti128_si256(d, 1)));
	}
	fringe__order_votes_c(own, nb, nnb, nfirst, step, j, j1, agree, disagree);
}

const struct fringe__kernels fringe__kernels_avx2 = {
	FRINGE_SIMD_AVX2,
	"avx2",
	gather_row_avx2,
	filter_row_avx2,
	demod_seg_avx2,
	px_row_avx2,
	order_votes_avx2,
};
#else
typedef int fringe__no_avx2; /* ISO C: a translation unit is not empty */
#endif
