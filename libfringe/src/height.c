/* Phase to height through the universal table of g(x) = x / (1 + x)
 * (fringe/height.h). */
#include "internal.h"

static bool finite_nonzero(double x)
{
	return x == x && x - x == 0.0 && x != 0.0; /* not NaN, not infinite, not zero */
}

FRINGE_API int fringe_height_px_from_model(double a_per_mm, double b_fringe_per_mm, uint32_t ref_phase_q16,
					   struct fringe_height_px *out)
{
	double s, m;

	if (!out)
		return FRINGE_ERR_INVAL;
	if (!finite_nonzero(a_per_mm) || !finite_nonzero(b_fringe_per_mm))
		return FRINGE_ERR_RANGE;
	/* h = 1 / (a + b / d) = (1 / a) * g((a / b) d): s = a / b per fringe, m = 1 / a mm */
	s = a_per_mm / b_fringe_per_mm * 1073741824.0; /* 2.30 */
	m = 1000.0 / a_per_mm;                         /* um */
	if (!(s > -2147483648.0 && s < 2147483647.0) || !(m > -2147483648.0 && m < 2147483647.0))
		return FRINGE_ERR_RANGE;
	out->ref_phase_q16 = ref_phase_q16;
	out->s_q30 = (int32_t)(s < 0 ? s - 0.5 : s + 0.5);
	out->m_um = (int32_t)(m < 0 ? m - 0.5 : m + 0.5);
	if (out->s_q30 == 0 || out->m_um == 0)
		return FRINGE_ERR_RANGE;
	return 0;
}

#define X_MIN_Q30 (-(1 << 29))         /* -0.5 */
#define X_MAX_Q30 ((int64_t)3 << 29)   /* 1.5 */

/* g on the table: u = x + 0.5 in [0, 2) (2.30), 2048 entries per unit, so
 * index = u >> 19 and the low 19 bits interpolate, in 64-bit. */
static int32_t g_lookup(int64_t x_q30, bool *clamped)
{
	uint32_t u, i, fr;
	int64_t a, b;

	*clamped = false;
	if (x_q30 < X_MIN_Q30) {
		*clamped = true;
		return fringe__height_g_q30[0];
	}
	if (x_q30 >= X_MAX_Q30) {
		*clamped = true;
		return fringe__height_g_q30[FRINGE__HEIGHT_G_N - 1];
	}
	u = (uint32_t)(x_q30 - X_MIN_Q30);
	i = u >> 19;
	fr = u & ((1u << 19) - 1u);
	a = fringe__height_g_q30[i];
	b = fringe__height_g_q30[i + 1];
	return (int32_t)(a + (((b - a) * fr + (1 << 18)) >> 19));
}

FRINGE_API int32_t fringe_height_g_q30(int32_t x_q30)
{
	bool c;

	return g_lookup(x_q30, &c);
}

FRINGE_API int fringe_height_check(uint64_t valid, uint64_t out_of_volume)
{
	uint64_t all = valid + out_of_volume;

	if (all == 0 || out_of_volume > UINT64_MAX / 100)
		return all == 0 ? 0 : FRINGE_ERR_MISMATCH;
	return out_of_volume * 100 > all * FRINGE_VOLUME_OUT_MAX_PERCENT ? FRINGE_ERR_MISMATCH : 0;
}

FRINGE_API int32_t fringe_height_rows(const struct fringe_height_map *map, const uint32_t *phase_q16,
				      uint8_t *flags, uint32_t y0, uint32_t y1, int32_t *height_um)
{
	uint32_t x, y;
	int32_t valid = 0;
	const bool bounded = map && (map->zmin_um != 0 || map->zmax_um != 0);

	if (!map || !map->px || !phase_q16 || !height_um || y0 > y1 || y1 > map->height || map->width == 0 ||
	    map->zmin_um > map->zmax_um)
		return FRINGE_ERR_INVAL;
	for (y = y0; y < y1; y++) {
		size_t row = (size_t)y * map->width;

		for (x = 0; x < map->width; x++) {
			size_t i = row + x;
			const struct fringe_height_px *p = &map->px[i];
			uint32_t ph = phase_q16[i];
			int64_t d, xq, h;
			int32_t g;
			bool clamped;

			height_um[i] = FRINGE_HEIGHT_INVALID;
			if ((flags && !(flags[i] & FRINGE_PX_VALID)) || ph == FRINGE_PHASE_INVALID ||
			    p->ref_phase_q16 == FRINGE_PHASE_INVALID)
				continue;
			d = (int64_t)ph - (int64_t)p->ref_phase_q16;  /* fringes, 16.16 */
			xq = (d * p->s_q30) >> 16;                     /* 2.30 (arithmetic shift) */
			g = g_lookup(xq, &clamped);
			h = ((int64_t)g * p->m_um + (1 << 29)) >> 30; /* um */
			if (clamped || (bounded && (h < map->zmin_um || h > map->zmax_um))) {
				if (flags)
					flags[i] = (uint8_t)((flags[i] & ~FRINGE_PX_VALID) | FRINGE_PX_RANGE);
				continue;
			}
			height_um[i] = (int32_t)h;
			valid++;
		}
	}
	return valid;
}
