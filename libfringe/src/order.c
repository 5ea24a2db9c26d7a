/*
 * Fringe order of one line (docs/method.md §3.7, and §10
 * "Where the method breaks").
 *
 * Input: the line's fringes in camera order, each with a colour code (or
 * unknown) and a "good" mark (plausible width and modulation). Output: for
 * each fringe its order K and whether K is proven.
 *
 * A line is a sequence of segments (plane, object, plane, shadow, ...): on
 * each segment the surface is continuous, so consecutive fringes have
 * consecutive orders and the offset D = K - f (f the fringe's index on the
 * line) is constant; between segments D changes. Every segment is decoded
 * from its own windows; the segments need not be consistent with each other.
 *
 * 1. Candidates. Every window of n consecutive good fringes with known codes
 *    is looked up in the window -> position table; a hit at fringe f gives
 *    the offset D = position - f. The distinct offsets (the
 *    FRINGE__ORDER_STATES most frequent) are the states of the chain.
 * 2. Chain. Dynamic programming over fringes chooses one offset per fringe,
 *    maximising
 *        sum(+2 if code == seq[K], -2 if a good fringe's code differs or K is
 *        outside the sequence, 0 for unknown or bad fringes) - change costs.
 *    A change of D from fringe f - 1 to f costs
 *      - upwards (a depth edge or a shadow: orders jump forward): 3 between
 *        two good fringes, 1 when either is bad;
 *      - downwards, into a good fringe after a run of b bad ones, by at
 *        most b: 1 (a bad fringe may be no fringe at all, a cut fringe or
 *        noise in a shadow, which shifts the fringe index but not the
 *        order); any other fall: 6 (orders out of sequence: only a spurious
 *        good fringe, or a surface seen in reverse order, explains it; a
 *        segment of n matching fringes, +2n, still pays for it).
 *    One misread fringe costs 2 and cannot move its neighbours; a chance
 *    window across a segment boundary costs two changes and gains nothing
 *    over the true segments.
 * 3. Proof. A fringe is proven when its code equals seq[K] and it lies in a
 *    streak of at least n consecutive such fringes with the same D: that
 *    streak is a window of the sequence, which occurs once, so K cannot be
 *    anything else. Between two proven fringes of the same D every fringe
 *    is proven too when it is good with an unknown code, or good or
 *    "shaped" (a complete, modulated fringe stretched beyond the width test
 *    by a steep face) with the matching code: those fringes span exactly as
 *    many orders as fringes, one each.
 *    Beside a proven complete fringe, the half of a bad fringe that shares
 *    its trough (the fringe cut by a shadow or a dark stretch) is proven as
 *    the next (previous) order when its colour matches, its half is as wide
 *    as the proven fringe's (within 15 %: a shadow cutting before the peak
 *    makes a false, early peak) and as modulated (70 %); only that half is
 *    valid. The fragments beyond the end extrema of a line are proven the
 *    same way from their neighbour and their colour.
 *    Everything else is left unknown, never guessed.
 *    A streak of n is proof only if the frame shows this pattern: with
 *    another sequence (or swapped channels, a mirrored image) most windows
 *    of n still occur somewhere, so chance streaks of n to n + 3 are common.
 *    Fringes in streaks of at least 2n are marked anchored; the frame-level
 *    check (fringe_decode_check) asks that most proven fringes be.
 * 4. Edge guard. Where D changes between two good fringes (a depth edge
 *    inside the fringe train) the change could sit anywhere among the
 *    fringes that match both offsets: the cut is widened over them, and the
 *    guard fringes beyond on each side are dropped too (a fringe cut by a
 *    step can merge with a same-coloured one beyond it and look proven).
 *    Where bad fringes separate the segments (a shadow, a cut fringe that
 *    failed the width test) they already absorb the cut; only proven good
 *    fringes touching a bad one whose width is 30 % off their other
 *    neighbour's are dropped.
 */
