/*
 * Phase to height (docs/method.md §4).
 *
 * Both calibration models reduce, per pixel, to the phase-height mapping
 *     1 / h = a + b / d,     d = phi - phi_ref  (fringes),  h in mm.
 * (The thesis's geometric model has a = 1 / h_p for every pixel and b from
 * h_p, h_c, q and the reference phase; the per-pixel model fits a and b.)
 * Rewritten as h = m * g(x) with x = s * d, s = a / b, m = 1 / a and the
 * universal function g(x) = x / (1 + x), it needs per pixel two multiplies
 * and one interpolated look-up in the const table of g, and no division.
 *
 * Formats:
 *   s_q30   x per fringe of phase difference, 2.30 signed
 *   m_um    integer micrometres
 *   x       2.30 signed; the table covers x in [-0.5, 1.5) and heights whose
 *           x falls outside are clamped to the ends and flagged
 *           FRINGE_PX_RANGE (never silently wrong).
 *   height  int32_t micrometres; FRINGE_HEIGHT_INVALID where invalid.
 */
#ifndef FRINGE_HEIGHT_H
#define FRINGE_HEIGHT_H

#include "fringe/common.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FRINGE_HEIGHT_INVALID INT32_MIN

/* Per-pixel height parameters (12 bytes). ref_phase_q16 is the reference
 * plane's absolute phase at the pixel, FRINGE_PHASE_INVALID where the
 * reference is unknown (the pixel is then never valid). */
struct fringe_height_px {
	uint32_t ref_phase_q16;
	int32_t s_q30;
	int32_t m_um;
};

/* A borrowed per-pixel map, width * height entries row-major. */
struct fringe_height_map {
	uint32_t width, height;
	const struct fringe_height_px *px;
};

/* Builds one pixel's parameters from the model 1/h = a + b/d (a in 1/mm,
 * b in fringes/mm) and the reference phase. Floating point, for table-build
 * time only. Returns 0, or FRINGE_ERR_RANGE when a or b is zero or not
 * finite, or when s or m does not fit its format. */
FRINGE_API int fringe_height_px_from_model(double a_per_mm, double b_fringe_per_mm, uint32_t ref_phase_q16,
					   struct fringe_height_px *out);

/* Heights for camera rows [y0, y1): for each pixel whose flags have
 * FRINGE_PX_VALID and whose phase and reference are valid, height_um gets
 * m * g(s * (phase - ref)); every other pixel gets FRINGE_HEIGHT_INVALID.
 * phase_q16, flags and height_um are full-frame planes (width * height).
 * flags is updated in place: FRINGE_PX_RANGE set (and VALID cleared) where
 * x was clamped. flags may be NULL (every finite phase is then used).
 * Returns the number of valid heights, or FRINGE_ERR_INVAL. */
FRINGE_API int32_t fringe_height_rows(const struct fringe_height_map *map, const uint32_t *phase_q16,
				      uint8_t *flags, uint32_t y0, uint32_t y1, int32_t *height_um);

/* g(x) for one x (2.30), in 2.30, with the table's interpolation and
 * clamping; for tests. */
FRINGE_API int32_t fringe_height_g_q30(int32_t x_q30);

#ifdef __cplusplus
}
#endif

#endif /* FRINGE_HEIGHT_H */
