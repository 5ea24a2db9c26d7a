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
 *   x       2.30 signed; the table covers x in [-0.5, 1.5): a pixel whose x
 *           falls outside is flagged FRINGE_PX_RANGE and gets no height.
 *   height  int32_t micrometres; FRINGE_HEIGHT_INVALID where invalid.
 *
 * The measurement volume: a map may bound the heights it is valid for
 * (zmin_um, zmax_um, from the calibration's targets with a margin). A height
 * outside is a wrong fringe order or a surface the calibration never saw;
 * it is flagged FRINGE_PX_RANGE and not written, like a clamped x.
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

/* A borrowed per-pixel map, width * height entries row-major, and the
 * measurement volume [zmin_um, zmax_um] (um above the reference plane; both
 * 0, the zero default: no bound but the table's). */
struct fringe_height_map {
	uint32_t width, height;
	const struct fringe_height_px *px;
	int32_t zmin_um, zmax_um;
};

/* Builds one pixel's parameters from the model 1/h = a + b/d (a in 1/mm,
 * b in fringes/mm) and the reference phase. Floating point, for table-build
 * time only. Returns 0, or FRINGE_ERR_RANGE when a or b is zero or not
 * finite, or when s or m does not fit its format. */
FRINGE_API int fringe_height_px_from_model(double a_per_mm, double b_fringe_per_mm, uint32_t ref_phase_q16,
					   struct fringe_height_px *out);

/* Heights for camera rows [y0, y1): for each pixel whose flags have
 * FRINGE_PX_VALID, whose phase and reference are valid and whose height is
 * inside the table and the volume, height_um gets m * g(s * (phase - ref));
 * every other pixel gets FRINGE_HEIGHT_INVALID (a flagged pixel never carries
 * a height). phase_q16, flags and height_um are full-frame planes (width *
 * height). flags is updated in place: FRINGE_PX_RANGE set (and VALID
 * cleared) where x was off the table or the height outside the volume.
 * flags may be NULL (every finite phase is then used). Returns the number
 * of valid heights, or FRINGE_ERR_INVAL (also for zmin_um > zmax_um). */
FRINGE_API int32_t fringe_height_rows(const struct fringe_height_map *map, const uint32_t *phase_q16,
				      uint8_t *flags, uint32_t y0, uint32_t y1, int32_t *height_um);

/* Judges a whole frame's heights against the calibrated head: valid is the
 * sum of fringe_height_rows()'s returns over the frame, out_of_volume the
 * number of pixels it flagged FRINGE_PX_RANGE. A frame of this head shows a
 * scene inside the volume, with few pixels outside (wrong orders, a part too
 * tall); a frame the calibration does not fit (scaled by another lens or
 * distance, the pattern image itself, another head) puts a large share of
 * its pixels outside. Returns FRINGE_ERR_MISMATCH when more than
 * FRINGE_VOLUME_OUT_MAX_PERCENT of the pixels that reached the height stage
 * fell outside (then no height of the frame can be trusted), else 0. */
#define FRINGE_VOLUME_OUT_MAX_PERCENT 10
FRINGE_API int fringe_height_check(uint64_t valid, uint64_t out_of_volume);

/* g(x) for one x (2.30), in 2.30, with the table's interpolation and
 * clamping; for tests. */
FRINGE_API int32_t fringe_height_g_q30(int32_t x_q30);

#ifdef __cplusplus
}
#endif

#endif /* FRINGE_HEIGHT_H */