#include "internal.h"

#define SCORE_MATCH 2
#define SCORE_MISMATCH (-2)
#define COST_UP_GOOD 3
#define COST_SOFT 1
#define COST_DOWN_GOOD 6

static void sort_i32(int32_t *a, uint32_t n)
{
	uint32_t i, j;
	int32_t x;

	for (i = 1; i < n; i++) {
		x = a[i];
		for (j = i; j > 0 && a[j - 1] > x; j--)
			a[j] = a[j - 1];
		a[j] = x;
	}
}

static bool informative(const struct fringe__fringe *f, uint32_t k)
{
	return f->good && f->code < k;
}

static bool matches(const struct fringe_pattern *pat, const struct fringe__fringe *f, int32_t K)
{
	return f->good && f->code < pat->k && K >= 0 && K < (int32_t)pat->count && f->code == pat->seq[K];
}

/* Distinct candidate offsets, the FRINGE__ORDER_STATES best supported,
 * sorted ascending. Returns their count. */
static uint32_t candidates(const struct fringe_decoder *dec, const struct fringe__line *line, int32_t *states)
{
	const struct fringe_pattern *pat = dec->cfg.pattern;
	const uint16_t *window_pos = dec->window_pos;
	const struct fringe__fringe *fr = line->fr;
	int32_t *cand = line->cand;
	uint32_t counts[FRINGE__ORDER_STATES];
	uint32_t n = pat->n, k = pat->k, nf = line->nf, f, i, s, ns = 0, nc = 0, w;

	for (f = 0; f + n <= nf; f++) {
		for (w = 0, i = 0; i < n; i++) {
			if (!informative(&fr[f + i], k))
				break;
			w = w * k + fr[f + i].code;
		}
		if (i < n) {
			f += i; /* no window can start before the uninformative fringe f + i */
			continue;
		}
		if (window_pos[w] != 0xFFFF)
			cand[nc++] = (int32_t)window_pos[w] - (int32_t)f;
	}
	if (nc == 0)
		return 0;
	sort_i32(cand, nc);
	for (i = 0; i < nc;) {
		uint32_t j = i, c;

		while (j < nc && cand[j] == cand[i])
			j++;
		c = j - i;
		if (ns < FRINGE__ORDER_STATES) {
			states[ns] = cand[i];
			counts[ns++] = c;
		} else {
			/* replace the least supported state if this one has more support */
			uint32_t lo = 0;

			for (s = 1; s < ns; s++)
				if (counts[s] < counts[lo])
					lo = s;
			if (c > counts[lo]) {
				states[lo] = cand[i];
				counts[lo] = c;
			}
		}
		i = j;
	}
	sort_i32(states, ns);
	return ns;
}

/* Proves the streak of len matching fringes ending before fringe end. */
static void prove_streak(struct fringe__fringe *fr, uint32_t end, uint32_t len, uint32_t n)
{
	uint32_t i;

	if (len < n)
		return;
	for (i = end - len; i < end; i++) {
		fr[i].proven = 1;
		fr[i].anchored = len >= 2 * n;
	}
}

/* Width change of more than 30 % between fringes a and b (both complete). */
static bool width_jump(const struct fringe__fringe *a, const struct fringe__fringe *b)
{
	uint32_t wa = a->j1 - a->j0, wb = b->j1 - b->j0;

	return 10u * wa > 13u * wb || 10u * wb > 13u * wa;
}

/* 2. The chain: one state per fringe by dynamic programming, then the
 * orders along the best path back from the last fringe. */
