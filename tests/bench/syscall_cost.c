/*
 * syscall_cost.c - what one system call costs where it runs (make bench: on the host and in the
 * vcan0 guest), the unit of the native-kernel estimate of response_ratio (docs/performance.md).
 *
 *   syscall_cost [SECONDS]      (default 0.3 per figure)
 *
 * Prints one line, each figure the mean wall time of one call over batches of 100 for about
 * SECONDS:
 *   syscall_cost clock_gettime_ns=.. getppid_ns=.. unix_send_recv_ns=.. unix_echo_ns=..
 * clock_gettime(CLOCK_MONOTONIC) is a vDSO read on a native kernel and a trap in user-mode-linux;
 * getppid() the cheapest real system call; unix_send_recv a one-byte send() and its recv() on an
 * AF_UNIX datagram socket pair (two calls; a socket send that queues to a receiver, as a raw CAN
 * frame on vcan does); unix_echo half the round trip to a child process that answers each
 * message with a recv() and a send() (SOCK_SEQPACKET), as can_echo answers a TD_CMD: a blocked reader woken,
 * one read, one write. Exit 1 when a socket pair or the child cannot be had, 2 on bad usage.
 */
#include <stdio.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define BATCH 100

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

enum probe { PROBE_CLOCK, PROBE_GETPPID, PROBE_UNIX, PROBE_ECHO };

static void run_batch(enum probe what, const int *sv)
{
    struct timespec ts;
    char byte = 0;
    for (int i = 0; i < BATCH; i++) {
        switch (what) {
        case PROBE_CLOCK:
            clock_gettime(CLOCK_MONOTONIC, &ts);
            break;
        case PROBE_GETPPID:
            (void)getppid();
            break;
        case PROBE_ECHO: /* sv[0] is the child's peer: one datagram there and back */
            (void)send(sv[0], &byte, 1, 0);
            (void)recv(sv[0], &byte, 1, 0);
            break;
        case PROBE_UNIX:
        default:
            (void)send(sv[0], &byte, 1, 0);
            (void)recv(sv[1], &byte, 1, 0);
            break;
        }
    }
}

/* ns per call, the batches' own clock reads included once per batch (1 % with BATCH 100). */
static double cost_ns(enum probe what, const int *sv, double seconds)
{
    long n = 0;
    const double t0 = now_s();
    double t = t0;
    while (t - t0 < seconds) {
        run_batch(what, sv);
        n += BATCH;
        t = now_s();
    }
    return (t - t0) * 1e9 / (double)n;
}

/* Half the round trip [ns] to a child that echoes each datagram; < 0 when it cannot be had. */
static double echo_ns(double seconds)
{
    int sv[2]; /* SEQPACKET: datagrams, and the child's recv returns 0 once the parent closes its end */
    if (socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv) != 0) {
        return -1.0;
    }
    const pid_t pid = fork();
    if (pid == 0) {
        char byte;
        close(sv[0]);
        while (recv(sv[1], &byte, 1, 0) == 1 && send(sv[1], &byte, 1, 0) == 1) {
        }
        _exit(0);
    }
    close(sv[1]);
    const double ns = pid > 0 ? cost_ns(PROBE_ECHO, sv, seconds) / 2.0 : -1.0;
    close(sv[0]); /* the child's recv returns 0: it ends */
    if (pid > 0) {
        (void)waitpid(pid, NULL, 0);
    }
    return ns;
}

int main(int argc, char **argv)
{
    char *end = NULL;
    const double seconds = argc > 1 ? strtod(argv[1], &end) : 0.3;
    if (argc > 2 || (argc == 2 && (*end != '\0' || !(seconds > 0.0) || seconds > 60.0))) {
        fprintf(stderr, "usage: syscall_cost [SECONDS]   (0 < SECONDS <= 60, default 0.3)\n");
        return 2;
    }
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_DGRAM, 0, sv) != 0) {
        perror("syscall_cost: socketpair");
        return 1;
    }
    const double clk = cost_ns(PROBE_CLOCK, sv, seconds);
    const double ppid = cost_ns(PROBE_GETPPID, sv, seconds);
    const double unix_pair = cost_ns(PROBE_UNIX, sv, seconds);
    close(sv[0]);
    close(sv[1]);
    const double echo = echo_ns(seconds);
    if (echo < 0.0) {
        perror("syscall_cost: the echo child");
        return 1;
    }
    printf("syscall_cost clock_gettime_ns=%.0f getppid_ns=%.0f unix_send_recv_ns=%.0f unix_echo_ns=%.0f\n", clk, ppid,
           unix_pair, echo);
    return 0;
}
