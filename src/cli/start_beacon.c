/* start_beacon.c - see start_beacon.h. */
#include "cli/start_beacon.h"

#include <errno.h>
#include <string.h>

void sb_init(start_beacon *b, const can_msg *frames, size_t n, int64_t now_ns)
{
    b->n = n < FE_MAX_FRAMES ? n : FE_MAX_FRAMES;
    memcpy(b->frames, frames, b->n * sizeof frames[0]);
    b->next_ns = now_ns + SB_PERIOD_NS;
    b->repeats = 0;
}

int64_t sb_wait_us(const start_beacon *b, int64_t now_ns, int64_t max_us)
{
    const int64_t left_us = b->next_ns > now_ns ? (b->next_ns - now_ns + 999) / 1000 : 0;
    return left_us < max_us ? left_us : max_us;
}

int sb_tick(start_beacon *b, can_socket *sock, int64_t now_ns)
{
    if (now_ns < b->next_ns) {
        return 0;
    }
    b->next_ns = now_ns + SB_PERIOD_NS;
    b->repeats++;
    for (size_t i = 0; i < b->n; i++) {
        const int rc = can_socket_send(sock, &b->frames[i], SB_SEND_WAIT_US);
        if (rc < 0 && rc != -ENOBUFS && rc != -ENETDOWN) {
            return rc;
        }
    }
    return 0;
}
