/*
 * Fringes of one line (docs/method.md §3): the demodulated pixels
 * split at the troughs into fringes, each checked for width and modulation
 * against the period and its neighbours, and its colour voted.
 */
#include "internal.h"

/* Colour vote of pixels [j0, j1) over the central ones (N > 1/2): the
 * majority code when it has at least 2 votes and more than twice the
 * runner-up, else unknown. *ncen: the number of central pixels. */
static uint8_t vote(const uint8_t *code, const uint8_t *pflag, const uint16_t *norm, uint32_t j0, uint32_t j1,
		    uint32_t kk, uint32_t *ncen)
{
	uint32_t counts[FRINGE_MAX_K], best = 0, second = 0, bi = 0, i, j, nc = 0;

	for (i = 0; i < kk; i++)
		counts[i] = 0;
	for (j = j0; j < j1; j++) {
		if (norm[j] <= 16384)
			continue;
		nc++;
		if (code[j] < kk && !pflag[j])
			counts[code[j]]++;
	}
	for (i = 0; i < kk; i++) {
		if (counts[i] > best) {
			second = best;
			best = counts[i];
			bi = i;
		} else if (counts[i] > second) {
			second = counts[i];
		}
	}
	*ncen = nc;
	return best >= 2 && best > 2u * second ? (uint8_t)bi : FRINGE_CODE_UNKNOWN;
}

/* A fringe that is only the pixels [j0, j1) between a line's end and its
 * first or last extremum (no extremum of its own: never good). */
static void fragment(struct fringe__fringe *f, uint32_t j0, uint32_t j1, const uint8_t *code, const uint8_t *pflag,
		     const uint16_t *norm, uint32_t kk)
{
	uint32_t ncen;

	memset(f, 0, sizeof(*f));
	f->j0 = j0;
	f->j1 = j1;
	f->jm = j0;
	f->order = -1;
	f->partial = 2;
	f->code = vote(code, pflag, norm, j0, j1, kk, &ncen);
}

/* Splits the line into fringes (trough to trough, plus partial ones at the
 * ends), checks their width and modulation, and votes their colour. The
 * pixels [jf, je) are demodulated; those beyond the end extrema join the end
 * fringe they belong to, or make a fragment (partial = 2) of the fringe
 * beyond. */
void fringe__make_fringes(const struct fringe_decoder *dec, struct fringe__line *line)
{
	const struct fringe_decode_config *c = &dec->cfg;
	const int32_t *pos = line->ext_pos_q8;
	const uint16_t *val = line->ext_val_q8, *norm = line->norm_q15;
	const uint8_t *is_max = line->ext_max, *code = line->code, *pflag = line->pflag;
	struct fringe__fringe *fr = line->fr;
	uint32_t len = line->len, ne = line->ne, jf = line->jf, je = line->je, nf = 0, m, kk = c->classify.k, j1;
	/* widths in px * 256 against the period P (16.16 >> 8): half in [0.2, 1.0] P,
	 * whole in [0.45, 1.8] P */
	uint32_t P8 = c->period_q16 >> 8;
	uint32_t half_min = P8 / 5u, half_max = P8, whole_min = P8 * 9u / 20u, whole_max = P8 * 9u / 5u;
	uint32_t mod_min = (uint32_t)c->modulation_min << 8;

	line->nf = 0;
	if (ne == 0 || je <= jf)
		return;
	/* before a first minimum: the falling end of the fringe before */
	j1 = ((uint32_t)pos[0] + 255u) >> 8;
	if (!is_max[0] && jf < j1)
		fragment(&fr[nf++], jf, j1, code, pflag, norm, kk);
	for (m = 0; m < ne; m++) {
		uint32_t a, b, e, ncen;
		bool good = true;
		struct fringe__fringe *f;

		if (is_max[m] && m != 0)
			continue;
		if (m + 1 >= ne)
			break; /* a last minimum bounds no pixel */
		/* extrema of this fringe: a = its first, e = its last */
		a = m;
		if (is_max[m]) {
			e = m + 1; /* leading partial: max -> min */
		} else {
			e = m + 2 < ne ? m + 2 : m + 1;
		}
		f = &fr[nf++];
		f->j0 = ((uint32_t)pos[a] + 255u) >> 8;
		f->j1 = FRINGE__MIN(((uint32_t)pos[e] + 255u) >> 8, len);
		f->partial = (uint8_t)(e - a == 1);
		f->order = -1;
		f->proven = f->edge = 0;
		f->shaped = (uint8_t)(e - a == 2);
		f->half_mod = 0;
		f->only = 0;
		f->hw[0] = f->hw[1] = 0;
		f->hm[0] = f->hm[1] = 0;
		f->jm = is_max[a] ? f->j0 : FRINGE__MIN(((uint32_t)pos[a + 1] + 255u) >> 8, len);
		for (b = a; b < e; b++) {
			uint32_t w = (uint32_t)(pos[b + 1] - pos[b]);
			uint32_t mv = val[b] > val[b + 1] ? val[b] - val[b + 1] : val[b + 1] - val[b];
			bool near_prev = false, near_next = false, has_ref = false;

			f->hw[is_max[b]] = (uint16_t)FRINGE__MIN(w, 65535u);
			f->hm[is_max[b]] = (uint16_t)mv; /* at most 255 * 256 */
			if (mv >= mod_min)
				f->half_mod |= (uint8_t)(1u << is_max[b]);

			if (w < half_min || w > half_max || mv < mod_min)
				good = false;
			if (mv < mod_min || w < half_min || w > 3u * P8)
				f->shaped = 0;
			/* against the neighbouring half periods (the local period, which
			 * follows a smooth change of scale): a half cut by a depth step is
			 * off by more than 30 % from both (most are); agreeing with one
			 * is enough, so a fringe beside a cut one stays good */
			if (b >= 1) {
				uint32_t ref = (uint32_t)(pos[b] - pos[b - 1]);

				has_ref = true;
				near_prev = 10u * w <= 13u * ref && 10u * w >= 7u * ref;
			}
			if (b + 2 < ne) {
				uint32_t ref = (uint32_t)(pos[b + 2] - pos[b + 1]);

				has_ref = true;
				near_next = 10u * w <= 13u * ref && 10u * w >= 7u * ref;
			}
			if (has_ref && !near_prev && !near_next)
				good = false;
		}
		if (e - a == 2) {
			uint32_t w = (uint32_t)(pos[e] - pos[a]);

			if (w < whole_min || w > whole_max)
				good = false;
		}
		if (m == 0 && is_max[0] && jf < f->j0) {
			f->j0 = jf; /* the rising pixels before the first maximum */
			f->jm = ((uint32_t)pos[0] + 255u) >> 8;
		}
		if (e == ne - 1 && is_max[e] && je > f->j1)
			f->j1 = je; /* the falling pixels after the last maximum */
		f->code = vote(code, pflag, norm, f->j0, f->j1, kk, &ncen);
		/* a sinusoid is above its middle on half its period; a half cut by
		 * a shadow or a step keeps much less */
		if (10u * ncen < 3u * (f->j1 - f->j0))
			f->shaped = 0;
		f->good = (uint8_t)good;
	}
	/* after a last minimum: the rising start of the fringe after */
	j1 = FRINGE__MIN(((uint32_t)pos[ne - 1] + 255u) >> 8, len);
	if (!is_max[ne - 1] && j1 < je)
		fragment(&fr[nf++], j1, je, code, pflag, norm, kk);
	FRINGE_ASSERT(nf <= line->fr_max);
	line->nf = nf;
}

