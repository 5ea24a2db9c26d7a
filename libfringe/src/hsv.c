/* Fixed-point RGB -> HSV and hue classification (encoding in fringe/hsv.h,
 * derivation of the constants at fringe__hsv() in internal.h and in
 * tables.c). */
#include "internal.h"

FRINGE_API void fringe_rgb_to_hsv(uint8_t r, uint8_t g, uint8_t b, uint16_t *hue_turn16, uint8_t *sat_u8,
				  uint8_t *val_u8)
{
	uint16_t h;
	uint8_t s, v;

	fringe__hsv(r, g, b, &h, &s, &v);
	if (hue_turn16)
		*hue_turn16 = h;
	if (sat_u8)
		*sat_u8 = s;
	if (val_u8)
		*val_u8 = v;
}

FRINGE_API int fringe_rgb_to_hsv_row(const uint8_t *src, uint32_t format, uint32_t count, uint16_t *hue_turn16,
				     uint8_t *sat_u8, uint8_t *val_u8)
{
	uint32_t i, ri, bi;
	uint16_t h;
	uint8_t s, v;

	if (!src)
		return FRINGE_ERR_INVAL;
	if (format == FRINGE_FMT_RGB888) {
		ri = 0;
		bi = 2;
	} else if (format == FRINGE_FMT_BGR888) {
		ri = 2;
		bi = 0;
	} else {
		return FRINGE_ERR_FORMAT;
	}
	for (i = 0; i < count; i++, src += 3) {
		fringe__hsv(src[ri], src[1], src[bi], &h, &s, &v);
		if (hue_turn16)
			hue_turn16[i] = h;
		if (sat_u8)
			sat_u8[i] = s;
		if (val_u8)
			val_u8[i] = v;
	}
	return 0;
}

/* Default centres when neither the config nor a colour set gives them:
 * the hues of red, green, blue, magenta, yellow, cyan. */
static const uint8_t default_colors[FRINGE_MAX_K][3] = {
	{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 0, 255}, {255, 255, 0}, {0, 255, 255},
};

int fringe__classifier_init(struct fringe__classifier *c, const struct fringe_classify_config *cfg,
			    const uint8_t (*colors)[3], uint32_t colors_k)
{
	uint32_t i, j, gap, min_gap = 0x10000;
	bool all_zero = true;
	uint8_t s, v;

	if (!c || !cfg)
		return FRINGE_ERR_INVAL;
	c->k = cfg->k ? cfg->k : (colors ? colors_k : 3u);
	if (c->k < FRINGE_MIN_K || c->k > FRINGE_MAX_K)
		return FRINGE_ERR_INVAL;
	for (i = 0; i < c->k; i++)
		all_zero = all_zero && cfg->centre_turn16[i] == 0;
	for (i = 0; i < c->k; i++) {
		if (!all_zero) {
			c->centre[i] = cfg->centre_turn16[i];
		} else {
			const uint8_t *col = colors && i < colors_k ? colors[i] : default_colors[i];

			fringe_rgb_to_hsv(col[0], col[1], col[2], &c->centre[i], &s, &v);
			if (s == 0 && v != 0)
				return FRINGE_ERR_INVAL; /* a grey colour has no hue */
		}
	}
	for (i = 0; i < c->k; i++)
		for (j = i + 1; j < c->k; j++) {
			int32_t d = (int16_t)(uint16_t)(c->centre[i] - c->centre[j]);

			gap = (uint32_t)(d < 0 ? -d : d);
			if (gap == 0)
				return FRINGE_ERR_INVAL; /* two equal centres */
			min_gap = gap < min_gap ? gap : min_gap;
		}
	c->sat_min = cfg->sat_min ? cfg->sat_min : 40;
	c->val_min = cfg->val_min ? cfg->val_min : 24;
	c->max_dist = cfg->max_dist_turn16 ? cfg->max_dist_turn16 : (uint16_t)(min_gap / 2u);
	return 0;
}

FRINGE_API int fringe_classify_row(const struct fringe_classify_config *cfg, const uint16_t *hue_turn16,
				   const uint8_t *sat_u8, const uint8_t *val_u8, uint32_t count, uint8_t *code)
{
	struct fringe__classifier c;
	uint32_t i;
	int r;

	if (!hue_turn16 || !sat_u8 || !val_u8 || !code)
		return FRINGE_ERR_INVAL;
	r = fringe__classifier_init(&c, cfg, NULL, 0);
	if (r < 0)
		return r;
	for (i = 0; i < count; i++)
		code[i] = fringe__classify(&c, hue_turn16[i], sat_u8[i], val_u8[i]);
	return 0;
}
