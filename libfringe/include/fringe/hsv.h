/*
 * Fixed-point RGB -> HSV and hue classification into colour codes.
 *
 * Encoding (the derivation of each integer constant is in src/hsv.c):
 *   H  hue_turn16: uint16_t, 1/65536 of a full turn; red 0, yellow 10923,
 *      green 21845, cyan 32768, blue 43691, magenta 54613. Differences of
 *      two hues wrap naturally when taken as int16_t.
 *   S  sat_u8: 255 * (max - min) / max, rounded; 0 when max == 0.
 *   V  val_u8: max(R, G, B).
 * Grey pixels (max == min) have H = 0 and S = 0.
 */
#ifndef FRINGE_HSV_H
#define FRINGE_HSV_H

#include "fringe/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Converts count packed pixels (format RGB888 or BGR888) to planar H, S, V.
 * Any output may be NULL if it is not wanted. Inputs and outputs must not
 * alias. Returns 0, FRINGE_ERR_INVAL or FRINGE_ERR_FORMAT. */
FRINGE_API int fringe_rgb_to_hsv_row(const uint8_t *src, uint32_t format, uint32_t count,
				     uint16_t *hue_turn16, uint8_t *sat_u8, uint8_t *val_u8);

/* One pixel, for tests and tools. */
FRINGE_API void fringe_rgb_to_hsv(uint8_t r, uint8_t g, uint8_t b,
				  uint16_t *hue_turn16, uint8_t *sat_u8, uint8_t *val_u8);

#define FRINGE_CODE_UNKNOWN 0xFF

/* Hue classification: code = index of the nearest hue centre, or
 * FRINGE_CODE_UNKNOWN where S < sat_min, V < val_min or the nearest centre
 * is farther than max_dist_turn16. Zero means default for every field. */
struct fringe_classify_config {
	uint8_t k;                          /* number of centres, 2..FRINGE_MAX_K */
	uint16_t centre_turn16[6];          /* hue centres (measure them on the reference plane) */
	uint8_t sat_min;                    /* default 40 */
	uint8_t val_min;                    /* default 24 */
	uint16_t max_dist_turn16;           /* default: half the smallest gap between centres */
};

/* Classifies count pixels from planar H, S, V into codes. Returns 0 or
 * FRINGE_ERR_INVAL. */
FRINGE_API int fringe_classify_row(const struct fringe_classify_config *cfg, const uint16_t *hue_turn16,
				   const uint8_t *sat_u8, const uint8_t *val_u8, uint32_t count,
				   uint8_t *code);

#ifdef __cplusplus
}
#endif

#endif /* FRINGE_HSV_H */
