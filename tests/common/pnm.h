/* Tiny readers for the recorded frames in tests/data/ (tests only; heap and
 * stdio freely): binary PPM (P6, 8-bit RGB), binary PGM (P5, 8 or 16 bit,
 * 16-bit samples big-endian as the format says) and PFM (Pf grey / PF colour,
 * 32-bit float, byte order from the sign of the scale, rows stored bottom to
 * top). No OpenCV, so the core's suites read them under qemu too. */
#ifndef TESTS_COMMON_PNM_H
#define TESTS_COMMON_PNM_H

#include <stdint.h>

struct pnm_image {
	uint32_t width, height;
	uint32_t channels; /* 1 or 3 */
	uint32_t maxval;   /* PPM/PGM: 1..65535; PFM: 0 */
	uint8_t *u8;       /* maxval < 256: width * height * channels bytes, top row first */
	uint16_t *u16;     /* maxval >= 256 */
	float *f32;        /* PFM: width * height * channels floats, top row first */
};

/* Reads path into img (zeroed first). Returns 0, or -1 with a message in
 * err (at least 128 bytes; may be NULL). */
int pnm_read(const char *path, struct pnm_image *img, char *err, uint32_t err_size);
void pnm_free(struct pnm_image *img);

#endif
