#define _POSIX_C_SOURCE 200809L
#include "common/frame.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define GUARD 64
#define GUARD_BYTE 0xA5

void frame_make(struct frame *f, const struct frame_spec *spec)
{
	const struct fringe_pattern *pat = spec->pat;
	uint32_t W = spec->width, H = spec->height, y, u, plen = pat->width;
	uint8_t *profile = malloc(3u * plen);
	double *edge = malloc((W + 1) * sizeof(double)), *albedo = malloc(W * sizeof(double));
	double (*ov)[3] = malloc(W * sizeof(*ov));
	double scale = spec->scale ? spec->scale : 0.8, offset = spec->offset ? spec->offset : 3.3;
	double shift = spec->row_shift ? spec->row_shift : 0.0137, period = pat->period_q16 / 65536.0;
	struct synth_rng rng;

	fringe_pattern_profile(pat, profile, plen);
	f->width = W;
	f->height = H;
	f->format = spec->format ? spec->format : FRINGE_FMT_RGB888;
	f->stride = 3 * W + spec->stride_pad;
	f->data = calloc((size_t)f->stride * H, 1);
	f->truth = malloc((size_t)W * H * sizeof(double));
	synth_rng_seed(&rng, spec->seed ? spec->seed : 12345);
	for (y = 0; y < H; y++) {
		synth_edges(edge, W, offset + shift * y, scale, spec->chirp);
		for (u = 0; u < W; u++) {
			albedo[u] = 1;
			ov[u][0] = ov[u][1] = ov[u][2] = 1;
		}
		if (spec->damage)
			spec->damage(y, W, edge, albedo, ov, spec->user);
		synth_line(&spec->cam, profile, plen, edge, albedo, (const double(*)[3])ov, W, &rng,
			   f->data + (size_t)y * f->stride, 3, f->format);
		synth_truth(edge, W, period, f->truth + (size_t)y * W);
		for (u = 0; u < W; u++) {
			double t = f->truth[(size_t)y * W + u];

			if (!(t >= 0 && t < pat->count))
				f->truth[(size_t)y * W + u] = NAN;
		}
	}
	free(profile);
	free(edge);
	free(albedo);
	free(ov);
}

void frame_free(struct frame *f)
{
	free(f->data);
	free(f->truth);
	f->data = NULL;
	f->truth = NULL;
}

static void *guarded(size_t bytes)
{
	uint8_t *p = malloc(bytes + GUARD);

	memset(p, 0x5A, bytes);
	memset(p + bytes, GUARD_BYTE, GUARD);
	return p;
}

static int guard_ok(const void *p, size_t bytes)
{
	const uint8_t *g = (const uint8_t *)p + bytes;
	int i;

	if (!p)
		return 1;
	for (i = 0; i < GUARD; i++)
		if (g[i] != GUARD_BYTE)
			return 0;
	return 1;
}

void frame_out_alloc(struct frame_out *fo, size_t n)
{
	memset(fo, 0, sizeof(*fo));
	fo->n = n;
	fo->o.phase_q16 = guarded(4 * n);
	fo->o.flags = guarded(n);
	fo->o.quality = guarded(n);
	fo->o.code = guarded(n);
	fo->o.norm_q15 = guarded(2 * n);
	fo->o.wrapped_turn16 = guarded(2 * n);
	fo->o.order = guarded(2 * n);
}

int frame_out_guards_ok(const struct frame_out *fo)
{
	size_t n = fo->n;

	return guard_ok(fo->o.phase_q16, 4 * n) && guard_ok(fo->o.flags, n) && guard_ok(fo->o.quality, n) &&
	       guard_ok(fo->o.code, n) && guard_ok(fo->o.norm_q15, 2 * n) && guard_ok(fo->o.wrapped_turn16, 2 * n) &&
	       guard_ok(fo->o.order, 2 * n);
}

void frame_out_free(struct frame_out *fo)
{
	free(fo->o.phase_q16);
	free(fo->o.flags);
	free(fo->o.quality);
	free(fo->o.code);
	free(fo->o.norm_q15);
	free(fo->o.wrapped_turn16);
	free(fo->o.order);
	memset(fo, 0, sizeof(*fo));
}

int32_t frame_decode(const struct fringe_decoder *dec, const struct frame *f, struct frame_out *fo)
{
	struct fringe_image img = {f->data, f->width, f->height, f->stride, f->format};
	size_t ws = fringe_decode_workspace_size(dec);
	uint64_t *work = malloc(ws + GUARD + 8);
	int32_t r;

	memset((uint8_t *)work + ws, GUARD_BYTE, GUARD);
	r = fringe_decode_lines(dec, &img, 0, dec->lines, work, ws, &fo->o);
	if (!guard_ok(work, ws))
		r = -1000;
	free(work);
	return r;
}

void frame_score(const struct frame *f, const struct frame_out *fo, uint32_t y0, uint32_t y1, struct synth_score *s)
{
	double sum2 = 0;
	uint32_t y;

	memset(s, 0, sizeof(*s));
	for (y = y0; y < y1; y++) {
		size_t o = (size_t)y * f->width;

		synth_score_add(s, fo->o.phase_q16 + o, fo->o.flags + o, f->truth + o, f->width, 1, &sum2);
	}
	synth_score_finish(s, sum2, 0);
}

void frame_decode_config(const struct frame_spec *spec, struct fringe_decode_config *cfg)
{
	double scale = spec->scale ? spec->scale : 0.8;

	memset(cfg, 0, sizeof(*cfg));
	cfg->pattern = spec->pat;
	cfg->width = spec->width;
	cfg->height = spec->height;
	cfg->period_q16 = (uint32_t)(spec->pat->period_q16 / scale + 0.5);
}
