/*
 * Fringe order of one line (method.md section 3, step 7, and section 9
 * "Where it breaks").
 *
 * Input: the line's fringes in camera order, each with a colour code (or
 * unknown) and a "good" mark (plausible width and modulation). Output: for
 * each fringe its order K and whether K is proven.
 *
 * 1. Candidates. Every window of n consecutive good fringes with known codes
 *    is looked up in the window -> position table; a hit at fringe f gives
 *    the offset D = position - f (K = f + D along a continuous surface).
 *    The distinct offsets (the FRINGE__ORDER_STATES most frequent) are the
 *    states of the chain.
 * 2. Chain. Dynamic programming over fringes chooses one offset per fringe,
 *    never decreasing along the line (orders increase; a shadow or a step
 *    drops fringes and so raises D, nothing reorders them), maximising
 *        sum(+2 if code == seq[K], -2 if a good fringe's code differs or K is
 *        outside the sequence, 0 for unknown or bad fringes)
 *        - 3 per change of D between two good fringes, - 1 elsewhere.
 *    One misread fringe costs 2 and cannot move its neighbours.
 * 3. Proof. A fringe is proven when its code equals seq[K] and it lies in a
 *    streak of at least n consecutive such fringes with the same D: that
 *    streak is a window of the sequence, which occurs once, so K cannot be
 *    anything else. Everything else is left unknown, never guessed.
 * 4. Edge guard. At every change of D (an order jump: a depth edge or a
 *    shadow) the guard fringes on each side are dropped: a fringe cut by a
 *    step can merge with a same-coloured one beyond it and look proven.
 */
#include "internal.h"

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

void fringe__order_line(const struct fringe_pattern *pat, const uint16_t *window_pos, struct fringe__fringe *fr,
			uint32_t nf, uint32_t guard, int32_t *cand, uint8_t *bp)
{
	int32_t states[FRINGE__ORDER_STATES], score[FRINGE__ORDER_STATES], prev[FRINGE__ORDER_STATES];
	uint32_t counts[FRINGE__ORDER_STATES];
	uint32_t n = pat->n, k = pat->k, f, i, s, ns = 0, nc = 0, w, best_s, streak;
	int32_t pm, pm_s;

	for (f = 0; f < nf; f++) {
		fr[f].order = -1;
		fr[f].proven = 0;
		fr[f].edge = 0;
	}
	/* 1. candidates */
	for (f = 0; f + n <= nf; f++) {
		for (w = 0, i = 0; i < n; i++) {
			if (!fr[f + i].good || fr[f + i].code >= k)
				break;
			w = w * k + fr[f + i].code;
		}
		if (i == n && window_pos[w] != 0xFFFF)
			cand[nc++] = (int32_t)window_pos[w] - (int32_t)f;
	}
	if (nc == 0)
		return;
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
	sort_i32(states, ns); /* counts no longer needed */

	/* 2. chain */
	for (f = 0; f < nf; f++) {
		if (f > 0)
			memcpy(prev, score, ns * sizeof(score[0]));
		pm = INT32_MIN;
		pm_s = -1;
		for (s = 0; s < ns; s++) {
			int32_t K = (int32_t)f + states[s], local, jump, stay, via;

			if (!fr[f].good || fr[f].code >= k)
				local = 0;
			else if (K < 0 || K >= (int32_t)pat->count)
				local = -2;
			else
				local = fr[f].code == pat->seq[K] ? 2 : -2;
			if (f == 0) {
				score[s] = local;
				continue;
			}
			stay = prev[s];
			jump = fr[f].good && fr[f - 1].good ? 3 : 1;
			via = pm_s >= 0 ? pm - jump : INT32_MIN;
			if (via > stay) {
				score[s] = via + local;
				bp[f * FRINGE__ORDER_STATES + s] = (uint8_t)pm_s;
			} else {
				score[s] = stay + local;
				bp[f * FRINGE__ORDER_STATES + s] = (uint8_t)s;
			}
			if (prev[s] > pm) {
				pm = prev[s];
				pm_s = (int32_t)s;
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

	/* 3. proof: streaks of >= n matching fringes within one state */
	streak = 0;
	for (f = 0; f <= nf; f++) {
		bool match = false;

		if (f > 0 && f < nf && fr[f].state != fr[f - 1].state) {
			if (streak >= n)
				for (i = f - streak; i < f; i++)
					fr[i].proven = 1;
			streak = 0;
		}
		if (f < nf) {
			int32_t K = fr[f].order;

			match = fr[f].good && fr[f].code < k && K >= 0 && K < (int32_t)pat->count &&
				fr[f].code == pat->seq[K];
		}
		if (match) {
			streak++;
			continue;
		}
		if (streak >= n)
			for (i = f - streak; i < f; i++)
				fr[i].proven = 1;
		streak = 0;
	}

	/* 4. edge guard */
	for (f = 1; f < nf && guard; f++) {
		if (fr[f].state == fr[f - 1].state)
			continue;
		for (i = 0; i < guard; i++) {
			if (f >= i + 1)
				fr[f - 1 - i].edge = 1;
			if (f + i < nf)
				fr[f + i].edge = 1;
		}
	}
}
