/* FUZZ_FAIL(why): a broken invariant in a fuzz target; prints where and
 * aborts (so libFuzzer keeps the input as a crash). */
#ifndef TESTS_FUZZ_CHECK_H
#define TESTS_FUZZ_CHECK_H
#include <stdio.h>
#include <stdlib.h>
#define FUZZ_FAIL(why)                                                                       \
	do {                                                                                 \
		fprintf(stderr, "%s:%d: fuzz invariant broken: %s\n", __FILE__, __LINE__, why); \
		abort();                                                                     \
	} while (0)
#endif
