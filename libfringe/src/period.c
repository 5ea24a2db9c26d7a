/*
 * The fringe period along the coding direction (fringe_estimate_period(),
 * fringe/decode.h): the median trough spacing of each line's V, low-passed
 * with sigma 1 px, then the median over lines by two histogram passes
 * (whole pixels, then 1/256 px inside the median's bin), so no line's
 * spacing needs storing.
 */
#include "internal.h"

struct period_layout {
	size_t v_pad, vf, pos, val, max, sp, hist, acc, total;
};

#define PERIOD_TAPS_MAX 7 /* sigma 1 px -> 7 taps */

static void period_layout_of(uint32_t len, struct period_layout *l)
{
	size_t o = 0;

	l->v_pad = o;
	o = FRINGE__ALIGN8(o + len + PERIOD_TAPS_MAX);
	l->vf = o;
	o = FRINGE__ALIGN8(o + 2u * len);
	l->pos = o;
	o = FRINGE__ALIGN8(o + 4u * (len + 1u));
	l->val = o;
	o = FRINGE__ALIGN8(o + 2u * (len + 1u));
	l->max = o;
	o = FRINGE__ALIGN8(o + len + 1u);
	l->sp = o;
	o = FRINGE__ALIGN8(o + 4u * (len / 2u + 2u));
	l->hist = o; /* pass 1: len + 1 whole-pixel bins; pass 2: 256 sub-pixel bins */
	o = FRINGE__ALIGN8(o + 4u * FRINGE__MAX(len + 1u, 256u));
	l->acc = o;
	o = FRINGE__ALIGN8(o + 4u * len);
	l->total = o;
}

FRINGE_API size_t fringe_estimate_period_workspace_size(uint32_t line_len)
{
	struct period_layout l;

	if (line_len == 0 || line_len > FRINGE_MAX_SIDE)
		return 0;
	period_layout_of(line_len, &l);
	return l.total;
}

/* k-th smallest of a[0..n) (0-based), reordering a (quickselect). */
static int32_t select_kth(int32_t *a, uint32_t n, uint32_t k)
{
	uint32_t lo = 0, hi = n - 1;

	while (lo < hi) {
		int32_t pivot = a[lo + (hi - lo) / 2], t;
		uint32_t i = lo, j = hi;

		while (i <= j) {
			while (a[i] < pivot)
				i++;
			while (a[j] > pivot)
				j--;
			if (i <= j) {
				t = a[i];
				a[i] = a[j];
				a[j] = t;
				i++;
				if (j == 0)
					break;
				j--;
			}
		}
		if (k <= j)
			hi = j;
		else if (k >= i)
			lo = i;
		else
			break;
	}
	return a[k];
}

/* Median trough spacing of one line (px * 256), or -1 with fewer than 4
 * fringes or spacings that are not regular (the middle half of them within
 * 2/3 .. 3/2 of the median: noise and texture give irregular ones, objects
 * and tilt only change the spacing slowly). *troughs
 * gets the line's trough count when it counts. */
static int32_t line_period(const struct fringe_image *img, uint32_t orientation, uint32_t line, uint32_t len,
			   const uint16_t *kernel, uint32_t taps, uint8_t *ws, const struct period_layout *l,
			   uint32_t *troughs)
{
	uint32_t bpp = fringe__bpp(img->format), r = taps / 2u, j, step, ne, nm = 0, m, mx;
	uint8_t *v_pad = ws + l->v_pad, *v = v_pad + r, *is_max = ws + l->max;
	uint16_t *vf = (uint16_t *)(void *)(ws + l->vf), *val = (uint16_t *)(void *)(ws + l->val);
	int32_t *pos = (int32_t *)(void *)(ws + l->pos), *sp = (int32_t *)(void *)(ws + l->sp), last = -1;
	const uint8_t *p;

	if (orientation == FRINGE_VERTICAL) {
		p = img->data + (size_t)line * img->stride;
		step = bpp;
	} else {
		p = img->data + (size_t)line * bpp;
		step = img->stride;
	}
	for (j = 0; j < len; j++, p += step) {
		mx = p[0];
		if (bpp == 3)
			mx = FRINGE__MAX(FRINGE__MAX(p[0], p[1]), p[2]);
		v[j] = (uint8_t)mx;
	}
	for (j = 0; j < r; j++) {
		v_pad[j] = v[0];
		v[len + j] = v[len - 1];
	}
	fringe__filter_q8(v_pad, len, kernel, taps, (uint32_t *)(void *)(ws + l->acc), vf);
	ne = fringe__extrema(vf, len, FRINGE__DEFAULT_PROMINENCE << 8, 0, pos, val, is_max);
	for (m = 0; m < ne; m++) {
		if (is_max[m])
			continue;
		if (last >= 0)
			sp[nm++] = pos[m] - last;
		last = pos[m];
	}
	if (nm < 4)
		return -1;
	{
		int32_t med = select_kth(sp, nm, (nm - 1) / 2);
		int32_t q1 = select_kth(sp, nm, nm / 4), q3 = select_kth(sp, nm, (3 * nm) / 4);

		if ((int64_t)3 * q1 < (int64_t)2 * med || (int64_t)2 * q3 > (int64_t)3 * med)
			return -1;
		*troughs = nm + 1;
		return med;
	}
}

