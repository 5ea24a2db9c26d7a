/*
 * Surface colour stage: lets the decoder measure coloured surfaces.
 *
 * On a surface of camera-channel reflectance (a_R, a_G, a_B) the fringes of
 * a colour the surface reflects little (a green fringe on a red part) reach
 * the camera faint: in V = max(R, G, B) they are too weak to be found, so
 * the order decode loses its windows and the part is a hole. The stage
 * estimates the surface's reflectance per channel from the frame itself and
 * lifts the channels the surface reflects weakly before the decoder looks
 * at the line, so that every fringe it still carries is found, classified
 * and demodulated.
 *
 * Per line (src/colour.c has the derivation):
 *   1. Each channel, smoothed [1 2 1] along the line and white balanced by
 *      the calibration's response, has its peak over a window of W pixels
 *      on each side of every pixel; W spans the longest stretch of the
 *      pattern's sequence between two fringes lighting that channel, so
 *      each one-sided window holds at least one of that channel's own
 *      fringe peaks. The reflectance R_c is the smaller of the two one-sided
 *      peaks (at a boundary between surfaces one side lies wholly on the
 *      pixel's own surface) unless the pixel's own neighbourhood is brighter
 *      than that, or the full side's near the line's ends.
 *   2. With Rmax the largest R_c, channel c gets the gain
 *      g_c = max(1, lift * Rmax / R_c), at most gain_max: a channel
 *      reflected at least lift times the strongest keeps its values (so a
 *      white, grey or pastel surface is decoded exactly as without the
 *      stage), a weaker one is raised to lift times the strongest, but
 *      only where the line shows a faint fringe of c's own colour (V below
 *      lift * Rmax, above val_min / 2, lit fringes on both sides) within
 *      W_c: a channel whose windows merely missed its fringes (stretched
 *      on a slope, beside a shadow) is not lifted. Below Rmax < val_min
 *      (a shadow, a dark surface) every gain is 1.
 *   3. The decoder reads the lifted line; saturation is judged on the raw
 *      values. The reflectance R (RGB, DN of the pattern's peak under white
 *      light, white balanced) is the cloud's colour, free of the fringes;
 *      where a channel is not lifted and below 0.85 of the strongest, it
 *      is the higher of its two windows, and the strongest's value when no
 *      dim fringe of its own colour (below 0.75 of its two neighbours'
 *      mean: a dip, which shading along the line does not make) lies
 *      within W_c (a grey surface stays grey).
 */
#ifndef FRINGE_COLOUR_H
#define FRINGE_COLOUR_H

#include "fringe/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Stage parameters; zero means default, and on == 0 leaves the decoder as
 * it was without the stage (bit for bit): nothing is lifted, and the
 * reflectance of step 3 is still the surface colour plane when the caller
 * asks for it (fringe_decode_out.surface_rgb), the same as with the stage on. */
struct fringe_colour_config {
	uint8_t on;              /* 1: the stage runs */
	uint8_t lift_u8;         /* lift as a fraction of 256; default 115 (0.45) */
	uint8_t gain_max_q4;     /* largest gain, 4.4 fixed point; default 128 (8x) */
	uint8_t val_min;         /* Rmax below this (DN) lifts nothing; default 24 */
	uint16_t response_q12[3]; /* peak response of camera R, G, B to the projector's own colour on
				     the white reference plane (the diagonal of the calibrated mixing),
				     4096 = the largest; all zero = equal */
};

/* The stage as resolved by fringe_decoder_init() (private fields). */
struct fringe_colour_stage {
	uint8_t on;           /* lift the weakly reflected channels */
	uint8_t ready;        /* colour mode: the reflectance (surface colour) can be estimated */
	uint8_t lit[3];       /* the pattern lights camera channel R, G, B with some colour */
	uint32_t window[3];   /* W of R, G, B, px */
	uint32_t lift_u8, gain_max_q8, val_min;
	uint32_t near_blocks; /* a pixel's neighbourhood for the side check, blocks of 16 px */
	uint32_t wb_q12[3];   /* white balance 4096 * 4096 / response */
};

#ifdef __cplusplus
}
#endif

#endif /* FRINGE_COLOUR_H */
