/* The 2-D order check: orders that must agree across lines (fringe/decode.h,
 * fringe_decode_check_orders).
 *
 * A line decodes its orders alone, from the colour sequence of its own
 * fringes; a patch of a few lines can find a run that fits the sequence some
 * whole fringes away (a silhouette, a colour-mixing edge) and is then wrong
 * by tens of millimetres with nothing on its own line to tell. The fringes
 * run across the lines, so on a continuous surface the absolute phase at the
 * same position of the neighbouring lines changes by a small fraction of a
 * fringe from one line to the next. The check walks, from the pixel, the R
 * lines on each side: a valid neighbour within FRINGE__ORDER_STEP_Q16 (1/4 fringe) of
 * the last one that agreed on that side (the pixel itself to start with)
 * agrees and carries the walk on, any other valid one disagrees; invalid
 * ones are stepped over. The pixel is dropped when disagree > agree, or when
 * fewer than AGREE_MIN neighbours agree. At a true depth edge along the
 * lines, a pixel next to it has the R lines of its own side agreeing and at
 * most R disagreeing: a tie, kept. A wrong patch of at most R lines has, at
 * each of its pixels, at most R - 1 agreeing and at least R + 1 disagreeing.
 * The step (rather than half a fringe from the pixel's own phase) keeps a
 * patch at a silhouette that carries the order of the surface behind, a
 * fraction of a fringe off it, from counting that surface as support: the
 * phase jumps there by more than a continuous surface steps (the harder
 * head's steepest right steps are 0.16 fringe, sphere limbs). A pixel that
 * few valid lines surround (a sliver between shadows) has nothing to
 * confirm its order and is dropped too.
 *
 * It reads only the phase plane, which it never writes, and writes the flags
 * (and the confidence) of its own lines only: run over any split of the
 * lines (after every line of the frame is decoded) it gives the same output.
 *
 * The confidence of a pixel still valid is the weakest of what its order
 * rests on, each scaled to 0..255: the share of its 2R neighbours that
 * confirm it, its modulation against 4 * modulation_min, and the length of
 * the stretch of its line it lies on (valid pixels whose phase runs on
 * without a jump of half a fringe), against the 2n fringes of an anchored
 * run. A wrong order that survived the check has few neighbours to confirm
 * it or lies on a short stretch.
 */
#include "internal.h"

/* Positions per chunk: the counts live on the stack; the votes are a row
 * kernel (SIMD for the default orientation, where positions are contiguous). */
#define CHUNK 256u

static uint8_t share_u8(uint32_t x, uint32_t full)
{
	return (uint8_t)(x >= full ? 255u : x * 255u / full);
}

/* The confidence of one line, given the agreement share already written to
 * conf for its valid pixels (0 elsewhere): the minimum with the modulation
 * and the stretch lengths. */
static void line_confidence(const struct fringe_decoder *dec, const uint32_t *phase, const uint8_t *flags,
			    const uint8_t *mod, uint8_t *conf, size_t jstep)
{
	const uint32_t len = dec->line_len, mod_full = 4u * dec->cfg.modulation_min;
	const uint32_t run_full = 2u * dec->cfg.pattern->n * 65536u; /* 2n fringes, 16.16 */
	uint32_t a = 0, b, j;

	while (a < len) {
		if (!(flags[a * jstep] & FRINGE_PX_VALID)) {
			conf[a * jstep] = 0;
			a++;
			continue;
		}
		for (b = a + 1; b < len && (flags[b * jstep] & FRINGE_PX_VALID) &&
				phase[b * jstep] - phase[(b - 1) * jstep] + 32767u < 65535u;
		     b++)
			;
		{
			uint32_t p0 = phase[a * jstep], p1 = phase[(b - 1) * jstep]; /* the stretch's phase span */
			uint8_t s = share_u8(p1 > p0 ? p1 - p0 : 0u, run_full);

			for (j = a; j < b; j++) {
				uint8_t c = conf[j * jstep];

				if (mod && share_u8(mod[j * jstep], mod_full) < c)
					c = share_u8(mod[j * jstep], mod_full);
				c = s < c ? s : c;
				conf[j * jstep] = c ? c : 1u; /* valid: at least 1 */
			}
		}
		a = b;
	}
}

/* The fewest confirming neighbours a valid pixel needs (of the 2R): a
 * third. A patch decoded whole fringes off that the lines around it cannot
 * contradict (they are invalid: a shadow, the mixed pixels of a silhouette)
 * cannot confirm it either. */
#define AGREE_MIN 4u

/* One neighbour q on a side's walk away from the pixel: it confirms the
 * order when it lies within FRINGE__ORDER_STEP_Q16 of the last confirming
 * pixel of that side (ref, which it then becomes), else it contradicts it if
 * valid. Phases are below 2^31, so the difference cannot wrap into the
 * window; an invalid q (0xFFFFFFFF) falls outside it. */
