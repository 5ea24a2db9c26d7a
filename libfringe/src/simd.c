/*
 * The per-pixel path: one table of row kernels per instruction set,
 * chosen once at decoder init (fringe_decoder_init: cfg.simd, AUTO = the
 * best this build and CPU have). The C kernels are the reference; every
 * other path is bit-exact with them (tests/check_simd.c).
 */
#include "internal.h"

#if FRINGE__HAVE_NEON && defined(__arm__)
#include <sys/auxv.h>
#ifndef HWCAP_ARM_NEON
#define HWCAP_ARM_NEON (1u << 12) /* AT_HWCAP bit of 32-bit ARM Linux (asm/hwcap.h) */
#endif
#endif

static const struct fringe__kernels kernels_c = {
	FRINGE_SIMD_C,
	"c",
	fringe__gather_row_c,
	fringe__filter_q8,
	fringe__demod_seg_c,
	fringe__px_row_c,
	fringe__order_votes_c,
};

/* Whether this CPU runs path simd (compiled in). */
static bool cpu_has(uint32_t simd)
{
	switch (simd) {
	case FRINGE_SIMD_C:
		return true;
#if FRINGE__HAVE_AVX2
	case FRINGE_SIMD_AVX2:
		__builtin_cpu_init();
		return __builtin_cpu_supports("avx2") != 0;
	case FRINGE_SIMD_SSE41:
		__builtin_cpu_init();
		return __builtin_cpu_supports("sse4.1") != 0;
#endif
#if FRINGE__HAVE_NEON
	case FRINGE_SIMD_NEON:
#if defined(__arm__)
		return (getauxval(AT_HWCAP) & HWCAP_ARM_NEON) != 0;
#else
		return true; /* part of every aarch64 CPU */
#endif
#endif
	default:
		return false;
	}
}

const struct fringe__kernels *fringe__kernels_of(uint32_t simd)
{
	if (!cpu_has(simd))
		return NULL;
	switch (simd) {
	case FRINGE_SIMD_C:
		return &kernels_c;
#if FRINGE__HAVE_AVX2
	case FRINGE_SIMD_AVX2:
		return &fringe__kernels_avx2;
	case FRINGE_SIMD_SSE41:
		return &fringe__kernels_sse41;
#endif
#if FRINGE__HAVE_NEON
	case FRINGE_SIMD_NEON:
		return &fringe__kernels_neon;
#endif
	default:
		return NULL;
	}
}

uint32_t fringe__simd_best(void)
{
	if (cpu_has(FRINGE_SIMD_AVX2))
		return FRINGE_SIMD_AVX2;
	if (cpu_has(FRINGE_SIMD_SSE41))
		return FRINGE_SIMD_SSE41;
	if (cpu_has(FRINGE_SIMD_NEON))
		return FRINGE_SIMD_NEON;
	return FRINGE_SIMD_C;
}