static void chain(const struct fringe_pattern *pat, struct fringe__line *line, const int32_t *states, uint32_t ns)
{
	int32_t score[FRINGE__ORDER_STATES], prev[FRINGE__ORDER_STATES];
	struct fringe__fringe *fr = line->fr;
	uint8_t *bp = line->bp;
	uint32_t k = pat->k, nf = line->nf, f, s, best_s, run_bad = 0;

	for (f = 0; f < nf; f++) {
		bool soft = f > 0 && (!fr[f].good || !fr[f - 1].good);
		int32_t up = soft ? COST_SOFT : COST_UP_GOOD;
		int32_t lo_best = INT32_MIN, lo_s = -1, drop;
		int32_t hi_best_of[FRINGE__ORDER_STATES], hi_s_of[FRINGE__ORDER_STATES];

		/* a good fringe after run_bad bad ones: D may fall by up to run_bad */
		drop = fr[f].good ? (int32_t)run_bad : 0;
		run_bad = fr[f].good ? 0 : run_bad + 1;
		if (f > 0) {
			int32_t hi_best = INT32_MIN, hi_s = -1;

			memcpy(prev, score, ns * sizeof(score[0]));
			/* best predecessor above each state (suffix maximum) */
			for (s = ns; s-- > 0;) {
				hi_best_of[s] = hi_best;
				hi_s_of[s] = hi_s;
				if (prev[s] > hi_best) {
					hi_best = prev[s];
					hi_s = (int32_t)s;
				}
			}
		}
		for (s = 0; s < ns; s++) {
			int32_t K = (int32_t)f + states[s], local, best, bs;
			uint32_t t;

			if (!informative(&fr[f], k))
				local = 0;
			else
				local = matches(pat, &fr[f], K) ? SCORE_MATCH : SCORE_MISMATCH;
			if (f == 0) {
				score[s] = local;
				continue;
			}
			best = prev[s];
			bs = (int32_t)s;
			if (lo_s >= 0 && lo_best - up > best) {
				best = lo_best - up;
				bs = lo_s;
			}
			/* downwards: cheap within the allowed drop, else expensive */
			if (hi_s_of[s] >= 0 && hi_best_of[s] - COST_DOWN_GOOD > best) {
				best = hi_best_of[s] - COST_DOWN_GOOD;
				bs = hi_s_of[s];
			}
			for (t = s + 1; t < ns && states[t] - states[s] <= drop; t++) {
				if (prev[t] - COST_SOFT > best) {
					best = prev[t] - COST_SOFT;
					bs = (int32_t)t;
				}
			}
			score[s] = best + local;
			bp[f * FRINGE__ORDER_STATES + s] = (uint8_t)bs;
			if (prev[s] > lo_best) {
				lo_best = prev[s];
				lo_s = (int32_t)s;
			}
		}
	}
	best_s = 0;
	for (s = 1; s < ns; s++)
		if (score[s] > score[best_s])
			best_s = s;
	for (f = nf; f-- > 0;) {
		fr[f].state = (uint8_t)best_s;
		fr[f].order = (int32_t)f + states[best_s];
		if (f > 0)
			best_s = bp[f * FRINGE__ORDER_STATES + best_s];
	}
}

/* 3. Proof: streaks of >= n matching fringes within one state. */
static void prove_streaks(const struct fringe_pattern *pat, struct fringe__line *line)
{
	struct fringe__fringe *fr = line->fr;
	uint32_t nf = line->nf, f, streak = 0;

	for (f = 0; f <= nf; f++) {
		bool match = f < nf && matches(pat, &fr[f], fr[f].order);

		if (match && streak > 0 && fr[f].state != fr[f - 1].state) {
			prove_streak(fr, f, streak, pat->n);
			streak = 0;
		}
		if (match) {
			streak++;
			continue;
		}
		prove_streak(fr, f, streak, pat->n);
		streak = 0;
	}
}

/* ... and fringes bracketed by proven ones of the same state: good ones
 * with an unknown code, and any real-looking one (good, or shaped: a
 * steep face stretches fringes beyond the width test) whose code matches. */
