/*
 * Fuzz target: the frame decoder and the period estimate on arbitrary bytes.
 *
 * Input layout: a 16-byte header chooses the frame and the decoder
 * configuration (all bounded so one input runs in well under a millisecond
 * per line), the rest are the pixels (repeated to fill the frame):
 *   [0] width - 1 (1..256)      [1] height - 1 (1..64, low 6 bits)
 *   [2] stride padding (0..15) and format (bits 4..5: RGB, BGR, GREY, 0 = invalid)
 *   [3] mode (bit 0), orientation (bit 1), demod (bits 2..3), edge guard off (bit 4)
 *   [4..5] decoder period, camera px 8.8 (2..255 px and beyond the line)
 *   [6] sigma fraction /256      [7] prominence  [8] modulation_min  [9] saturation_max
 *   [10] pattern k (2..7)  [11] pattern n (2..6)  [12..13] pattern period 8.8
 *   [14] line split point (as a fraction of the lines)  [15] phase correction seed
 * Every buffer is allocated at its exact size so AddressSanitizer sees any
 * write past an output plane, the workspace or a read past the frame.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fringe/fringe.h"
#include "fuzz_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static struct fringe_pattern pat;
static struct fringe_decoder dec;

static void *xmalloc(size_t n)
{
	void *p = malloc(n ? n : 1);
	if (!p)
		FUZZ_FAIL("if (!p)");
	return p;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static const uint32_t formats[4] = {0, FRINGE_FMT_RGB888, FRINGE_FMT_BGR888, FRINGE_FMT_GREY8};
	struct fringe_pattern_config pc;
	struct fringe_decode_config cfg;
	struct fringe_image img;
	struct fringe_decode_out out;
	struct fringe_decode_stats split_stats, whole_stats;
	int16_t corr[FRINGE_PHASE_CORR_SIZE];
	uint32_t w, h, bpp, stride, fmt, npx, split, period_q16 = 0;
	const uint8_t *px;
	size_t npx_bytes, ws, i, frame_bytes;
	uint8_t *frame;
	void *work;
	int r;

	if (size < 16)
		return 0;
	w = 1u + data[0];
	h = 1u + (data[1] & 63u);
	fmt = formats[(data[2] >> 4) & 3u];
	bpp = fmt == FRINGE_FMT_GREY8 ? 1u : 3u;
	stride = w * bpp + (data[2] & 15u);
	px = data + 16;
	npx_bytes = size - 16;

	/* The frame: exactly stride * h bytes, filled from the input. */
	frame_bytes = (size_t)stride * h;
	frame = xmalloc(frame_bytes);
	for (i = 0; i < frame_bytes; i++)
		frame[i] = npx_bytes ? px[i % npx_bytes] : (uint8_t)i;
	img.data = frame;
	img.width = w;
	img.height = h;
	img.stride = stride;
	img.format = fmt;

	/* The period estimate, in both orientations. */
	for (i = 0; i < 2; i++) {
		uint32_t len = i ? h : w;
		size_t pws = fringe_estimate_period_workspace_size(len);
		void *pw = xmalloc(pws);
		r = fringe_estimate_period(&img, (uint32_t)i, pw, pws, &period_q16);
		if (r != 0 && r != FRINGE_ERR_NOFRINGE && r != FRINGE_ERR_FORMAT)
			FUZZ_FAIL("if (r != 0 && r != FRINGE_ERR_NOFRINGE && r != FRINGE_ERR_FORMAT)");
		if (r == 0 && (period_q16 >> 16) > len)
			FUZZ_FAIL("a period longer than the line cannot have been measured");
		free(pw);
	}

	/* A pattern from the header (it may be refused: then the decoder must refuse too). */
	memset(&pc, 0, sizeof pc);
	pc.width = 64u + 8u * data[12];
	pc.height = 48u + 4u * data[13];
	pc.orientation = (data[3] >> 1) & 1u;
	pc.period_q16 = ((uint32_t)data[12] << 8 | data[13]) << 8;
	pc.k = (uint8_t)(2u + data[10] % 6u);
	pc.n = (uint8_t)(2u + data[11] % 5u);
	pc.no_repeat = data[11] & 0x80;
	r = fringe_pattern_init(&pat, &pc);
	if (r < 0)
		memset(&pat, 0, sizeof pat);

	memset(&cfg, 0, sizeof cfg);
	cfg.pattern = &pat;
	cfg.mode = data[3] & 1u;
	cfg.width = w;
	cfg.height = h;
	cfg.orientation = (data[3] >> 1) & 1u;
	cfg.period_q16 = ((uint32_t)data[4] << 8 | data[5]) << 8;
	cfg.demod = (data[3] & 32u) ? FRINGE_DEMOD_THESIS : (data[3] >> 2) & 3u;
	cfg.sigma_q16 = (uint32_t)data[6] << 8;
	cfg.prominence_u8 = data[7];
	cfg.modulation_min = data[8];
	cfg.saturation_max = data[9];
	cfg.edge_guard = (data[3] & 16u) ? FRINGE_EDGE_GUARD_OFF : 0;
	if (data[15] & 1u) {
		for (i = 0; i < FRINGE_PHASE_CORR_SIZE; i++)
			corr[i] = (int16_t)((int)(data[15] * 37u + i * 101u) % 2048 - 1024);
		cfg.phase_corr_turn16 = corr;
	}
	r = fringe_decoder_init(&dec, &cfg);
	if (r < 0) {
		free(frame);
		return 0;
	}

	npx = w * h;
	memset(&out, 0, sizeof out);
	out.phase_q16 = xmalloc(4u * npx);
	out.flags = xmalloc(npx);
	out.quality = xmalloc(npx);
	out.code = xmalloc(npx);
	out.norm_q15 = xmalloc(2u * npx);
	out.wrapped_turn16 = xmalloc(2u * npx);
	out.order = xmalloc(2u * npx);
	ws = fringe_decode_workspace_size(&dec);
	work = xmalloc(ws);
	/* Two calls over a split of the lines: any split must be accepted. */
	split = (uint32_t)(((uint64_t)data[14] * dec.lines) >> 8);
	memset(&split_stats, 0, sizeof split_stats);
	memset(&whole_stats, 0, sizeof whole_stats);
	out.stats = &split_stats;
	r = fringe_decode_lines(&dec, &img, 0, split, work, ws, &out);
	if (r >= 0) {
		int32_t r2 = fringe_decode_lines(&dec, &img, split, dec.lines, work, ws, &out);
		int32_t whole;
		if (r2 < 0 || (uint64_t)r + (uint64_t)r2 > npx)
			FUZZ_FAIL("if (r2 < 0 || (uint64_t)r + (uint64_t)r2 > npx)");
		/* One call over every line: the same count and the same evidence. */
		out.stats = &whole_stats;
		whole = fringe_decode_lines(&dec, &img, 0, dec.lines, work, ws, &out);
		if (whole != r + r2 || memcmp(&whole_stats, &split_stats, sizeof whole_stats) != 0)
			FUZZ_FAIL("a split of the lines changed the valid count or the stats");
		if (whole_stats.anchored > whole_stats.proven || whole_stats.proven > whole_stats.fringes ||
		    (cfg.mode == FRINGE_MODE_GREY && whole_stats.fringes != 0))
			FUZZ_FAIL("stats out of order: anchored <= proven <= fringes, none in grey mode");
		r = fringe_decode_check(&whole_stats);
		if (r != 0 && r != FRINGE_ERR_MISMATCH)
			FUZZ_FAIL("fringe_decode_check returns 0 or FRINGE_ERR_MISMATCH");
		/* Invariants of the planes: valid pixels carry a phase, invalid ones none. */
		for (i = 0; i < npx; i++) {
			if ((out.flags[i] & FRINGE_PX_VALID) && out.phase_q16[i] == FRINGE_PHASE_INVALID)
				FUZZ_FAIL("if ((out.flags[i] & FRINGE_PX_VALID) && out.phase_q16[i] == FRINGE_PHA");
			if (!(out.flags[i] & FRINGE_PX_VALID) && out.phase_q16[i] != FRINGE_PHASE_INVALID)
				FUZZ_FAIL("if (!(out.flags[i] & FRINGE_PX_VALID) && out.phase_q16[i] != FRINGE_PH");
			if (cfg.mode == FRINGE_MODE_GREY && (out.flags[i] & FRINGE_PX_VALID) && out.phase_q16[i] >= 65536u)
				FUZZ_FAIL("if (cfg.mode == FRINGE_MODE_GREY && (out.flags[i] & FRINGE_PX_VALID) &");
		}
	} else if (r != FRINGE_ERR_FORMAT) {
		FUZZ_FAIL("sizes and workspace are right: only the format may be refused");
	}
	/* A workspace one byte short must be refused, never overrun. */
	if (ws > 8 && fringe_decode_lines(&dec, &img, 0, dec.lines, work, ws - 1, &out) >= 0)
		FUZZ_FAIL("if (ws > 8 && fringe_decode_lines(&dec, &img, 0, dec.lines, work, ws -");
	free(work);
	free(out.phase_q16);
	free(out.flags);
	free(out.quality);
	free(out.code);
	free(out.norm_q15);
	free(out.wrapped_turn16);
	free(out.order);
	free(frame);
	return 0;
}
