/*
 * memcheck_probe.c - the fault `make memcheck-selftest` plants (LD_PRELOAD) to see that `make
 * memcheck` fails on it: MEMCHECK_PROBE=PROGRAM:leak loses a 16-byte block at the start of
 * PROGRAM (drillhil, drive-fw), PROGRAM:read reads one byte past one. Other programs are left alone.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <stdlib.h>
#include <string.h>

static volatile char sink; /* the invalid read is not optimised away */

__attribute__((constructor)) static void probe(void)
{
    const char *what = getenv("MEMCHECK_PROBE");
    const size_t n = strlen(program_invocation_short_name);
    if (what == NULL || strncmp(what, program_invocation_short_name, n) != 0 || what[n] != ':') {
        return;
    }
    char *p = malloc(16);
    if (p == NULL) {
        return;
    }
    if (strcmp(&what[n + 1], "read") == 0) {
        // NOLINTNEXTLINE(clang-analyzer-core.uninitialized.Assign): the planted invalid read
        sink = p[16];
        free(p);
    }
    /* leak: p goes out of scope unfreed, no pointer to it left */
} // NOLINT(clang-analyzer-unix.Malloc): the planted leak
