/*
 * Fringe analysis: one camera frame of De Bruijn colour-coded fringes to
 * absolute phase, validity and quality (docs/method.md §3).
 *
 * A "line" is a run of pixels along the coding direction: a camera row when
 * the fringes cross the rows (cfg.orientation == FRINGE_VERTICAL, the
 * default), a camera column otherwise. Each line is decoded on its own:
 *   HSV -> low-pass V -> extrema with hysteresis and sub-pixel location ->
 *   extrema normalisation N -> demodulation phi = arccos(1 - 2N) (rising or
 *   falling from the bounding extrema) -> fringe segmentation between troughs
 *   -> colour vote per fringe -> whole-line consistent order decode ->
 *   absolute phase.
 *
 * Use:
 *   struct fringe_decode_config cfg = {0};   (set pattern, width, height, period)
 *   struct fringe_decoder dec;
 *   fringe_decoder_init(&dec, &cfg);
 *   size_t ws = fringe_decode_workspace_size(&dec);   (per thread)
 *   fringe_decode_lines(&dec, &img, 0, n_lines, work, ws, &out);
 * The decoder is read-only after init and can be shared by threads; each
 * thread passes its own workspace and its own line range (any split gives the
 * same output as one call over all lines).
 */
#ifndef FRINGE_DECODE_H
#define FRINGE_DECODE_H

#include <stdbool.h>
#include "fringe/colour.h"
#include "fringe/common.h"
#include "fringe/hsv.h"
#include "fringe/pattern.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Demodulation of the normalised intensity N into the wrapped phase. */
enum fringe_demod {
	FRINGE_DEMOD_DEFAULT = 0, /* the library's best measured method (see src/demod.c) */
	FRINGE_DEMOD_ACOS = 1,    /* the thesis: plain arccos(1 - 2N) everywhere */
	FRINGE_DEMOD_EXTREMA = 2, /* arccos, but near an extremum the phase is interpolated from the
				     extremum's known phase at its sub-pixel position */
	FRINGE_DEMOD_LINEAR = 3,  /* phase linear in position between the bounding extrema (gamma-immune on planes) */
	FRINGE_DEMOD_THESIS = 4   /* the thesis exactly: plain arccos with the extremum values read off the filtered
				     samples (parabola vertex); ACOS fits each extremum's value by a sinusoid of the
				     known period (measured in src/demod.c: never worse, 7 % lower RMS on a
				     noiseless plane, equal from 1 DN of noise) */
};

enum fringe_mode {
	FRINGE_MODE_COLOUR = 0, /* De Bruijn colour fringes: absolute phase */
	FRINGE_MODE_GREY = 1    /* a plain sinusoidal fringe image: wrapped phase and quality only */
};

/* Entries of the optional wrapped-phase correction table. */
#define FRINGE_PHASE_CORR_SIZE 256

/* Largest frame side (px) the decoder and the period estimate accept, so
 * that every workspace size and row offset fits 32-bit arithmetic. */
#define FRINGE_MAX_SIDE 65536u

/* Decoder parameters; zero means default. */
struct fringe_decode_config {
	const struct fringe_pattern *pattern; /* required in colour mode; borrowed for the decoder's life */
	uint32_t mode;          /* enum fringe_mode */
	uint32_t width, height; /* required: camera frame size, px (1..FRINGE_MAX_SIDE) */
	uint32_t orientation;   /* coding direction in the camera image (enum fringe_orientation) */
	uint32_t period_q16;    /* required: fringe period seen by the camera, camera px, 16.16
				   (measure it on the reference plane, fringe_estimate_period()) */
	uint32_t demod;         /* enum fringe_demod */
	uint32_t sigma_q16;     /* Gaussian low-pass sigma as a fraction of the period, 16.16;
				   default 0.12 (docs/method.md §9); clamped so the kernel fits */
	uint8_t prominence_u8;  /* hysteresis: an extremum must stand this far above/below its
				   neighbours in filtered V (DN); default 8 */
	uint8_t modulation_min; /* minimum U - L (DN) of a valid pixel; default 16 */
	uint8_t saturation_max; /* a raw channel at or above this is saturated; default 254 */
	uint8_t edge_guard;     /* fringes dropped on each side of an order jump (0 = default 1;
				   set FRINGE_EDGE_GUARD_OFF for none) */
	uint8_t keep_line_ends; /* 1: pixels beyond the first or last extremum of a line (a partial
				   fringe whose phase is extrapolated from one extremum) stay valid, as
				   in the thesis; 0 (default): flagged FRINGE_PX_LINE_END, not valid */
	struct fringe_classify_config classify; /* hue centres; k defaults to the pattern's k */
	const int16_t *phase_corr_turn16; /* optional: FRINGE_PHASE_CORR_SIZE entries, correction added
					     to the wrapped phase, indexed by wrapped phase >> 8 and
					     linearly interpolated; borrowed */
	uint32_t simd;          /* enum fringe_simd: the per-pixel path (default AUTO, the best this CPU
				   has); the host's FRINGE_SIMD=c sets FRINGE_SIMD_C */
	struct fringe_colour_config colour; /* surface colour stage (fringe/colour.h); off by default */
};

