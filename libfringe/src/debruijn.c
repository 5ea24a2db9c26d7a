/*
 * De Bruijn sequences of order n over k symbols, linear form.
 *
 * The sequence is an Eulerian circuit of the graph whose nodes are the
 * (n-1)-symbol words and whose edges are the n-symbol windows (node a1..a(n-1)
 * -> a2..an). With no_repeat, only words without two equal neighbours are
 * nodes and edges; every node then has k - 1 edges in and out, so the graph is
 * still Eulerian, with k (k-1)^(n-1) edges. The linear sequence is the start
 * node followed by the last symbol of every edge of the circuit, so every
 * window occurs exactly once and the length is edges + n - 1.
 *
 * The circuit is found by Hierholzer's algorithm with one byte per symbol:
 * the path stack grows from the front of a buffer and finished symbols are
 * written from its back; stack plus output never exceed edges + n - 1 bytes,
 * and the node at the top of the stack is its last n - 1 symbols. Edges are
 * tried in increasing symbol order, which makes the result deterministic.
 */
#include "internal.h"

static int debruijn_valid(const struct fringe_debruijn_config *cfg)
{
	if (!cfg)
		return FRINGE_ERR_INVAL;
	if (cfg->k < FRINGE_MIN_K || cfg->k > FRINGE_MAX_K || cfg->n < FRINGE_MIN_N || cfg->n > FRINGE_MAX_N)
		return FRINGE_ERR_RANGE;
	return 0;
}

FRINGE_API int32_t fringe_debruijn_max_length(const struct fringe_debruijn_config *cfg)
{
	int r = debruijn_valid(cfg);

	if (r < 0)
		return r;
	if (cfg->no_repeat)
		return (int32_t)(cfg->k * fringe__ipow(cfg->k - 1u, cfg->n - 1u) + cfg->n - 1u);
	return (int32_t)(fringe__ipow(cfg->k, cfg->n) + cfg->n - 1u);
}

#define NODES_MAX 1296 /* 6^4 */
#define SEQ_MAX (FRINGE_MAX_WINDOWS + FRINGE_MAX_N - 1)

FRINGE_API int32_t fringe_debruijn_generate(const struct fringe_debruijn_config *cfg, uint8_t *seq, uint32_t len)
{
	uint8_t buf[SEQ_MAX];
	uint8_t next[NODES_MAX]; /* next symbol to try from each node */
	int32_t max_len = fringe_debruijn_max_length(cfg);
	uint32_t k, n1, top, out, i, node, c, kn1;

	if (max_len < 0)
		return max_len;
	if (!seq || len == 0)
		return FRINGE_ERR_INVAL;
	if (len > (uint32_t)max_len)
		return FRINGE_ERR_RANGE;
	k = cfg->k;
	n1 = cfg->n - 1u;
	kn1 = fringe__ipow(k, n1);
	memset(next, 0, kn1);
	/* start node: 0 0 ... 0, or 0 1 0 1 ... without repeats */
	for (i = 0; i < n1; i++)
		buf[i] = cfg->no_repeat ? (uint8_t)(i & 1) : 0;
	top = n1;                     /* stack: buf[n1 .. top) */
	out = (uint32_t)max_len;      /* output: buf[out .. max_len) */
	while (1) {
		node = 0;
		for (i = top - n1; i < top; i++)
			node = node * k + buf[i];
		c = next[node];
		if (cfg->no_repeat && c < k && c == buf[top - 1])
			c++;
		if (c < k) {
			next[node] = (uint8_t)(c + 1);
			FRINGE_ASSERT(top < out);
			buf[top++] = (uint8_t)c;
			continue;
		}
		next[node] = (uint8_t)k;
		if (top == n1)
			break;
		buf[--out] = buf[--top];
	}
	FRINGE_ASSERT(out == n1);
	memcpy(seq, buf, len);
	return (int32_t)len;
}
