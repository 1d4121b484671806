/*
 * malloc_count.c - LD_PRELOAD counter of heap allocations in a realtime loop (make bench).
 *
 *   LD_PRELOAD=build/bench/malloc_count.so MALLOC_COUNT_OUT=FILE drillhil run --clock realtime ...
 *
 * Counts every malloc, calloc and realloc (glibc's own calls included: fopen, printf's
 * buffers, getaddrinfo...). The loop is the span from the first to the last
 * clock_nanosleep(TIMER_ABSTIME) the program makes (sim/clock.c sleeps there once per
 * period), so that start-up before the first deadline and shutdown after the last one are
 * not counted, whatever they allocate. At exit it writes one line to MALLOC_COUNT_OUT (else
 * stderr):
 *   malloc_count: total=N loop=M sleeps=S
 * and, for each of the first MC_SITES allocations in the loop, where it was called from:
 *   malloc_count: site FUNC OBJECT+0xOFFSET      (addr2line -f -e OBJECT 0xOFFSET)
 * The counters are atomics: the process may have threads. The real allocator is glibc's
 * __libc_malloc & co., so no dlsym() call (which itself allocates) is needed.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdatomic.h>
#include <stdint.h>
#include <sys/syscall.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#define MC_SITES 8

extern void *__libc_malloc(size_t size);
extern void *__libc_calloc(size_t n, size_t size);
extern void *__libc_realloc(void *ptr, size_t size);

/* LD_PRELOAD library: process-wide state is what it measures. */
static atomic_ulong mc_total;
static atomic_ulong mc_sleeps;
static atomic_ulong mc_at_first_sleep; /* total at the first sleep, + 1 (0 = no sleep yet) */
static atomic_ulong mc_at_last_sleep;
static void *mc_site[MC_SITES];
static atomic_uint mc_n_sites;

/* One allocation from caller: counted, and its call site kept when it is in the loop. */
static void mc_count(void *caller)
{
    atomic_fetch_add(&mc_total, 1);
    if (atomic_load(&mc_at_first_sleep) != 0) {
        const unsigned i = atomic_fetch_add(&mc_n_sites, 1);
        if (i < MC_SITES) {
            mc_site[i] = caller;
        }
    }
}

void *malloc(size_t size)
{
    mc_count(__builtin_return_address(0));
    return __libc_malloc(size);
}

void *calloc(size_t nmemb, size_t size)
{
    mc_count(__builtin_return_address(0));
    return __libc_calloc(nmemb, size);
}

void *realloc(void *ptr, size_t size)
{
    mc_count(__builtin_return_address(0));
    return __libc_realloc(ptr, size);
}

/* The loop's clock: each absolute sleep moves the end of the measured span. The sleep itself
 * is the system call (the symbol replaced is glibc's), with clock_nanosleep's return convention. */
int clock_nanosleep(clockid_t clock_id, int flags, const struct timespec *req, struct timespec *rem)
{
    if ((flags & TIMER_ABSTIME) != 0) {
        const unsigned long now = atomic_load(&mc_total);
        unsigned long none = 0;
        if (atomic_compare_exchange_strong(&mc_at_first_sleep, &none, now + 1)) {
            atomic_store(&mc_n_sites, 0); /* sites recorded before the loop do not count */
        }
        atomic_store(&mc_at_last_sleep, now);
        atomic_fetch_add(&mc_sleeps, 1);
    }
    return syscall(SYS_clock_nanosleep, clock_id, flags, req, rem) == 0 ? 0 : errno;
}

/* Where an allocation in the loop came from, as addr2line wants it. */
static void mc_print_site(FILE *out, void *addr)
{
    Dl_info info;
    if (dladdr(addr, &info) != 0 && info.dli_fname != NULL) {
        fprintf(out, "malloc_count: site %s %s+0x%lx\n", info.dli_sname != NULL ? info.dli_sname : "?", info.dli_fname,
                (unsigned long)((uintptr_t)addr - (uintptr_t)info.dli_fbase));
    } else {
        fprintf(out, "malloc_count: site ? %p\n", addr);
    }
}

__attribute__((destructor)) static void mc_report(void)
{
    const unsigned long first = atomic_load(&mc_at_first_sleep);
    const unsigned long loop = first == 0 ? 0 : atomic_load(&mc_at_last_sleep) - (first - 1);
    const char *path = getenv("MALLOC_COUNT_OUT");
    FILE *out = path != NULL ? fopen(path, "w") : NULL;
    FILE *to = out != NULL ? out : stderr;
    fprintf(to, "malloc_count: total=%lu loop=%lu sleeps=%lu\n", atomic_load(&mc_total), loop, atomic_load(&mc_sleeps));
    const unsigned n = atomic_load(&mc_n_sites);
    for (unsigned i = 0; i < n && i < MC_SITES && i < loop; i++) {
        mc_print_site(to, mc_site[i]);
    }
    if (out != NULL) {
        fclose(out);
    }
}