#define FRINGE_EDGE_GUARD_OFF 0xFF

/* Per-pixel flags. */
enum fringe_px_flag {
	FRINGE_PX_VALID = 1 << 0,     /* phase (and height) can be trusted */
	FRINGE_PX_DARK = 1 << 1,      /* modulation below modulation_min: shadow, dark surface */
	FRINGE_PX_SATURATED = 1 << 2, /* a raw channel at saturation_max */
	FRINGE_PX_NO_ORDER = 1 << 3,  /* fringe order could not be decoded consistently */
	FRINGE_PX_EDGE = 1 << 4,      /* dropped beside an order jump (depth edge) or a partial fringe */
	FRINGE_PX_RANGE = 1 << 5,     /* height off the model's table or outside the measurement volume (height.h) */
	FRINGE_PX_ORDER_2D = 1 << 6,  /* order disagrees with the lines around it (fringe_decode_check_orders) */
	FRINGE_PX_LINE_END = 1 << 7   /* beyond the first or last extremum of its line: extrapolated (see
					 cfg.keep_line_ends) */
};

/* Absolute phase: fringes in 16.16, fringe order K in the high 16 bits and
 * the wrapped phase (turn16, 0 at the trough that starts the fringe, 32768 at
 * its peak) in the low 16; projector coding position = phase * P - 0.5. */
#define FRINGE_PHASE_INVALID 0xFFFFFFFFu
#define FRINGE_ORDER_UNKNOWN 0xFFFFu

/* Evidence behind the orders of a decode, in fringes summed over lines (a
 * fringe crossing 100 lines counts 100). fringe_decode_lines() adds to it and
 * never resets it, so counters summed over any split of the lines give the
 * frame's; give each thread its own. */
#define FRINGE_WIDTH_BINS 64
struct fringe_decode_stats {
	uint64_t fringes;  /* fringes found (complete, partial and cut ones) */
	uint64_t proven;   /* of them, with a proven order */
	uint64_t anchored; /* of those, in a run of at least 2n consecutive fringes that follow the
			      sequence; in a frame of another sequence almost none are */
	uint64_t width_hist[FRINGE_WIDTH_BINS]; /* complete, modulated fringes by width (trough to
						   trough): bin b counts widths in [b, b + 1) / 32 of the
						   configured period, the last bin every wider one */
};

/* Output planes: each width * height elements, row-major in camera
 * coordinates (whatever the orientation); only the lines decoded are
 * written. Every pointer may be NULL if that plane is not wanted.
 * In grey mode phase_q16 holds the wrapped phase (order 0, so < 65536)
 * where the pixel is valid, order is FRINGE_ORDER_UNKNOWN and code is
 * FRINGE_CODE_UNKNOWN. */
