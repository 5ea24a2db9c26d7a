/*
 * NEON row kernels (aarch64; 32-bit ARM built with -mfpu=neon and used
 * where the CPU reports NEON). Bit-exact with the C kernels, which also take
 * the tails and the cases a kernel leaves to them (noted at each). NEON has
 * no gather: table entries are read per lane through small stack arrays
 * (the arccos, all table reads, stays C: a NEON version counted as many
 * instructions per pixel under qemu).
 */
#include "internal.h"

#if FRINGE__HAVE_NEON
#include <arm_neon.h>

/* Sum of the 0 / 0xFF lanes of mask, as a count of set lanes. */
static uint32_t count_set(uint8x16_t mask)
{
	uint64x2_t s = vpaddlq_u32(vpaddlq_u16(vpaddlq_u8(vshrq_n_u8(mask, 7))));

	return (uint32_t)(vgetq_lane_u64(s, 0) + vgetq_lane_u64(s, 1));
}

/* Hue (fringe__hue) and S of 8 pixels, 32-bit lanes; rs and rh hold the
 * table entries recip_sat[max] and recip_hue[d] of each lane. */
static uint16x8_t hue8(uint16x8_t r, uint16x8_t g, uint16x8_t b, uint16x8_t mx, uint16x8_t d, const uint32_t *rs,
		       const uint32_t *rh, uint16x8_t *s)
{
	uint32x4_t half = vdupq_n_u32(32768), out_h[2], out_s[2];
	int i;

	for (i = 0; i < 2; i++) {
		uint32x4_t r4 = vmovl_u16(i ? vget_high_u16(r) : vget_low_u16(r));
		uint32x4_t g4 = vmovl_u16(i ? vget_high_u16(g) : vget_low_u16(g));
		uint32x4_t b4 = vmovl_u16(i ? vget_high_u16(b) : vget_low_u16(b));
		uint32x4_t m4 = vmovl_u16(i ? vget_high_u16(mx) : vget_low_u16(mx));
		uint32x4_t d4 = vmovl_u16(i ? vget_high_u16(d) : vget_low_u16(d));
		uint32x4_t num, h;

		out_s[i] = vshrq_n_u32(vmlaq_u32(half, d4, vld1q_u32(rs + 4 * i)), 16);
		/* the largest channel's sector, ties to R then G */
		num = vsubq_u32(vaddq_u32(vshlq_n_u32(d4, 2), r4), g4);
		num = vbslq_u32(vceqq_u32(m4, g4), vsubq_u32(vaddq_u32(vshlq_n_u32(d4, 1), b4), r4), num);
		num = vbslq_u32(vceqq_u32(m4, r4), vsubq_u32(g4, b4), num);
		h = vshrq_n_u32(vmlaq_u32(half, num, vld1q_u32(rh + 4 * i)), 16);
		out_h[i] = vbicq_u32(h, vceqq_u32(d4, vdupq_n_u32(0))); /* d = 0: hue 0 */
	}
	*s = vcombine_u16(vmovn_u32(out_s[0]), vmovn_u32(out_s[1]));
	return vcombine_u16(vmovn_u32(out_h[0]), vmovn_u32(out_h[1]));
}

/* Nearest centre of 8 hues (fringe__classify without the S, V gate). */
static uint16x8_t classify8(const struct fringe__classifier *cls, uint16x8_t h)
{
	uint16x8_t bd, best = vdupq_n_u16(0);
	uint32_t i;

	bd = vreinterpretq_u16_s16(vabsq_s16(vreinterpretq_s16_u16(vsubq_u16(h, vdupq_n_u16(cls->centre[0])))));
	for (i = 1; i < cls->k; i++) {
		uint16x8_t dist =
			vreinterpretq_u16_s16(vabsq_s16(vreinterpretq_s16_u16(vsubq_u16(h, vdupq_n_u16(cls->centre[i])))));

		best = vbslq_u16(vcltq_u16(dist, bd), vdupq_n_u16((uint16_t)i), best);
		bd = vminq_u16(bd, dist);
	}
	return vbslq_u16(vcleq_u16(bd, vdupq_n_u16(cls->max_dist)), best, vdupq_n_u16(FRINGE_CODE_UNKNOWN));
}

