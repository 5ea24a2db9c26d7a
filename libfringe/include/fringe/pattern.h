/*
 * The projected pattern: De Bruijn colour sequences and the fringe image.
 *
 * Fringe i covers coding positions x in [i P, (i+1) P) of the projector
 * (columns for vertical fringes, rows for horizontal ones). Within a fringe,
 * with t = (x + 0.5) / P - i, the value is the raised cosine
 *     v = v_lo + (v_hi - v_lo) * (1 - cos 2 pi t) / 2,
 * troughs on the fringe boundaries and the peak in the middle; the pixel is
 * v times the fringe's colour (each colour channel 0 or 255 scaled by v/255).
 * The colour of fringe i is colors[seq[i]].
 */
#ifndef FRINGE_PATTERN_H
#define FRINGE_PATTERN_H

#include <stdbool.h>
#include "fringe/common.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FRINGE_MIN_K 2       /* colours in the alphabet */
#define FRINGE_MAX_K 6
#define FRINGE_MIN_N 2       /* window length of the De Bruijn sequence */
#define FRINGE_MAX_N 5
#define FRINGE_MAX_FRINGES 8192
#define FRINGE_MAX_WINDOWS 7776 /* 6^5: the largest k^n */

/* Fringe orientation. Vertical fringes vary along the projector's x axis. */
enum fringe_orientation {
	FRINGE_VERTICAL = 0,  /* default: stripes are columns, coding along x */
	FRINGE_HORIZONTAL = 1 /* stripes are rows, coding along y */
};

/* A De Bruijn colour sequence of order n over k symbols.
 * no_repeat selects the variant in which no two neighbours are equal (its
 * length is then k (k-1)^(n-1) + n - 1 at most). */
struct fringe_debruijn_config {
	uint8_t k;
	uint8_t n;
	bool no_repeat;
};

/* Longest linear sequence for the configuration (every window of n symbols
 * occurs at most once), or a negative FRINGE_ERR_* for an unsupported one. */
FRINGE_API int32_t fringe_debruijn_max_length(const struct fringe_debruijn_config *cfg);

/* Writes the first len symbols (each < k) of the configuration's sequence to
 * seq. Deterministic: the same configuration always gives the same sequence.
 * Returns len, FRINGE_ERR_RANGE if len exceeds fringe_debruijn_max_length(),
 * FRINGE_ERR_INVAL for a NULL pointer or len == 0. */
FRINGE_API int32_t fringe_debruijn_generate(const struct fringe_debruijn_config *cfg,
					    uint8_t *seq, uint32_t len);

/* The complete description of a projected pattern. Written beside every
 * pattern image by the host (see docs/FORMATS.md), so a frame can always be
 * decoded with the sequence it was made with, including a sequence made
 * elsewhere (set seq directly and leave k/n as its alphabet and window). */
struct fringe_pattern {
	uint32_t width;        /* projector image size, px */
	uint32_t height;
	uint32_t orientation;  /* enum fringe_orientation */
	uint32_t period_q16;   /* fringe period P in projector px, 16.16 (real-valued) */
	uint8_t k;             /* colours in use: colors[0..k-1] */
	uint8_t n;             /* window length that makes the order decodable */
	uint8_t v_lo, v_hi;    /* value range of the raised cosine, 0..255 (v_lo < v_hi) */
	uint8_t colors[FRINGE_MAX_K][3]; /* RGB of each colour code at full value (0 or 255 per channel) */
	uint32_t count;        /* number of fringes: ceil(coding length / P) */
	uint8_t seq[FRINGE_MAX_FRINGES]; /* colour code of fringe i, < k */
};

/* Pattern parameters; zero means default. */
struct fringe_pattern_config {
	uint32_t width, height;  /* required: projector size in px */
	uint32_t orientation;    /* enum fringe_orientation, default vertical */
	uint32_t period_q16;     /* default 16 px (the measured best, docs/method.md §9) */
	uint8_t k, n;            /* default k = 3, n = 4 */
	bool no_repeat;          /* default false */
	uint8_t v_lo, v_hi;      /* default 0 and 255 (both zero means default) */
	const uint8_t (*colors)[3]; /* default red, green, blue, magenta, yellow, cyan (first k) */
};

/* Fills pat from cfg with a generated De Bruijn sequence. Returns 0, or
 * FRINGE_ERR_INVAL (zero size, period < 4 px or longer than the coding
 * length, v_lo >= v_hi), FRINGE_ERR_RANGE (more fringes than the sequence can
 * address). */
FRINGE_API int fringe_pattern_init(struct fringe_pattern *pat, const struct fringe_pattern_config *cfg);

/* Checks a pattern (for one filled by hand or loaded from a file): sizes,
 * period, k, n, codes < k, count consistent with the period, and every
 * window of n codes unique. Returns 0 or FRINGE_ERR_INVAL/RANGE/CORRUPT. */
FRINGE_API int fringe_pattern_check(const struct fringe_pattern *pat);

/* The coding-direction profile: for each coding position x the RGB888 value
 * the pattern shows there, 3 * coding_length bytes (coding_length = width for
 * vertical fringes, height for horizontal). A compensated pattern is such a
 * profile with each value pre-distorted; the host computes it and hands it
 * to fringe_pattern_render_row(). Returns 0, FRINGE_ERR_INVAL (len is not the
 * coding length) or what fringe_pattern_check returns for pat. */
FRINGE_API int fringe_pattern_profile(const struct fringe_pattern *pat, uint8_t *rgb, uint32_t len);

/* Renders projector row y (RGB888, 3 * width bytes) into out. profile is
 * NULL for the ideal pattern, or a coding-direction profile as above
 * (for example a compensated one) of the pattern's coding length.
 * Returns 0, FRINGE_ERR_INVAL (y outside the pattern) or what
 * fringe_pattern_check returns for pat (a pattern filled by hand is checked:
 * a code >= k or a count beyond the sequence would read outside it). */
FRINGE_API int fringe_pattern_render_row(const struct fringe_pattern *pat, const uint8_t *profile,
					 uint32_t y, uint8_t *out);

#ifdef __cplusplus
}
#endif

#endif /* FRINGE_PATTERN_H */