struct fringe_decode_out {
	uint32_t *phase_q16;       /* absolute phase (colour mode), FRINGE_PHASE_INVALID where invalid
				      (a pixel fringe_decode_check_orders() drops keeps its phase) */
	uint8_t *flags;            /* enum fringe_px_flag */
	uint8_t *quality;          /* modulation U - L of the bounding extrema, DN */
	/* Stage planes, for reports and debugging: */
	uint8_t *code;             /* hue code per pixel, FRINGE_CODE_UNKNOWN where unclassified */
	uint16_t *norm_q15;        /* normalised intensity N */
	uint16_t *wrapped_turn16;  /* wrapped phase phi */
	uint16_t *order;           /* fringe order K, FRINGE_ORDER_UNKNOWN where undecoded */
	struct fringe_decode_stats *stats; /* optional, added to (see above); not touched in grey mode */
	uint8_t *confidence;       /* written by fringe_decode_check_orders(): what a valid pixel's order
				      rests on, 1 (little) .. 255, the weakest of its neighbours'
				      agreement, its modulation and its stretch of line (src/consistency.c);
				      0 where not valid; colour mode only: not written in grey mode */
	uint8_t *surface_rgb;      /* 3 bytes (R, G, B) per pixel: the surface colour estimate of the
				      colour stage (fringe/colour.h), DN under white light of the
				      pattern's peak; colour mode only, with the stage on or off
				      (off: the estimate alone, 75 instructions per pixel on a grey
				      1280 x 960 frame, 84 on the coloured demo scene; on: the lifted
				      lines' decode too) */
};

/* Filter taps at most (the kernel covers +- 3 sigma). */
#define FRINGE_MAX_TAPS 63

/* Hue bins of the decoder's colour look-up (64 turn16 each). */
#define FRINGE_HUE_BINS 1024

/* Decoder state: private fields, filled by fringe_decoder_init(). */
struct fringe_decoder {
	struct fringe_decode_config cfg;
	uint32_t line_len;                     /* pixels per line */
	uint32_t lines;                        /* lines per frame */
	uint32_t taps;                         /* odd kernel length */
	uint16_t kernel_q15[FRINGE_MAX_TAPS];  /* Gaussian taps, sum 32768 */
	uint32_t windows;                      /* k^n */
	uint16_t window_pos[FRINGE_MAX_WINDOWS]; /* window code (base-k number) -> fringe index, or 0xFFFF */
	uint8_t hue_code[FRINGE_HUE_BINS];     /* hue >> 6 -> the code of every hue in the bin, or 0xFE
						  where a class boundary crosses it (classified exactly) */
	struct fringe_colour_stage colour;     /* the colour stage, resolved */
};

/* Validates cfg and prepares dec; dec->cfg then holds cfg with every
 * default resolved (demod names the method FRINGE_DEMOD_DEFAULT chose,
 * classify the hue centres in use). Returns 0, FRINGE_ERR_INVAL (a missing or
 * absurd parameter), FRINGE_ERR_RANGE (pattern not decodable: k, n or a
 * repeated window) or FRINGE_ERR_CORRUPT (fringe_pattern_check fails). */
FRINGE_API int fringe_decoder_init(struct fringe_decoder *dec, const struct fringe_decode_config *cfg);

/* Bytes of workspace one thread needs for fringe_decode_lines(). */
FRINGE_API size_t fringe_decode_workspace_size(const struct fringe_decoder *dec);

/* Decodes lines [line0, line1) of img (which must match the configured size;
 * RGB888 or BGR888, or GREY8 in grey mode). work must hold
 * fringe_decode_workspace_size() bytes, aligned to 8. Returns the number of
 * valid pixels written, or FRINGE_ERR_INVAL / FRINGE_ERR_NOMEM /
 * FRINGE_ERR_FORMAT. A frame without fringes is not an error here: its
 * pixels are flagged invalid and 0 is returned. */
FRINGE_API int32_t fringe_decode_lines(const struct fringe_decoder *dec, const struct fringe_image *img,
				       uint32_t line0, uint32_t line1, void *work, size_t work_size,
				       const struct fringe_decode_out *out);

/* Judges a whole frame's stats (colour mode). A run of n fringes matching the
 * sequence proves an order only if the frame shows this pattern: a frame of
 * another sequence, with red and blue swapped or mirrored, still matches most
 * windows of n somewhere, but rarely a run of 2n. Returns FRINGE_ERR_MISMATCH
 * when fewer than half the proven fringes are anchored (then no height of
 * the frame can be trusted), else 0 (also when nothing is proven: the count
 * fringe_decode_lines() returns tells that). Lines must show at least 2n
 * complete fringes for a frame to pass. */
