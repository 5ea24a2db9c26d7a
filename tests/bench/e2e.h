/* The benchmark's end-to-end run (e2e.cpp), callable from C: a frame to
 * heights, points and surface colour through the host's band pipeline
 * (host/src/session/pipeline.hpp) with a calibration made up for the frame. */
#ifndef TESTS_BENCH_E2E_H
#define TESTS_BENCH_E2E_H

#include "fringe/decode.h"

#ifdef __cplusplus
extern "C" {
#endif

struct bench_e2e;

/* A pipeline for frames like img, decoded as cfg says, on threads threads;
 * NULL on failure (printed). */
struct bench_e2e *bench_e2e_new(const struct fringe_decode_config *cfg, const struct fringe_image *img,
				unsigned threads);
/* Seconds one frame takes, or -1 on failure (printed). */
double bench_e2e_run(struct bench_e2e *e, const struct fringe_image *img);
void bench_e2e_free(struct bench_e2e *e);

#ifdef __cplusplus
}
#endif

#endif
