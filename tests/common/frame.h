/* Synthetic frames and decode harness shared by the core's suites and the
 * benchmark (tests only; uses the heap freely). */
#ifndef TESTS_COMMON_FRAME_H
#define TESTS_COMMON_FRAME_H

#include "common/synth.h"

struct frame {
	uint32_t width, height, stride, format;
	uint8_t *data;  /* stride * height */
	double *truth;  /* width * height, fringes, NaN where unknown */
};

/* Per-row damage hook: may rewrite edges (len + 1), albedo and colour
 * override (both len, preset to 1). */
typedef void (*frame_damage_fn)(uint32_t row, uint32_t len, double *edge, double *albedo, double (*ov)[3],
				void *user);

struct frame_spec {
	const struct fringe_pattern *pat;
	struct synth_cam cam;
	uint32_t width, height, format; /* format RGB888 (default) or BGR888 */
	uint32_t stride_pad;            /* extra bytes per row */
	double scale;                   /* projector px per camera px (default 0.8) */
	double offset;                  /* projector px at camera pixel 0 (default 3.3) */
	double chirp;                   /* quadratic term per px^2 */
	double row_shift;               /* extra offset per row, projector px (default 0.0137) */
	uint64_t seed;
	frame_damage_fn damage;
	void *user;
};

/* Renders a vertical-fringe frame (the camera's rows are the coding lines). */
void frame_make(struct frame *f, const struct frame_spec *spec);
void frame_free(struct frame *f);

/* Output planes with guard bytes after each (checked by frame_out_check). */
struct frame_out {
	struct fringe_decode_out o;
	size_t n;
};
void frame_out_alloc(struct frame_out *fo, size_t pixels);
int frame_out_guards_ok(const struct frame_out *fo); /* 1 when no guard byte changed */
void frame_out_free(struct frame_out *fo);

/* Decodes the whole frame with one call (and a guarded workspace); returns
 * the library's result, or -1000 on a workspace overrun. */
int32_t frame_decode(const struct fringe_decoder *dec, const struct frame *f, struct frame_out *fo);

/* Scores the whole frame (rows [y0, y1)). */
void frame_score(const struct frame *f, const struct frame_out *fo, uint32_t y0, uint32_t y1, struct synth_score *s);

/* A decoder config for a frame made by frame_make with this spec. */
void frame_decode_config(const struct frame_spec *spec, struct fringe_decode_config *cfg);

#endif
