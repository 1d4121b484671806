/*
 * can_echo.c - the floor of the response bench (make bench): the least a program can do to
 * answer a TD_CMD, and so the bus's and the kernel's share of any emulator's response time.
 *
 *   can_echo IFACE
 *
 * A blocking raw socket that receives only TD_CMD (0x101) and writes each frame straight
 * back as TD_FB (0x181), data unchanged (no decoding, no E2E, no model): one read() and one
 * write() per command. Runs until a signal ends it; exit 1 on a socket error, 2 on bad usage.
 */
#include <errno.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

#define TD_CMD_ID 0x101u
#define TD_FB_ID 0x181u

int main(int argc, char **argv)
{
    if (argc != 2 || strlen(argv[1]) >= IFNAMSIZ) {
        fprintf(stderr, "usage: can_echo IFACE\n");
        return 2;
    }
    const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    const struct can_filter flt = {TD_CMD_ID, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
    struct sockaddr_can addr = {.can_family = AF_CAN, .can_ifindex = (int)if_nametoindex(argv[1])};
    if (fd < 0 || addr.can_ifindex == 0 || setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &flt, sizeof flt) < 0 ||
        bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        fprintf(stderr, "can_echo: %s: %s\n", argv[1], strerror(errno));
        return 1;
    }
    /* SIGTERM's default action ends the program: there is nothing to flush */
    for (;;) {
        struct can_frame f;
        if (read(fd, &f, sizeof f) != (ssize_t)sizeof f) {
            break;
        }
        f.can_id = TD_FB_ID;
        if (write(fd, &f, sizeof f) != (ssize_t)sizeof f) {
            break;
        }
    }
    fprintf(stderr, "can_echo: %s: %s\n", argv[1], strerror(errno));
    return 1;
}