static void prove_bracketed(const struct fringe_pattern *pat, struct fringe__line *line, const int32_t *states)
{
	struct fringe__fringe *fr = line->fr;
	uint32_t k = pat->k, nf = line->nf, f, i;

	for (f = 1; f + 1 < nf; f++) {
		uint32_t b;

		if (fr[f].proven || !fr[f - 1].proven)
			continue;
		for (b = f; b < nf && !fr[b].proven; b++) {
			int32_t K = (int32_t)b + states[fr[f - 1].state];

			if (fr[b].good && fr[b].code >= k)
				continue;
			if ((fr[b].good || fr[b].shaped) && fr[b].code < k && K >= 0 && K < (int32_t)pat->count &&
			    fr[b].code == pat->seq[K])
				continue;
			break;
		}
		if (b < nf && fr[b].proven && fr[b].state == fr[f - 1].state)
			for (i = f; i < b; i++) {
				fr[i].state = fr[f - 1].state;
				fr[i].order = (int32_t)i + states[fr[i].state];
				fr[i].proven = 1;
			}
		f = b;
	}
}

/* ... and the half of a fringe cut by a shadow (or a dark stretch) that
 * shares its trough with a proven fringe: it is the next (previous)
 * order when its colour says so and its half is as wide as the proven
 * fringe's own (within 15 %: a shadow that cuts before the peak makes
 * a false peak and a shorter half) and modulated at least 70 % as much. */
static void prove_cut_halves(const struct fringe_pattern *pat, struct fringe__line *line)
{
	struct fringe__fringe *fr = line->fr;
	uint32_t k = pat->k, nf = line->nf, f, i;

	for (f = 0; f < nf; f++) {
		const struct fringe__fringe *p;
		uint32_t h;
		int32_t K;

		if (fr[f].proven || fr[f].good || fr[f].code >= k)
			continue;
		for (i = 0; i < 2; i++) {
			/* i = 0: rising half after proven f - 1; i = 1: falling half before proven f + 1 */
			if (i == 0 ? f == 0 : f + 1 >= nf)
				continue;
			p = &fr[i == 0 ? f - 1 : f + 1];
			h = i == 0 ? 0u : 1u;
			if (!p->proven || !p->good || p->partial || p->only || !(fr[f].half_mod & (1u << h)) ||
			    fr[f].hw[h] == 0)
				continue;
			if (20u * fr[f].hw[h] > 23u * p->hw[h] || 20u * fr[f].hw[h] < 17u * p->hw[h])
				continue;
			/* and as bright: a half fading into a terminator has its peak early */
			if (10u * fr[f].hm[h] < 7u * p->hm[h])
				continue;
			K = p->order + (i == 0 ? 1 : -1);
			if (K < 0 || K >= (int32_t)pat->count || fr[f].code != pat->seq[K])
				continue;
			fr[f].order = K;
			fr[f].state = p->state;
			fr[f].proven = 1;
			fr[f].only = (uint8_t)(h + 1);
			break;
		}
	}
}

/* ... and the fragments at the line's ends (the pixels beyond the end
 * extrema that belong to the fringe beyond): the order next to a proven
 * complete neighbour, when their colour says so. */
static void prove_end_fragments(const struct fringe_pattern *pat, struct fringe__line *line)
{
	struct fringe__fringe *fr = line->fr;
	uint32_t nf = line->nf, i;

	for (i = 0; i < 2 && nf >= 2; i++) {
		struct fringe__fringe *g = &fr[i == 0 ? 0 : nf - 1];
		const struct fringe__fringe *p = &fr[i == 0 ? 1 : nf - 2];
		int32_t K = p->order + (i == 0 ? -1 : 1);

		if (g->partial != 2 || !p->proven || !p->good || p->only || g->code >= pat->k || K < 0 ||
		    K >= (int32_t)pat->count || g->code != pat->seq[K])
			continue;
		g->order = K;
		g->state = p->state;
		g->proven = 1;
	}
}