/* Colour gather, 16 pixels a step (vld3q splits R, G, B). Left to C:
 * strided pixels (FRINGE_HORIZONTAL). The hue code is the exact
 * classifier's, which the C path's bin table equals. */
static void gather_row_neon(const struct fringe__gather_row *g, const uint8_t *p, size_t step, uint32_t n, uint8_t *v,
			    uint8_t *pflag, uint8_t *code)
{
	const struct fringe__classifier *cls = g->cls;
	const uint8x16_t sat = vdupq_n_u8((uint8_t)g->sat_max), one = vdupq_n_u8(1);
	const uint8x16_t val_min = vdupq_n_u8(cls->val_min), unknown = vdupq_n_u8(FRINGE_CODE_UNKNOWN);
	const uint16x8_t sat_min = vdupq_n_u16(cls->sat_min);
	uint8_t mxa[16], da[16];
	uint32_t rs[16], rh[16], j = 0, i;

	if (step != 3) {
		fringe__gather_row_c(g, p, step, n, v, pflag, code);
		return;
	}
	for (; j + 16 <= n; j += 16, p += 48) {
		uint8x16x3_t px = vld3q_u8(p);
		uint8x16_t rr = g->ri ? px.val[2] : px.val[0], gg = px.val[1], bb = g->ri ? px.val[0] : px.val[2];
		uint8x16_t mx = vmaxq_u8(vmaxq_u8(rr, gg), bb), d = vsubq_u8(mx, vminq_u8(vminq_u8(rr, gg), bb));
		uint16x8_t s0, s1, h0, h1, k0, k1;
		uint8x16_t pass, k8;

		vst1q_u8(v + j, mx);
		vst1q_u8(pflag + j, vandq_u8(vcgeq_u8(mx, sat), one));
		vst1q_u8(mxa, mx);
		vst1q_u8(da, d);
		for (i = 0; i < 16; i++) {
			rs[i] = fringe__recip_sat[mxa[i]];
			rh[i] = fringe__recip_hue[da[i]];
		}
		h0 = hue8(vmovl_u8(vget_low_u8(rr)), vmovl_u8(vget_low_u8(gg)), vmovl_u8(vget_low_u8(bb)),
			  vmovl_u8(vget_low_u8(mx)), vmovl_u8(vget_low_u8(d)), rs, rh, &s0);
		h1 = hue8(vmovl_u8(vget_high_u8(rr)), vmovl_u8(vget_high_u8(gg)), vmovl_u8(vget_high_u8(bb)),
			  vmovl_u8(vget_high_u8(mx)), vmovl_u8(vget_high_u8(d)), rs + 8, rh + 8, &s1);
		k0 = classify8(cls, h0);
		k1 = classify8(cls, h1);
		k8 = vcombine_u8(vmovn_u16(k0), vmovn_u16(k1));
		/* S >= sat_min and V >= val_min, else unknown */
		pass = vcombine_u8(vmovn_u16(vcgeq_u16(s0, sat_min)), vmovn_u16(vcgeq_u16(s1, sat_min)));
		pass = vandq_u8(pass, vcgeq_u8(mx, val_min));
		vst1q_u8(code + j, vbslq_u8(pass, k8, unknown));
	}
	fringe__gather_row_c(g, p, step, n - j, v + j, pflag + j, code + j);
}

/* Low-pass filter, 16 pixels a step: u16 sums of the folded taps times the
 * Q15 tap accumulated in u32 (vmlal), the same integer sum as C. */