static inline void step_one(uint32_t q, uint32_t *ref, uint8_t *agree, uint8_t *disagree)
{
	uint32_t near = q - *ref + (FRINGE__ORDER_STEP_Q16 - 1u) < 2u * FRINGE__ORDER_STEP_Q16 - 1u;

	*agree = (uint8_t)(*agree + near);
	*disagree = (uint8_t)(*disagree + ((q != FRINGE_PHASE_INVALID) & !near));
	*ref = near ? q : *ref;
}

void fringe__order_votes_c(const uint32_t *own, const uint32_t *const *nb, uint32_t nnb, uint32_t nfirst,
			   size_t step, uint32_t j0, uint32_t j1, uint8_t *agree, uint8_t *disagree)
{
	uint32_t ref[CHUNK], b, i, j;

	memset(agree + j0, 0, j1 - j0);
	memset(disagree + j0, 0, j1 - j0);
	for (b = j0; b < j1; b += CHUNK) {
		uint32_t m = FRINGE__MIN(CHUNK, j1 - b);

		for (i = 0; i < nnb; i++) {
			const uint32_t *q = nb[i] + (size_t)b * step;

			if (i == 0 || i == nfirst) /* each side's walk starts at the pixel */
				for (j = 0; j < m; j++)
					ref[j] = own[(size_t)(b + j) * step];
			if (step == 1) /* contiguous: the compiler vectorises this loop */
				for (j = 0; j < m; j++)
					step_one(q[j], &ref[j], agree + b + j, disagree + b + j);
			else
				for (j = 0; j < m; j++)
					step_one(q[j * step], &ref[j], agree + b + j, disagree + b + j);
		}
	}
}

FRINGE_API int32_t fringe_decode_check_orders(const struct fringe_decoder *dec, uint32_t line0, uint32_t line1,
					      const struct fringe_decode_out *out)
{
	const uint32_t R = FRINGE_ORDER_CHECK_RADIUS;
	const struct fringe__kernels *k;
	const uint32_t *phase;
	uint8_t *flags, share[2u * FRINGE_ORDER_CHECK_RADIUS + 1u];
	size_t lstep, jstep;
	uint32_t line, len, i;
	int32_t dropped = 0;

	if (!dec || !out || !out->phase_q16 || !out->flags || dec->line_len == 0 || line0 > line1 ||
	    line1 > dec->lines)
		return FRINGE_ERR_INVAL;
	if (dec->cfg.mode == FRINGE_MODE_GREY) /* wrapped phase only: no order to check */
		return 0;
	k = fringe__kernels_of(dec->cfg.simd);
	phase = out->phase_q16;
	flags = out->flags;
	len = dec->line_len;
	for (i = 0; i <= 2u * R; i++)
		share[i] = share_u8(i, 2u * R);
	/* element steps between lines and along a line, in camera coordinates */
	lstep = dec->cfg.orientation == FRINGE_VERTICAL ? dec->cfg.width : 1u;
	jstep = dec->cfg.orientation == FRINGE_VERTICAL ? 1u : dec->cfg.width;
	for (line = line0; line < line1; line++) {
		uint32_t lo = line >= R ? line - R : 0u;
		uint32_t hi = line + R < dec->lines ? line + R : dec->lines - 1u; /* inclusive */
		uint32_t c0;

		for (c0 = 0; c0 < len; c0 += CHUNK) {
			uint32_t n = FRINGE__MIN(CHUNK, len - c0), j, l2, nnb = 0, nfirst;
			uint8_t agree[CHUNK], disagree[CHUNK];
			const uint32_t *nb[2u * FRINGE_ORDER_CHECK_RADIUS];

			/* each side walked outward from the line: above, then below */
			for (l2 = line; l2-- > lo;)
				nb[nnb++] = phase + (size_t)l2 * lstep + (size_t)c0 * jstep;
			nfirst = nnb;
			for (l2 = line + 1u; l2 <= hi; l2++)
				nb[nnb++] = phase + (size_t)l2 * lstep + (size_t)c0 * jstep;
			k->order_votes(phase + (size_t)line * lstep + (size_t)c0 * jstep, nb, nnb, nfirst, jstep, 0, n,
				       agree, disagree);
			{
				uint8_t *fl = flags + (size_t)line * lstep + (size_t)c0 * jstep;
				uint8_t *cf = out->confidence ? out->confidence + (size_t)line * lstep + (size_t)c0 * jstep
							      : NULL;

				for (j = 0; j < n; j++) {
					uint8_t f = fl[j * jstep];

					if ((f & FRINGE_PX_VALID) && (disagree[j] > agree[j] || agree[j] < AGREE_MIN)) {
						f = (uint8_t)((f & ~FRINGE_PX_VALID) | FRINGE_PX_ORDER_2D);
						fl[j * jstep] = f;
						dropped++;
					}
					if (cf)
						cf[j * jstep] = (f & FRINGE_PX_VALID) ? share[agree[j]] : 0u;
				}
			}
		}
		if (out->confidence)
			line_confidence(dec, phase + (size_t)line * lstep, flags + (size_t)line * lstep,
					out->quality ? out->quality + (size_t)line * lstep : NULL,
					out->confidence + (size_t)line * lstep, jstep);
	}
	return dropped;
}
