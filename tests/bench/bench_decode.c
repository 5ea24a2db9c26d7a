/*
 * Decode benchmark (make bench): synthetic frames (tests/common camera
 * model, 16 distinct rows tiled to the full height) at 1024x768, 1280x960,
 * 1920x1080 and 4056x3040, decoded by fringe_decode_lines() on 1 thread and
 * on one thread per core (line bands), on the C path, on SSE4.1 where the
 * CPU has a better one, and on the best SIMD path this CPU has. Reports ns per pixel, frames per second, and the
 * ratios to three references timed in the same run on the same frame: a
 * memcpy of the frame, one plain RGB -> HSV pass of the library
 * (fringe_rgb_to_hsv_row) and one OpenCV cvtColor BGR -> HSV pass on one
 * thread (ratio_opencv_hsv, the outside yardstick); every repeat times all
 * of them in turn and the figures are medians over the repeats. Also
 * workspace and table bytes, and the cost of the colour stage
 * (fringe/colour.h): decode time with it on (and the surface colour plane) over off, 1 thread, best path,
 * the two timed alternately in the same run (median of the ratios,
 * colour_ratio). And the end-to-end time, frame -> heights + points +
 * surface colour through the host's band pipeline (e2e.cpp), per path and
 * thread count in the same repeats (e2e_ns_per_pixel, and ratio_e2e over
 * the decode alone). --json prints one JSON object.
 * Options: --json, --repeat N, --sizes WxH[,WxH...], --text-aarch64 BYTES.
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../libfringe/src/internal.h"
#include "common/frame.h"
#include "bench/e2e.h"
#include "bench/opencv_hsv.h"

static double now(void)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return t.tv_sec + t.tv_nsec * 1e-9;
}

static int cmp_d(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
	qsort(v, (size_t)n, sizeof(double), cmp_d);
	return n & 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct job {
	const struct fringe_decoder *dec;
	const struct fringe_image *img;
	const struct fringe_decode_out *out;
	uint32_t l0, l1;
	void *work;
	size_t ws;
	int32_t ret;
};

static void *run_job(void *p)
{
	struct job *j = p;

	j->ret = fringe_decode_lines(j->dec, j->img, j->l0, j->l1, j->work, j->ws, j->out);
	return NULL;
}

static double decode_once(const struct fringe_decoder *dec, const struct fringe_image *img,
			  const struct fringe_decode_out *out, struct job *jobs, int threads)
{
	pthread_t th[64];
	double t0 = now();
	int i;

	for (i = 0; i < threads; i++) {
		jobs[i].dec = dec;
		jobs[i].img = img;
		jobs[i].out = out;
		jobs[i].l0 = (uint32_t)((uint64_t)dec->lines * (uint64_t)i / (uint64_t)threads);
		jobs[i].l1 = (uint32_t)((uint64_t)dec->lines * (uint64_t)(i + 1) / (uint64_t)threads);
		if (i)
			pthread_create(&th[i], NULL, run_job, &jobs[i]);
	}
	run_job(&jobs[0]);
	for (i = 1; i < threads; i++)
		pthread_join(th[i], NULL);
	return now() - t0;
}

int main(int argc, char **argv)
{
	static const uint32_t def_sizes[][2] = {{1024, 768}, {1280, 960}, {1920, 1080}, {4056, 3040}};
	uint32_t sizes[16][2];
	int nsizes = 4, json = 0, repeat = 5, cores = (int)sysconf(_SC_NPROCESSORS_ONLN), s, a;
	long text_a64 = -1;
	static struct fringe_pattern pat;
	struct fringe_pattern_config pc = {0};
	char results[16384] = "";
	uint32_t paths[3];
	int npaths;
	size_t rl = 0;

	memcpy(sizes, def_sizes, sizeof(def_sizes));
	for (a = 1; a < argc; a++) {
		if (!strcmp(argv[a], "--json")) {
			json = 1;
		} else if (!strcmp(argv[a], "--repeat") && a + 1 < argc) {
			repeat = atoi(argv[++a]);
		} else if (!strcmp(argv[a], "--text-aarch64") && a + 1 < argc) {
			text_a64 = atol(argv[++a]);
		} else if (!strcmp(argv[a], "--sizes") && a + 1 < argc) {
			char *p = argv[++a];

			nsizes = 0;
			while (*p && nsizes < 16) {
				unsigned w, h;

				if (sscanf(p, "%ux%u", &w, &h) != 2)
					break;
				sizes[nsizes][0] = w;
				sizes[nsizes++][1] = h;
				p = strchr(p, ',');
				if (!p)
					break;
				p++;
			}
		} else {
			fprintf(stderr, "usage: %s [--json] [--repeat N] [--sizes WxH,...] [--text-aarch64 BYTES]\n", argv[0]);
			return 2;
		}
	}
	if (cores < 1)
		cores = 1;
	if (cores > 64)
		cores = 64;
	if (repeat < 1)
		repeat = 1;
	pc.width = 1024;
	pc.height = 768;
	if (fringe_pattern_init(&pat, &pc) < 0)
		return 1;
	/* the paths: C and the best this CPU has */
	npaths = 1;
	paths[0] = FRINGE_SIMD_C;
	if (fringe_simd_name(FRINGE_SIMD_SSE41) && fringe__simd_best() != FRINGE_SIMD_SSE41)
		paths[npaths++] = FRINGE_SIMD_SSE41; /* the x86-64 path below AVX2 */
	if (fringe_simd_name(FRINGE_SIMD_AUTO) && strcmp(fringe_simd_name(FRINGE_SIMD_AUTO), "c") != 0)
		paths[npaths++] = FRINGE_SIMD_AUTO;
	if (!json) {
		printf("libfringe %u.%u.%u decode benchmark (best path %s), %d cores, median of %d\n", FRINGE_VERSION_MAJOR,
		       FRINGE_VERSION_MINOR, FRINGE_VERSION_PATCH, fringe_simd_arch(), cores, repeat);
		printf("%-10s %-6s %3s %8s %8s %8s %8s %8s %9s %9s %8s %6s\n", "size", "simd", "thr", "ns/px", "fps",
		       "xmemcpy", "xhsv", "xcvhsv", "ws B/px", "speedup", "e2e", "xdec");
	}
	for (s = 0; s < nsizes; s++) {
		uint32_t W = sizes[s][0], H = sizes[s][1], y;
		struct frame_spec sp = {0};
		struct frame tile;
		struct fringe_image img;
		struct fringe_decode_config cfg;
		struct fringe_decoder dec[3];
		struct fringe_decode_out out = {0};
		size_t ws = 0, n = (size_t)W * H, i;
		uint8_t *data, *copy, *sv, *vv;
		uint16_t *hv;
		double *t_mem = malloc(sizeof(double) * (size_t)repeat), *t_hsv = malloc(sizeof(double) * (size_t)repeat);
		double *t_cv = malloc(sizeof(double) * (size_t)repeat), *t_dec[3][2], *t_e2e[3][2], m_mem, m_hsv, m_cv;
		struct bench_e2e *e2e[3][2];
		struct job jobs[64];
		int th[2] = {1, cores}, nth = cores > 1 ? 2 : 1, p, k, r;

		sp.pat = &pat;
		sp.width = W;
		sp.height = 16;
		sp.scale = 1003.0 / W; /* the pattern fills the frame */
		sp.cam.blur = 0.7;
		sp.cam.noise = 2;
		frame_make(&tile, &sp);
		data = malloc(3 * n);
		copy = malloc(3 * n);
		for (y = 0; y < H; y++)
			memcpy(data + (size_t)y * 3 * W, tile.data + (size_t)(y % 16) * tile.stride, 3 * W);
		img = (struct fringe_image){data, W, H, 3 * W, FRINGE_FMT_RGB888};
		frame_decode_config(&sp, &cfg);
		cfg.height = H;
		for (p = 0; p < npaths; p++) {
			cfg.simd = paths[p];
			if ((r = fringe_decoder_init(&dec[p], &cfg)) < 0) {
				fprintf(stderr, "init: %s\n", fringe_strerror(r));
				return 1;
			}
			ws = FRINGE__MAX(ws, fringe_decode_workspace_size(&dec[p]));
			for (k = 0; k < nth; k++) {
				t_dec[p][k] = malloc(sizeof(double) * (size_t)repeat);
				t_e2e[p][k] = malloc(sizeof(double) * (size_t)repeat);
				if (!(e2e[p][k] = bench_e2e_new(&cfg, &img, (unsigned)th[k])))
					return 1;
			}
		}
		out.phase_q16 = malloc(4 * n);
		out.flags = malloc(n);
		out.quality = malloc(n);
		hv = malloc(2 * (size_t)W);
		sv = malloc(W);
		vv = malloc(W);
		for (i = 0; i < 64; i++) {
			jobs[i].work = malloc(ws);
			jobs[i].ws = ws;
		}
		/* warm-up, then every repeat times each reference and each decode in turn */
		memcpy(copy, data, 3 * n);
		bench_opencv_hsv(data, W, H, 3 * W);
		for (p = 0; p < npaths; p++)
			for (k = 0; k < nth; k++) {
				decode_once(&dec[p], &img, &out, jobs, th[k]);
				if (bench_e2e_run(e2e[p][k], &img) < 0)
					return 1;
			}
		for (a = 0; a < repeat; a++) {
			double t0 = now();

			memcpy(copy, data, 3 * n);
			t_mem[a] = now() - t0;
			t0 = now();
			for (y = 0; y < H; y++)
				fringe_rgb_to_hsv_row(data + (size_t)y * 3 * W, FRINGE_FMT_RGB888, W, hv, sv, vv);
			t_hsv[a] = now() - t0;
			t_cv[a] = bench_opencv_hsv(data, W, H, 3 * W);
			for (p = 0; p < npaths; p++)
				for (k = 0; k < nth; k++) {
					t_dec[p][k][a] = decode_once(&dec[p], &img, &out, jobs, th[k]);
					for (i = 0; i < (size_t)th[k]; i++)
						if (jobs[i].ret < 0) {
							fprintf(stderr, "decode: %s\n", fringe_strerror(jobs[i].ret));
							return 1;
						}
					if ((t_e2e[p][k][a] = bench_e2e_run(e2e[p][k], &img)) < 0)
						return 1;
				}
		}
		m_mem = median(t_mem, repeat);
		m_hsv = median(t_hsv, repeat);
		m_cv = median(t_cv, repeat);
		for (p = 0; p < npaths; p++) {
			const char *name = fringe_simd_name(dec[p].cfg.simd);
			double t1 = median(t_dec[p][0], repeat);

			for (k = 0; k < nth; k++) {
				double tm = median(t_dec[p][k], repeat), te = median(t_e2e[p][k], repeat);

				if (!json)
					printf("%4ux%-5u %-6s %3d %8.2f %8.1f %8.1f %8.2f %8.2f %9.1f %9.2f %8.2f %6.2f\n", W, H, name,
					       th[k], tm * 1e9 / n, 1 / tm, tm / m_mem, tm / m_hsv, tm / m_cv, (double)ws / W, t1 / tm,
					       te * 1e9 / n, te / tm);
				rl += (size_t)snprintf(
					results + rl, sizeof(results) - rl,
					"%s{\"width\":%u,\"height\":%u,\"threads\":%d,\"ns_per_pixel\":%.3f,\"fps\":%.2f,"
					"\"ratio_memcpy\":%.2f,\"ratio_hsv\":%.3f,\"speedup\":%.3f,\"workspace_bytes\":%zu,"
					"\"workspace_bytes_per_px_width\":%.2f,\"memcpy_ns_per_pixel\":%.3f,"
					"\"hsv_ns_per_pixel\":%.3f,\"simd\":\"%s\",\"ratio_opencv_hsv\":%.3f,"
					"\"opencv_hsv_ns_per_pixel\":%.3f,\"e2e_ns_per_pixel\":%.3f,\"ratio_e2e\":%.3f}",
					rl ? "," : "", W, H, th[k], tm * 1e9 / n, 1 / tm, tm / m_mem, tm / m_hsv, t1 / tm, ws,
					(double)ws / W, m_mem * 1e9 / n, m_hsv * 1e9 / n, name, tm / m_cv, m_cv * 1e9 / n,
					te * 1e9 / n, te / tm);
			}
			for (k = 0; k < nth; k++) {
				free(t_dec[p][k]);
				free(t_e2e[p][k]);
				bench_e2e_free(e2e[p][k]);
			}
		}
		if (!json)
			printf("%4ux%-5u references: memcpy %.3f, own HSV row %.3f, OpenCV cvtColor HSV %.3f ns/px\n", W, H,
			       m_mem * 1e9 / n, m_hsv * 1e9 / n, m_cv * 1e9 / n);
		{ /* the colour stage: on against off, alternately */
			struct fringe_decoder dec_c;
			size_t ws_c;
			double *rt = malloc(sizeof(double) * (size_t)repeat), ratio;

			cfg.colour.on = 1;
			if ((r = fringe_decoder_init(&dec_c, &cfg)) < 0) {
				fprintf(stderr, "init (colour stage): %s\n", fringe_strerror(r));
				return 1;
			}
			ws_c = fringe_decode_workspace_size(&dec_c);
			free(jobs[0].work);
			jobs[0].work = malloc(ws_c);
			jobs[0].ws = ws_c;
			struct fringe_decode_out out_c = out;

			out_c.surface_rgb = malloc(3 * n); /* as the host asks for it */
			decode_once(&dec_c, &img, &out_c, jobs, 1);
			for (a = 0; a < repeat; a++) {
				double off = decode_once(&dec[npaths - 1], &img, &out, jobs, 1);

				rt[a] = decode_once(&dec_c, &img, &out_c, jobs, 1) / off;
			}
			free(out_c.surface_rgb);
			ratio = median(rt, repeat);
			if (!json)
				printf("%4ux%-5u   1 colour stage on / off: %.3f\n", W, H, ratio);
			rl += (size_t)snprintf(results + rl, sizeof(results) - rl,
					       ",{\"width\":%u,\"height\":%u,\"threads\":1,\"colour_ratio\":%.3f}", W, H, ratio);
			free(rt);
		}
		for (i = 0; i < 64; i++)
			free(jobs[i].work);
		free(out.phase_q16);
		free(out.flags);
		free(out.quality);
		free(hv);
		free(sv);
		free(vv);
		free(data);
		free(copy);
		free(t_mem);
		free(t_hsv);
		free(t_cv);
		frame_free(&tile);
	}
	if (json) {
		printf("{\"library\":\"libfringe\",\"version\":\"%u.%u.%u\",\"simd\":\"%s\",\"cores\":%d,\"repeat\":%d,"
		       "\"table_bytes\":%zu,\"text_bytes_aarch64\":%ld,\"results\":[%s]}\n",
		       FRINGE_VERSION_MAJOR, FRINGE_VERSION_MINOR, FRINGE_VERSION_PATCH, fringe_simd_arch(), cores, repeat,
		       fringe__table_bytes(), text_a64, results);
	} else {
		printf("tables: %zu bytes; .text of libfringe for aarch64: ", fringe__table_bytes());
		if (text_a64 >= 0)
			printf("%ld bytes\n", text_a64);
		else
			printf("not measured (no aarch64 build)\n");
		printf("targets: decode <= 3x one OpenCV HSV pass (xcvhsv) on the best path, <= 64 B workspace per px "
		       "of width, <= 64 KiB tables, 2-thread speed-up >= 1.8x, end-to-end (e2e ns/px: frame -> heights, "
		       "points, colour) <= 1.3x the decode (xdec)\n");
	}
	return 0;
}
