/*
 * libfringe: single-frame colour-coded fringe profilometry, the C99 core.
 *
 * This header holds what every module shares: version, error codes, image
 * views and fixed-point conventions. Include <fringe/fringe.h> for the whole
 * library, or one module header (pattern.h, hsv.h, decode.h, height.h).
 *
 * Rules of the library (see libfringe/README.md):
 *   - no heap, no globals, no I/O; all state lives in caller-owned structs and
 *     scratch memory is "ask the size, then hand it in";
 *   - config structs: zero-initialise, then set what you need; zero means
 *     the documented default;
 *   - functions return 0 or a positive count on success and a negative
 *     FRINGE_ERR_* on failure; fringe_strerror() names it;
 *   - images are borrowed views with a byte stride; the library never owns
 *     pixels;
 *   - fixed-point values carry their format in their name (_q15, _q16, _u8).
 */
#ifndef FRINGE_COMMON_H
#define FRINGE_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Library version: 0xMMMMmmpp (major, minor, patch). The shared library's
 * soname is libfringe.so.<major>; the Makefile reads these three lines. */
#define FRINGE_VERSION_MAJOR 0
#define FRINGE_VERSION_MINOR 1
#define FRINGE_VERSION_PATCH 0
#define FRINGE_VERSION \
	((FRINGE_VERSION_MAJOR << 16) | (FRINGE_VERSION_MINOR << 8) | FRINGE_VERSION_PATCH)

/* Symbol visibility for the shared build (-fvisibility=hidden). */
#if defined(FRINGE_BUILDING) && defined(__GNUC__)
#define FRINGE_API __attribute__((visibility("default")))
#else
#define FRINGE_API
#endif

/* Error codes: negative, errno-like numbers where one fits. */
enum fringe_err {
	FRINGE_OK = 0,
	FRINGE_ERR_INVAL = -22,    /* a NULL pointer, a zero size, an absurd parameter */
	FRINGE_ERR_NOMEM = -12,    /* the caller's workspace is too small */
	FRINGE_ERR_RANGE = -34,    /* a configuration the De Bruijn sequence cannot address */
	FRINGE_ERR_FORMAT = -71,   /* an unknown pixel format */
	FRINGE_ERR_CORRUPT = -84,  /* a table or description that fails its own checks */
	FRINGE_ERR_NOFRINGE = -61, /* no usable fringes in the input */
	FRINGE_ERR_MISMATCH = -74  /* fringes that do not follow the pattern's colour sequence (another
				      pattern, swapped colour channels, a mirrored image) */
};

/* Returns a static, human-readable string for a FRINGE_* code. */
FRINGE_API const char *fringe_strerror(int err);

/* Returns the version the library was built as (FRINGE_VERSION). */
FRINGE_API uint32_t fringe_version(void);

/* Per-pixel code paths (the decoder's row kernels). Every path gives
 * bit-identical output; FRINGE_SIMD_AUTO takes the best one this build and
 * CPU have (AVX2 on x86-64 CPUs that have it, else SSE4.1 where present;
 * NEON on aarch64 and on armhf CPUs that have it; else C). */
enum fringe_simd {
	FRINGE_SIMD_AUTO = 0,
	FRINGE_SIMD_C = 1,    /* the portable C reference */
	FRINGE_SIMD_AVX2 = 2, /* x86-64 with AVX2 */
	FRINGE_SIMD_NEON = 3, /* aarch64, or armhf with NEON */
	FRINGE_SIMD_SSE41 = 4 /* x86-64 with SSE4.1, without AVX2 (some of the stages; C for the others) */
};

/* Returns the name ("c", "avx2", "sse4.1", "neon") of path simd, or NULL when this
 * build or CPU lacks it; for FRINGE_SIMD_AUTO the path it takes here. */
FRINGE_API const char *fringe_simd_name(uint32_t simd);

/* Returns the name of the path a decoder with FRINGE_SIMD_AUTO takes on
 * this CPU: "c", "avx2", "sse4.1" or "neon" (fringe_simd_name(FRINGE_SIMD_AUTO)). */
FRINGE_API const char *fringe_simd_arch(void);

/* Pixel formats of image views. */
enum fringe_format {
	FRINGE_FMT_RGB888 = 1, /* bytes R, G, B per pixel */
	FRINGE_FMT_BGR888 = 2, /* bytes B, G, R per pixel (OpenCV's and libcamera's BGR888 in memory) */
	FRINGE_FMT_GREY8 = 3   /* one byte per pixel */
};

/* A borrowed, read-only image view. stride is in bytes and must be at least
 * width * bytes-per-pixel. */
struct fringe_image {
	const uint8_t *data;
	uint32_t width;
	uint32_t height;
	uint32_t stride;
	uint32_t format; /* enum fringe_format */
};

/* Fixed-point formats used across the library:
 *   _q15   unsigned 1.15 fraction, 32768 == 1.0
 *   _turn16  an angle in 1/65536 of a full turn (2 pi); arithmetic wraps
 *   _q16   16.16 fixed point (for phase: fringes, so 65536 == one fringe)
 *   _um    integer micrometres
 * FRINGE_Q16(x) converts a constant (evaluates x once, rounds half up). */
#define FRINGE_Q16(x) ((int32_t)((x) * 65536.0 + 0.5))

#ifdef __cplusplus
}
#endif

#endif /* FRINGE_COMMON_H */
