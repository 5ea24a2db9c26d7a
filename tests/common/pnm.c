#define _POSIX_C_SOURCE 200809L
#include "common/pnm.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(char *err, uint32_t n, const char *fmt, ...)
{
	va_list ap;

	if (err && n) {
		va_start(ap, fmt);
		vsnprintf(err, n, fmt, ap);
		va_end(ap);
	}
	return -1;
}

/* Next header token: skips white space and '#' comments. */
static int token(FILE *f, char *buf, size_t n)
{
	int c;
	size_t i = 0;

	for (;;) {
		c = fgetc(f);
		if (c == '#') {
			while (c != '\n' && c != EOF)
				c = fgetc(f);
		}
		if (c == EOF)
			return -1;
		if (c != ' ' && c != '\t' && c != '\r' && c != '\n')
			break;
	}
	while (c != EOF && c != ' ' && c != '\t' && c != '\r' && c != '\n') {
		if (i + 1 >= n)
			return -1;
		buf[i++] = (char)c;
		c = fgetc(f);
	}
	buf[i] = 0;
	/* c is the single white-space byte that ends the header's last token. */
	return 0;
}

static int number(FILE *f, unsigned long *v)
{
	char b[32], *end;

	if (token(f, b, sizeof b) < 0)
		return -1;
	*v = strtoul(b, &end, 10);
	return *end ? -1 : 0;
}

int pnm_read(const char *path, struct pnm_image *img, char *err, uint32_t err_size)
{
	FILE *f = fopen(path, "rb");
	char magic[4], b[32];
	unsigned long w = 0, h = 0, maxval = 0;
	size_t n, i;
	int r = -1;

	memset(img, 0, sizeof(*img));
	if (!f)
		return fail(err, err_size, "%s: cannot open", path);
	if (token(f, magic, sizeof magic) < 0 || number(f, &w) < 0 || number(f, &h) < 0 || !w || !h ||
	    w > 65536 || h > 65536) {
		fail(err, err_size, "%s: not a PPM/PGM/PFM header", path);
		goto out;
	}
	img->width = (uint32_t)w;
	img->height = (uint32_t)h;
	if (!strcmp(magic, "P6") || !strcmp(magic, "P5")) {
		img->channels = magic[1] == '6' ? 3 : 1;
		if (number(f, &maxval) < 0 || !maxval || maxval > 65535) {
			fail(err, err_size, "%s: bad maxval", path);
			goto out;
		}
		img->maxval = (uint32_t)maxval;
		n = (size_t)w * h * img->channels;
		if (maxval < 256) {
			img->u8 = malloc(n);
			if (!img->u8 || fread(img->u8, 1, n, f) != n) {
				fail(err, err_size, "%s: truncated (%zu samples expected)", path, n);
				goto out;
			}
		} else {
			uint8_t *raw = malloc(2 * n);

			img->u16 = malloc(2 * n);
			if (!raw || !img->u16 || fread(raw, 2, n, f) != n) {
				free(raw);
				fail(err, err_size, "%s: truncated (%zu samples expected)", path, n);
				goto out;
			}
			for (i = 0; i < n; i++)
				img->u16[i] = (uint16_t)(raw[2 * i] << 8 | raw[2 * i + 1]);
			free(raw);
		}
	} else if (!strcmp(magic, "Pf") || !strcmp(magic, "PF")) {
		double scale;
		char *end;
		uint8_t *raw;
		uint32_t y, rowlen;
		int little;

		img->channels = magic[1] == 'F' ? 3 : 1;
		if (token(f, b, sizeof b) < 0 || (scale = strtod(b, &end), *end) || scale == 0) {
			fail(err, err_size, "%s: bad PFM scale", path);
			goto out;
		}
		little = scale < 0;
		n = (size_t)w * h * img->channels;
		rowlen = (uint32_t)w * img->channels;
		raw = malloc(4 * n);
		img->f32 = malloc(4 * n);
		if (!raw || !img->f32 || fread(raw, 4, n, f) != n) {
			free(raw);
			fail(err, err_size, "%s: truncated (%zu floats expected)", path, n);
			goto out;
		}
		/* Bytes to host floats whatever the host's order: assemble the
		 * 32-bit pattern arithmetically, then copy it. */
		for (y = 0; y < h; y++) {
			const uint8_t *src = raw + 4 * (size_t)(h - 1 - y) * rowlen; /* bottom row first in the file */

			for (i = 0; i < rowlen; i++) {
				const uint8_t *p = src + 4 * i;
				uint32_t bits = little ? (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
								 (uint32_t)p[3] << 24
						       : (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 |
								 (uint32_t)p[0] << 24;
				float v;

				memcpy(&v, &bits, 4);
				img->f32[(size_t)y * rowlen + i] = v;
			}
		}
		free(raw);
	} else {
		fail(err, err_size, "%s: magic %s is not P5, P6, Pf or PF", path, magic);
		goto out;
	}
	r = 0;
out:
	fclose(f);
	if (r < 0)
		pnm_free(img);
	return r;
}

void pnm_free(struct pnm_image *img)
{
	free(img->u8);
	free(img->u16);
	free(img->f32);
	memset(img, 0, sizeof(*img));
}
