/* Error strings, version, build information. */
#include "internal.h"

FRINGE_API const char *fringe_strerror(int err)
{
	switch (err) {
	case FRINGE_OK:
		return "success";
	case FRINGE_ERR_INVAL:
		return "invalid argument";
	case FRINGE_ERR_NOMEM:
		return "workspace too small";
	case FRINGE_ERR_RANGE:
		return "configuration out of the De Bruijn sequence's range";
	case FRINGE_ERR_FORMAT:
		return "unsupported pixel format";
	case FRINGE_ERR_CORRUPT:
		return "table or description fails its checks";
	case FRINGE_ERR_NOFRINGE:
		return "no usable fringes";
	case FRINGE_ERR_MISMATCH:
		return "fringes do not follow the pattern's colour sequence";
	default:
		return "unknown error";
	}
}

FRINGE_API uint32_t fringe_version(void)
{
	return FRINGE_VERSION;
}

FRINGE_API const char *fringe_simd_name(uint32_t simd)
{
	const struct fringe__kernels *k;

	if (simd == FRINGE_SIMD_AUTO)
		simd = fringe__simd_best();
	k = fringe__kernels_of(simd);
	return k ? k->name : NULL;
}

FRINGE_API const char *fringe_simd_arch(void)
{
	return fringe_simd_name(FRINGE_SIMD_AUTO);
}

uint32_t fringe__ipow(uint32_t k, uint32_t n)
{
	uint32_t r = 1;

	while (n--)
		r *= k;
	return r;
}

size_t fringe__table_bytes(void)
{
	return sizeof(fringe__acos_coarse_turn16) + sizeof(fringe__acos_fine_turn16) + sizeof(fringe__rcos_q15) +
	       sizeof(fringe__recip_hue) + sizeof(fringe__recip_sat) + sizeof(fringe__gauss_q15) +
	       sizeof(fringe__height_g_q30);
}