/* 4. Edge guard where D changes between two good fringes. */
static void guard_order_jumps(const struct fringe_pattern *pat, struct fringe__line *line, const int32_t *states,
			      uint32_t guard)
{
	struct fringe__fringe *fr = line->fr;
	uint32_t nf = line->nf, f, i;

	for (f = 1; f < nf; f++) {
		uint32_t a, b;
		int32_t da, db;

		if (fr[f].state == fr[f - 1].state || !fr[f].good || !fr[f - 1].good)
			continue;
		/* The change could as well sit anywhere among the fringes that match
		 * both offsets: widen the cut to them, then drop guard more. */
		da = states[fr[f - 1].state];
		db = states[fr[f].state];
		for (a = f; a > 0 && fr[a - 1].good && matches(pat, &fr[a - 1], (int32_t)(a - 1) + db); a--)
			;
		for (b = f; b < nf && fr[b].good && matches(pat, &fr[b], (int32_t)b + da); b++)
			;
		a = a > guard ? a - guard : 0;
		b = FRINGE__MIN(b + guard, nf);
		for (i = a; i < b; i++)
			fr[i].edge = 1;
	}
}

/* ... and proven fringes touching a bad one, with a width out of line. */
static void guard_width_jumps(struct fringe__line *line)
{
	struct fringe__fringe *fr = line->fr;
	uint32_t nf = line->nf, f;

	for (f = 0; f < nf; f++) {
		if (!fr[f].proven || !fr[f].good || fr[f].partial)
			continue;
		if (f > 0 && !fr[f - 1].good && f + 1 < nf && fr[f + 1].good && !fr[f + 1].partial &&
		    width_jump(&fr[f], &fr[f + 1]))
			fr[f].edge = 1;
		if (f + 1 < nf && !fr[f + 1].good && f > 0 && fr[f - 1].good && !fr[f - 1].partial &&
		    width_jump(&fr[f], &fr[f - 1]))
			fr[f].edge = 1;
	}
}

static void add_stats(const struct fringe_decoder *dec, const struct fringe__line *line,
		      struct fringe_decode_stats *stats)
{
	/* width bins of 1/32 period: bin = width_q8 * 32 / P8 */
	const uint32_t P8 = FRINGE__MAX(dec->cfg.period_q16 >> 8, 1u);
	uint32_t f;

	stats->fringes += line->nf;
	for (f = 0; f < line->nf; f++) {
		const struct fringe__fringe *fr = &line->fr[f];

		stats->proven += fr->proven;
		stats->anchored += fr->anchored;
		if (fr->shaped) {
			uint32_t bin = (uint32_t)(((uint64_t)fr->hw[0] + fr->hw[1]) * 32u / P8);

			stats->width_hist[FRINGE__MIN(bin, FRINGE_WIDTH_BINS - 1u)]++;
		}
	}
}

void fringe__order(const struct fringe_decoder *dec, struct fringe__line *line)
{
	const struct fringe_pattern *pat = dec->cfg.pattern;
	uint32_t guard = dec->cfg.edge_guard == FRINGE_EDGE_GUARD_OFF ? 0u : dec->cfg.edge_guard, f, ns;
	int32_t states[FRINGE__ORDER_STATES];

	for (f = 0; f < line->nf; f++) {
		line->fr[f].order = -1;
		line->fr[f].proven = 0;
		line->fr[f].anchored = 0;
		line->fr[f].edge = 0;
	}
	ns = candidates(dec, line, states); /* 1. */
	if (ns > 0) {
		chain(pat, line, states, ns);
		prove_streaks(pat, line);
		prove_bracketed(pat, line, states);
		prove_cut_halves(pat, line);
		prove_end_fragments(pat, line);
		if (guard) {
			guard_order_jumps(pat, line, states, guard);
			guard_width_jumps(line);
		}
	}
	if (line->out->stats)
		add_stats(dec, line, line->out->stats);
}