static void filter_row_neon(const uint8_t *v_pad, uint32_t len, const uint16_t *kernel_q15, uint32_t taps,
			    uint32_t *acc, uint16_t *out_q8)
{
	uint32_t r = (taps - 1) / 2, j = 0, t;
	const uint8_t *c = v_pad + r;

	if (taps == 1) {
		fringe__filter_q8(v_pad, len, kernel_q15, taps, acc, out_q8);
		return;
	}
	for (; j + 16 <= len; j += 16) {
		uint8x16_t x = vld1q_u8(c + j);
		uint16x8_t x0 = vmovl_u8(vget_low_u8(x)), x1 = vmovl_u8(vget_high_u8(x));
		uint16_t kc = kernel_q15[r];
		uint32x4_t a0 = vmlal_n_u16(vdupq_n_u32(64), vget_low_u16(x0), kc);
		uint32x4_t a1 = vmlal_n_u16(vdupq_n_u32(64), vget_high_u16(x0), kc);
		uint32x4_t a2 = vmlal_n_u16(vdupq_n_u32(64), vget_low_u16(x1), kc);
		uint32x4_t a3 = vmlal_n_u16(vdupq_n_u32(64), vget_high_u16(x1), kc);

		for (t = 1; t <= r; t++) {
			uint8x16_t lo = vld1q_u8(c + j - t), hi = vld1q_u8(c + j + t);
			uint16x8_t s0 = vaddl_u8(vget_low_u8(lo), vget_low_u8(hi)), s1 = vaddl_u8(vget_high_u8(lo), vget_high_u8(hi));
			uint16_t k = kernel_q15[r + t];

			a0 = vmlal_n_u16(a0, vget_low_u16(s0), k);
			a1 = vmlal_n_u16(a1, vget_high_u16(s0), k);
			a2 = vmlal_n_u16(a2, vget_low_u16(s1), k);
			a3 = vmlal_n_u16(a3, vget_high_u16(s1), k);
		}
		vst1q_u16(out_q8 + j, vcombine_u16(vshrn_n_u32(a0, 7), vshrn_n_u32(a1, 7)));
		vst1q_u16(out_q8 + j + 8, vcombine_u16(vshrn_n_u32(a2, 7), vshrn_n_u32(a3, 7)));
	}
	if (j < len)
		fringe__filter_q8(v_pad + j, len - j, kernel_q15, taps, acc, out_q8 + j);
}

/* Output row, 16 pixels a step. Left to C: the phase correction table and
 * strided outputs (FRINGE_HORIZONTAL); see px_row_avx2 in simd_avx2.c. */
static int32_t px_row_neon(const struct fringe__px_row *r, uint32_t j0, uint32_t j1)
{
	const uint8x16_t sat = vdupq_n_u8(FRINGE_PX_SATURATED), dark = vdupq_n_u8(FRINGE_PX_DARK);
	const uint8x16_t no_order = vdupq_n_u8(FRINGE_PX_NO_ORDER), valid_fl = vdupq_n_u8(FRINGE_PX_VALID);
	const uint8x16_t mod_min = vdupq_n_u8((uint8_t)r->mod_min), kk = vdupq_n_u8((uint8_t)r->kk);
	const uint16x8_t ord_on = vdupq_n_u16(r->grey ? 0 : 0xFFFF), n_min = vdupq_n_u16(8192);
	uint32_t j = j0, valid = 0, h;

	if (r->corr || r->step != 1)
		return fringe__px_row_c(r, j0, j1);
	for (; j + 16 <= j1; j += 16) {
		uint8x16_t q = vld1q_u8(r->mod + j), code = vld1q_u8(r->code + j), fl = vld1q_u8(r->fx + j);
		uint8x16_t fc = vld1q_u8(r->fc + j), pf = vld1q_u8(r->pflag + j), mis, ok;
		uint16x8_t n0 = vld1q_u16(r->norm + j), n1 = vld1q_u16(r->norm + j + 8);

		fl = vorrq_u8(fl, vandq_u8(vtstq_u8(pf, pf), sat));
		fl = vorrq_u8(fl, vandq_u8(vcltq_u8(q, mod_min), dark));
		/* code < kk && code != fc && n >= 8192 */
		mis = vbicq_u8(vcltq_u8(code, kk), vceqq_u8(code, fc));
		mis = vandq_u8(mis, vcombine_u8(vmovn_u16(vcgeq_u16(n0, n_min)), vmovn_u16(vcgeq_u16(n1, n_min))));
		fl = vorrq_u8(fl, vandq_u8(mis, no_order));
		ok = vceqq_u8(fl, vdupq_n_u8(0));
		valid += count_set(ok);
		if (r->flags)
			vst1q_u8(r->flags + j, vbslq_u8(ok, valid_fl, fl));
		for (h = 0; h < 2; h++) {
			uint16x8_t w = vld1q_u16(r->wrapped + j + 8 * h), ord = vld1q_u16(r->ord + j + 8 * h);
			uint8x8_t ok8 = h ? vget_high_u8(ok) : vget_low_u8(ok);
			/* invalid: all ones in both halves of the phase */
			uint16x8_t inv = vmvnq_u16(vreinterpretq_u16_s16(vmovl_s8(vreinterpret_s8_u8(ok8))));
			uint16x8x2_t ph;

			if (r->phase) {
				ph.val[0] = vorrq_u16(w, inv);
				ph.val[1] = vorrq_u16(vandq_u16(ord, ord_on), inv);
				vst2q_u16((uint16_t *)(void *)(r->phase + j + 8 * h), ph); /* (w, order) pairs: uint32 pixels */
			}
			if (r->wrapped_out)
				vst1q_u16(r->wrapped_out + j + 8 * h, w);
			if (r->order_out)
				vst1q_u16(r->order_out + j + 8 * h, ord);
		}
		if (r->quality)
			vst1q_u8(r->quality + j, q);
		if (r->code_out)
			vst1q_u8(r->code_out + j, code);
		if (r->norm_out) {
			vst1q_u16(r->norm_out + j, n0);
			vst1q_u16(r->norm_out + j + 8, n1);
		}
	}
	return (int32_t)valid + fringe__px_row_c(r, j, j1);
}

