/* The 2-D order check: orders that must agree across lines (fringe/decode.h,
 * fringe_decode_check_orders).
 *
 * A line decodes its orders alone, from the colour sequence of its own
 * fringes; a patch of a few lines can find a run that fits the sequence some
 * whole fringes away (a silhouette, a colour-mixing edge) and is then wrong
 * by tens of millimetres with nothing on its own line to tell. The fringes
 * run across the lines, so on a continuous surface the absolute phase at the
 * same position of the neighbouring lines differs by a small fraction of a
 * fringe. The check counts, over the R lines on each side, the valid
 * neighbours within half a fringe (agree) and the others (disagree), and
 * drops the pixel when disagree > agree. At a true depth edge along the
 * lines, a pixel next to it has the R lines of its own side agreeing and at
 * most R disagreeing: a tie, kept. A wrong patch of at most R lines has, at
 * each of its pixels, at most R - 1 agreeing and at least R + 1 disagreeing.
 *
 * It reads only the phase plane, which it never writes, and writes the flags
 * of its own lines only: run over any split of the lines (after every line
 * of the frame is decoded) it gives the same flags.
 */
#include "internal.h"

FRINGE_API int32_t fringe_decode_check_orders(const struct fringe_decoder *dec, uint32_t line0, uint32_t line1,
					      const struct fringe_decode_out *out)
{
	const uint32_t R = FRINGE_ORDER_CHECK_RADIUS;
	const uint32_t *phase;
	uint8_t *flags;
	size_t lstep, jstep;
	uint32_t line, j, len;
	int32_t dropped = 0;

	if (!dec || !out || !out->phase_q16 || !out->flags || dec->line_len == 0 || line0 > line1 ||
	    line1 > dec->lines)
		return FRINGE_ERR_INVAL;
	if (dec->cfg.mode == FRINGE_MODE_GREY) /* wrapped phase only: no order to check */
		return 0;
	phase = out->phase_q16;
	flags = out->flags;
	len = dec->line_len;
	/* element steps between lines and along a line, in camera coordinates */
	lstep = dec->cfg.orientation == FRINGE_VERTICAL ? dec->cfg.width : 1u;
	jstep = dec->cfg.orientation == FRINGE_VERTICAL ? 1u : dec->cfg.width;
	for (line = line0; line < line1; line++) {
		uint32_t lo = line >= R ? line - R : 0u;
		uint32_t hi = line + R < dec->lines ? line + R : dec->lines - 1u; /* inclusive */

		for (j = 0; j < len; j++) {
			size_t o = (size_t)line * lstep + (size_t)j * jstep;
			uint32_t p = phase[o], l2, agree = 0, disagree = 0;

			if (!(flags[o] & FRINGE_PX_VALID))
				continue;
			for (l2 = lo; l2 <= hi; l2++) {
				uint32_t q = phase[(size_t)l2 * lstep + (size_t)j * jstep];
				int64_t d;

				if (l2 == line || q == FRINGE_PHASE_INVALID)
					continue;
				d = (int64_t)q - (int64_t)p; /* fringes, 16.16 */
				if (d > -32768 && d < 32768)
					agree++;
				else
					disagree++;
			}
			if (disagree > agree) {
				flags[o] = (uint8_t)((flags[o] & ~FRINGE_PX_VALID) | FRINGE_PX_ORDER_2D);
				dropped++;
			}
		}
	}
	return dropped;
}
