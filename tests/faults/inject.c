/* Fault injector for tests/e2e/kill_at_every_write.sh, loaded with
 * LD_PRELOAD into the fringe command. It counts the process's write(),
 * fsync(), fdatasync(), rename() and renameat2() calls (writes to stdin,
 * stdout and stderr are not counted) and, at call number FRINGE_FAULT_AT,
 * does FRINGE_FAULT_KIND:
 *   kill    SIGKILL (a power loss: nothing runs after it)
 *   int     SIGINT, then the call goes on (the command must stop at its next
 *           safe point)
 *   enospc  the call fails with ENOSPC (a full disk)
 *   eio     the call fails with EIO (a failing disk)
 * With FRINGE_FAULT_COUNT=FILE it only counts and appends the total to FILE
 * at exit, so the script knows how many points to try. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static atomic_long calls;

enum kind { NONE, KILL, INT, ENOSPC_, EIO_ };

/* 1 when this call is to fail with *err, 0 to go on (after a SIGINT, maybe). */
static int fault(int *err)
{
	static long at = -1;
	static enum kind kind = NONE;
	if (at < 0) {
		const char *a = getenv("FRINGE_FAULT_AT"), *k = getenv("FRINGE_FAULT_KIND");
		at = a ? atol(a) : 0;
		kind = !k ? NONE : !strcmp(k, "kill") ? KILL : !strcmp(k, "int") ? INT
			: !strcmp(k, "enospc") ? ENOSPC_ : !strcmp(k, "eio") ? EIO_ : NONE;
	}
	long n = atomic_fetch_add(&calls, 1) + 1;
	if (n != at)
		return 0;
	switch (kind) {
	case KILL:
		raise(SIGKILL);
		return 0;
	case INT:
		raise(SIGINT);
		return 0;
	case ENOSPC_:
		*err = ENOSPC;
		return 1;
	case EIO_:
		*err = EIO;
		return 1;
	default:
		return 0;
	}
}

#define REAL(name)                                                                                          \
	static __typeof__(&name) real_##name;                                                               \
	if (!real_##name)                                                                                   \
	real_##name = (__typeof__(&name))dlsym(RTLD_NEXT, #name)

ssize_t write(int fd, const void *buf, size_t n)
{
	REAL(write);
	int err;
	if (fd > 2 && fault(&err)) {
		errno = err;
		return -1;
	}
	return real_write(fd, buf, n);
}

int fsync(int fd)
{
	REAL(fsync);
	int err;
	if (fault(&err)) {
		errno = err;
		return -1;
	}
	return real_fsync(fd);
}

int fdatasync(int fd)
{
	REAL(fdatasync);
	int err;
	if (fault(&err)) {
		errno = err;
		return -1;
	}
	return real_fdatasync(fd);
}

int rename(const char *a, const char *b)
{
	REAL(rename);
	int err;
	if (fault(&err)) {
		errno = err;
		return -1;
	}
	return real_rename(a, b);
}

int renameat2(int da, const char *a, int db, const char *b, unsigned flags)
{
	REAL(renameat2);
	int err;
	if (fault(&err)) {
		errno = err;
		return -1;
	}
	return real_renameat2(da, a, db, b, flags);
}

/* A job started in the background of a script inherits SIGINT ignored, and
 * fringe leaves it so; the injected SIGINT stands for a terminal's Ctrl-C,
 * so the process starts with the default disposition, as in a foreground run. */
__attribute__((constructor)) static void foreground(void)
{
	signal(SIGINT, SIG_DFL);
}

__attribute__((destructor)) static void report(void)
{
	const char *f = getenv("FRINGE_FAULT_COUNT");
	if (!f)
		return;
	FILE *o = fopen(f, "a");
	if (o) {
		fprintf(o, "%ld\n", atomic_load(&calls));
		fclose(o);
	}
}