/* 2-D order check votes (the walks of internal.h), 8 positions a step:
 * each neighbour's near and valid masks (all ones / 0 per u32 lane) are
 * subtracted from u32 counts, which narrow to bytes at the end; near lanes
 * take the neighbour as their reference. Left to C: strided lines. */
static void order_votes_neon(const uint32_t *own, const uint32_t *const *nb, uint32_t nnb, uint32_t nfirst,
			     size_t step, uint32_t j0, uint32_t j1, uint8_t *agree, uint8_t *disagree)
{
	const uint32x4_t half = vdupq_n_u32(FRINGE__ORDER_STEP_Q16 - 1u);
	const uint32x4_t win = vdupq_n_u32(2u * FRINGE__ORDER_STEP_Q16 - 1u), inv = vdupq_n_u32(FRINGE_PHASE_INVALID);
	uint32_t j = j0, i;

	if (step != 1) {
		fringe__order_votes_c(own, nb, nnb, nfirst, step, j0, j1, agree, disagree);
		return;
	}
	for (; j + 8 <= j1; j += 8) {
		uint32x4_t p0 = vld1q_u32(own + j), p1 = vld1q_u32(own + j + 4);
		uint32x4_t r0 = p0, r1 = p1, a0 = vdupq_n_u32(0), a1 = a0, d0 = a0, d1 = a0;

		for (i = 0; i < nnb; i++) {
			uint32x4_t q0 = vld1q_u32(nb[i] + j), q1 = vld1q_u32(nb[i] + j + 4), n0, n1;

			if (i == nfirst) { /* the second walk starts at the pixel */
				r0 = p0;
				r1 = p1;
			}
			/* near: q - ref + STEP - 1 < 2 STEP - 1 */
			n0 = vcltq_u32(vaddq_u32(vsubq_u32(q0, r0), half), win);
			n1 = vcltq_u32(vaddq_u32(vsubq_u32(q1, r1), half), win);
			a0 = vsubq_u32(a0, n0);
			a1 = vsubq_u32(a1, n1);
			/* neither near nor invalid */
			d0 = vsubq_u32(d0, vmvnq_u32(vorrq_u32(n0, vceqq_u32(q0, inv))));
			d1 = vsubq_u32(d1, vmvnq_u32(vorrq_u32(n1, vceqq_u32(q1, inv))));
			r0 = vbslq_u32(n0, q0, r0);
			r1 = vbslq_u32(n1, q1, r1);
		}
		vst1_u8(agree + j, vmovn_u16(vcombine_u16(vmovn_u32(a0), vmovn_u32(a1))));
		vst1_u8(disagree + j, vmovn_u16(vcombine_u16(vmovn_u32(d0), vmovn_u32(d1))));
	}
	fringe__order_votes_c(own, nb, nnb, nfirst, step, j, j1, agree, disagree);
}

const struct fringe__kernels fringe__kernels_neon = {
	FRINGE_SIMD_NEON,
	"neon",
	gather_row_neon,
	filter_row_neon,
	fringe__demod_seg_c, /* per-lane table reads made a NEON version no faster (measured) */
	px_row_neon,
	order_votes_neon,
};
#else
typedef int fringe__no_neon; /* ISO C: a translation unit is not empty */
#endif