FRINGE_API int fringe_decode_check(const struct fringe_decode_stats *stats);

/* The fringe period the frame shows (camera px, 16.16): the median width of
 * its complete fringes, from stats->width_hist (to about 1/32 of the
 * configured period). A frame of another pattern, or one the calibration
 * does not fit, shows another period than dec->cfg.period_q16; heights
 * within a scanner's range change it by a few per cent. Returns 0, or
 * FRINGE_ERR_NOFRINGE when the frame has fewer complete fringes than lines
 * (too few to tell), FRINGE_ERR_INVAL for a NULL pointer. */
FRINGE_API int fringe_decode_period(const struct fringe_decoder *dec, const struct fringe_decode_stats *stats,
				    uint32_t *period_q16);

/* Lines on each side that fringe_decode_check_orders() reads. */
#define FRINGE_ORDER_CHECK_RADIUS 6

/* The 2-D order check (colour mode), a second pass once every line of the
 * frame is decoded (at least lines [line0 - R, line1 + R), R =
 * FRINGE_ORDER_CHECK_RADIUS, clipped to the frame). The fringes run across
 * the lines, so on a continuous surface a pixel's absolute phase steps by a
 * small fraction of a fringe from line to line; walking the R lines on
 * either side, a valid pixel within 1/4 fringe of the last confirming one
 * (the pixel itself first) confirms it, any other valid one contradicts it.
 * A pixel that more of them contradict than confirm (a patch of at most R
 * lines decoded whole fringes off, or one a fraction of a fringe off the
 * surface behind a silhouette), or that fewer than 4 confirm, loses
 * FRINGE_PX_VALID and gets FRINGE_PX_ORDER_2D. A pixel beside a depth edge
 * along the lines ties and is kept. Reads out->phase_q16 (never written
 * here: a dropped pixel keeps its decoded phase, its flags say it is not
 * valid) and writes out->flags (and out->confidence, if not NULL) of lines
 * [line0, line1) only, so bands on threads give the same output for any split. Returns the number of pixels
 * dropped (0 in grey mode), or FRINGE_ERR_INVAL. */
FRINGE_API int32_t fringe_decode_check_orders(const struct fringe_decoder *dec, uint32_t line0, uint32_t line1,
					      const struct fringe_decode_out *out);

/* Estimates the fringe period along the coding direction (camera px, 16.16)
 * from the spacing of the troughs of V over every line of img, as the median
 * over lines. For the reference plane at calibration. A line counts when it
 * shows at least 4 fringes of regular spacing (the middle half of its
 * spacings within 2/3 .. 3/2 of their median). Returns 0, or
 * FRINGE_ERR_NOFRINGE when fewer than a quarter of the lines count (a guess
 * from a few lines of noise or texture is no estimate), FRINGE_ERR_INVAL for
 * a side above FRINGE_MAX_SIDE. work as for decoding: at least
 * fringe_estimate_period_workspace_size(line length) (0 for a line length of
 * 0 or above FRINGE_MAX_SIDE). */
FRINGE_API size_t fringe_estimate_period_workspace_size(uint32_t line_len);
FRINGE_API int fringe_estimate_period(const struct fringe_image *img, uint32_t orientation,
				      void *work, size_t work_size, uint32_t *period_q16);

/* What an estimate rests on: lines that counted, of lines_seen, and the
 * troughs on them. */
struct fringe_period_info {
	uint32_t lines, lines_seen;
	uint64_t troughs;
};
/* The same, filling *info (if not NULL) on success and on FRINGE_ERR_NOFRINGE. */
FRINGE_API int fringe_estimate_period_info(const struct fringe_image *img, uint32_t orientation, void *work,
					   size_t work_size, uint32_t *period_q16, struct fringe_period_info *info);

#ifdef __cplusplus
}
#endif

#endif /* FRINGE_DECODE_H */
