/*
 * A small synthetic camera for the core's tests and benchmark (doubles,
 * tests only). It looks along one line of the coding direction: camera
 * pixel u covers projector coordinates [edge[u], edge[u+1]) (projector px,
 * pixel i spanning [i, i+1)), given by the caller (linear, chirped, with
 * steps; NaN = shadow, no projector light). Per pixel it integrates the
 * projector's staircase profile exactly over that footprint, after the
 * projector gamma and the colour crosstalk, blurs along the line, scales by
 * gain * albedo, adds ambient light and Gaussian noise from a deterministic
 * RNG, and quantises to 8 bits with clipping (saturation).
 * The true absolute phase of pixel u, in fringes, is the projector
 * coordinate of its centre divided by P (fringe/decode.h).
 */
#ifndef TESTS_COMMON_SYNTH_H
#define TESTS_COMMON_SYNTH_H

#include <stddef.h>
#include <stdint.h>

#include "fringe/fringe.h"

struct synth_rng {
	uint64_t s;
};
void synth_rng_seed(struct synth_rng *r, uint64_t seed);
uint64_t synth_rng_u64(struct synth_rng *r);
double synth_rng_uniform(struct synth_rng *r); /* [0, 1) */
double synth_rng_normal(struct synth_rng *r);  /* N(0, 1) */

struct synth_cam {
	double gamma;           /* projector gamma, 0 or 1 = linear */
	double crosstalk[3][3]; /* camera channel c = sum_p m[c][p] * projector p; all zero = identity */
	double gain;            /* DN at full projector value (default 180) */
	double ambient;         /* DN on every channel (default 30; set negative for 0) */
	double blur;            /* Gaussian sigma along the line, camera px (0 = none) */
	double noise;           /* Gaussian noise sigma, DN */
};

/* Linear (plus quadratic) mapping: edge[u] = offset + scale u + chirp u^2, u = 0..len. */
void synth_edges(double *edge, uint32_t len, double offset, double scale, double chirp);

/* Renders one camera line of len pixels into out (3 bytes per pixel, step
 * `step` bytes between pixels, channel order RGB or BGR by `format`).
 * profile: the projector's coding profile, RGB888, plen entries. albedo:
 * per camera pixel factor (NULL = 1). colour_override: per pixel RGB factor
 * triple (NULL = none), e.g. to paint one fringe another colour. */
void synth_line(const struct synth_cam *cam, const uint8_t *profile, uint32_t plen, const double *edge,
		const double *albedo, const double (*colour_override)[3], uint32_t len, struct synth_rng *rng,
		uint8_t *out, size_t step, uint32_t format);

/* True absolute phase (fringes) of each camera pixel: centre / P; NaN in a shadow. */
void synth_truth(const double *edge, uint32_t len, double period, double *truth);

/* Scores decoded phases against the truth. */
struct synth_score {
	uint32_t pixels;    /* pixels with a finite truth inside [0, count) fringes */
	uint32_t valid;     /* of those, flagged valid */
	uint32_t wrong;     /* valid with |error| > 0.5 fringe (a wrong order) */
	double rms_rad;     /* phase error of the valid right-order pixels, rad */
	double max_rad;
	double mean_rad;
};
void synth_score_add(struct synth_score *s, const uint32_t *phase_q16, const uint8_t *flags, const double *truth,
		     uint32_t len, size_t step, double *sum2);
void synth_score_finish(struct synth_score *s, double sum2, double sum);

#endif