FRINGE_API int fringe_estimate_period(const struct fringe_image *img, uint32_t orientation, void *work,
				      size_t work_size, uint32_t *period_q16)
{
	return fringe_estimate_period_info(img, orientation, work, work_size, period_q16, NULL);
}

FRINGE_API int fringe_estimate_period_info(const struct fringe_image *img, uint32_t orientation, void *work,
					   size_t work_size, uint32_t *period_q16, struct fringe_period_info *info)
{
	struct period_layout l;
	uint16_t kernel[FRINGE_MAX_TAPS];
	uint32_t len, lines, taps, line, total = 0, rank, acc, b, bin = 0, sub, bpp, tr = 0;
	uint64_t troughs = 0;
	uint32_t *hist;
	int32_t e;

	if (!img || !img->data || !work || !period_q16 || img->width == 0 || img->height == 0 ||
	    img->width > FRINGE_MAX_SIDE || img->height > FRINGE_MAX_SIDE || orientation > FRINGE_HORIZONTAL ||
	    ((uintptr_t)work & 7u))
		return FRINGE_ERR_INVAL;
	bpp = fringe__bpp(img->format);
	if (bpp == 0)
		return FRINGE_ERR_FORMAT;
	if (img->stride < img->width * bpp)
		return FRINGE_ERR_INVAL;
	len = orientation == FRINGE_VERTICAL ? img->width : img->height;
	lines = orientation == FRINGE_VERTICAL ? img->height : img->width;
	period_layout_of(len, &l);
	if (work_size < l.total)
		return FRINGE_ERR_NOMEM;
	taps = fringe__gauss_kernel(1u << 16, kernel);
	hist = (uint32_t *)(void *)((uint8_t *)work + l.hist);
	/* pass 1: histogram of whole pixels */
	memset(hist, 0, 4u * (len + 1u));
	for (line = 0; line < lines; line++) {
		e = line_period(img, orientation, line, len, kernel, taps, (uint8_t *)work, &l, &tr);
		if (e < 0)
			continue;
		hist[FRINGE__MIN((uint32_t)e >> 8, len)]++;
		total++;
		troughs += tr;
	}
	if (info) {
		info->lines = total;
		info->lines_seen = lines;
		info->troughs = troughs;
	}
	/* a guess from a few lines is no estimate: a quarter of them must show it */
	if (total == 0 || (uint64_t)total * 4 < lines)
		return FRINGE_ERR_NOFRINGE;
	rank = (total - 1) / 2;
	for (acc = 0, b = 0; b <= len; b++) {
		if (acc + hist[b] > rank) {
			bin = b;
			break;
		}
		acc += hist[b];
	}
	rank -= acc;
	/* pass 2: the 1/256 px histogram inside that bin */
	memset(hist, 0, 4u * 256u);
	for (line = 0; line < lines; line++) {
		e = line_period(img, orientation, line, len, kernel, taps, (uint8_t *)work, &l, &tr);
		if (e < 0 || FRINGE__MIN((uint32_t)e >> 8, len) != bin)
			continue;
		hist[(uint32_t)e & 255u]++;
	}
	for (acc = 0, sub = 0; sub < 256; sub++) {
		if (acc + hist[sub] > rank)
			break;
		acc += hist[sub];
	}
	*period_q16 = ((bin << 8) | (sub & 255u)) << 8;
	return 0;
}
