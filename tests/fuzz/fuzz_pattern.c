/*
 * Fuzz target: De Bruijn generation, pattern checks and the decoder's window
 * table on arbitrary pattern descriptions (as a loaded pattern file or a
 * calibration could hand them in).
 *
 * Input layout:
 *   [0] k (raw: 0..255)  [1] n (raw)  [2] flags: bit0 no_repeat, bit1 orientation,
 *       bit2 take seq bytes raw (else modulo k), bit3 count from the input (else consistent)
 *   [3..4] width - 1, [5..6] height - 1 (LSB first, 1..65536)
 *   [7..10] period_q16 (LSB first)  [11] v_lo  [12] v_hi
 *   [13..14] count (LSB first, when bit3)  [15..32] colours (6 x RGB)
 *   [33..] the sequence (repeated to fill count)
 * A pattern that passes fringe_pattern_check must give a decoder, a profile
 * and rendered rows without touching memory outside their buffers.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fringe/fringe.h"
#include "fuzz_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static struct fringe_pattern pat;
static struct fringe_decoder dec;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct fringe_debruijn_config db;
	struct fringe_decode_config cfg;
	uint32_t i, len, seq_bytes;
	int32_t max_len, r;
	uint8_t *seq;

	if (size < 33)
		return 0;
	/* The generator on the raw k, n. */
	db.k = data[0];
	db.n = data[1];
	db.no_repeat = data[2] & 1u;
	max_len = fringe_debruijn_max_length(&db);
	if (max_len >= 0) {
		uint32_t want = 1u + ((uint32_t)data[13] | (uint32_t)data[14] << 8);
		seq = malloc(want);
		if (!seq)
			FUZZ_FAIL("if (!seq)");
		r = fringe_debruijn_generate(&db, seq, want);
		if (r >= 0) {
			if ((uint32_t)r != want || want > (uint32_t)max_len)
				FUZZ_FAIL("if ((uint32_t)r != want || want > (uint32_t)max_len)");
			for (i = 0; i < want; i++)
				if (seq[i] >= db.k || (db.no_repeat && i && seq[i] == seq[i - 1]))
					FUZZ_FAIL("if (seq[i] >= db.k || (db.no_repeat && i && seq[i] == seq[i - 1]))");
		} else if (want <= (uint32_t)max_len) {
			FUZZ_FAIL("a length within the maximum must be generated");
		}
		free(seq);
	}

	memset(&pat, 0, sizeof pat);
	pat.k = data[0];
	pat.n = data[1];
	pat.orientation = (data[2] >> 1) & 1u;
	pat.width = 1u + ((uint32_t)data[3] | (uint32_t)data[4] << 8);
	pat.height = 1u + ((uint32_t)data[5] | (uint32_t)data[6] << 8);
	pat.period_q16 = (uint32_t)data[7] | (uint32_t)data[8] << 8 | (uint32_t)data[9] << 16 | (uint32_t)data[10] << 24;
	pat.v_lo = data[11];
	pat.v_hi = data[12];
	memcpy(pat.colors, data + 15, sizeof pat.colors);
	len = pat.orientation == FRINGE_HORIZONTAL ? pat.height : pat.width;
	if (data[2] & 8u)
		pat.count = (uint32_t)data[13] | (uint32_t)data[14] << 8;
	else if (pat.period_q16)
		pat.count = (uint32_t)((((uint64_t)len << 16) + pat.period_q16 - 1u) / pat.period_q16);
	if (pat.count > FRINGE_MAX_FRINGES)
		pat.count = FRINGE_MAX_FRINGES + (pat.count & 1u); /* just past the end sometimes */
	seq_bytes = (uint32_t)(size - 33);
	for (i = 0; i < FRINGE_MAX_FRINGES && seq_bytes; i++) {
		uint8_t b = data[33 + i % seq_bytes];
		pat.seq[i] = (data[2] & 4u) || !pat.k ? b : (uint8_t)(b % pat.k);
	}
	r = fringe_pattern_check(&pat);
	memset(&cfg, 0, sizeof cfg);
	cfg.pattern = &pat;
	cfg.width = 64;
	cfg.height = 8;
	cfg.period_q16 = 16u << 16;
	{
		int d = fringe_decoder_init(&dec, &cfg);
		/* The decoder refuses every pattern the check refuses; of those the
		 * check accepts it may refuse only colours it cannot tell apart. */
		if (r != 0 && d == 0)
			FUZZ_FAIL("decoder accepted a pattern that fails its check");
		if (r == 0 && d != 0 && d != FRINGE_ERR_INVAL)
			FUZZ_FAIL("decoder refused a checked pattern for another reason than its colours");
	}
	if (r != 0)
		return 0;
	/* Profile and rows at the pattern's size (bounded: only small patterns are rendered). */
	if ((uint64_t)pat.width * pat.height <= (1u << 20)) {
		uint8_t *profile = malloc(3u * len), *row = malloc(3u * pat.width);
		uint32_t y;
		if (!profile || !row)
			FUZZ_FAIL("if (!profile || !row)");
		if (fringe_pattern_profile(&pat, profile, len) != 0)
			FUZZ_FAIL("if (fringe_pattern_profile(&pat, profile, len) != 0)");
		for (y = 0; y < pat.height && y < 4; y++)
			if (fringe_pattern_render_row(&pat, NULL, y, row) != 0 ||
			    fringe_pattern_render_row(&pat, profile, pat.height - 1u - y, row) != 0)
				FUZZ_FAIL("fringe_pattern_render_row(&pat, profile, pat.height - 1u - y, row) != ");
		free(profile);
		free(row);
	}
	return 0;
}
