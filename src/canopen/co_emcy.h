/*
 * co_emcy.h - emergency messages of the node (prefix co_emcy_): the EMCY frame on
 * 0x080+N (CiA 301: bytes 0-1 error code, 2 the error register 0x1001, 3-7 zero), the
 * error objects it reports (0x603F error code, 0x1001 error register), and the EMCY
 * inhibit time 0x1015 (100 us): an EMCY is sent no sooner than that after the last one;
 * those raised meanwhile wait in a queue of CO_EMCY_QUEUE (further ones are counted in
 * dropped, not sent). Time is injected: the monotonic wall clock's dt_us (co_emcy_process).
 *
 *     co_emcy e;  co_emcy_init(&e);
 *     co_emcy_raise(&e, &objs, node_id, CO_EMCY_HEARTBEAT, CO_ERR_REG_COMM);
 *     co_emcy_clear(&e, &objs, node_id);          after a fault reset: code 0x0000
 *     n = co_emcy_process(&e, &objs, dt_us, out, max);                   send out[0..n)
 */
#ifndef DRILLHIL_CANOPEN_CO_EMCY_H
#define DRILLHIL_CANOPEN_CO_EMCY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "canbus/can_msg.h"
#include "canopen/co_od.h"

#define CO_EMCY_ID 0x080u /* + node ID */
#define CO_EMCY_QUEUE 4u

/* CiA 301 / 402 error codes this node reports. */
#define CO_EMCY_HEARTBEAT 0x8130u    /* life guard or heartbeat error */
#define CO_EMCY_PDO_LENGTH 0x8210u   /* PDO not processed due to length error */
#define CO_EMCY_RPDO_TIMEOUT 0x8250u /* RPDO timeout */
#define CO_EMCY_INJECTED 0x5000u     /* device hardware: a fault injected by the test tool */

/* Error register (0x1001) bits. */
#define CO_ERR_REG_GENERIC 0x01u
#define CO_ERR_REG_CURRENT 0x02u
#define CO_ERR_REG_VOLTAGE 0x04u
#define CO_ERR_REG_TEMPERATURE 0x08u
#define CO_ERR_REG_COMM 0x10u
#define CO_ERR_REG_PROFILE 0x20u

typedef struct {
    can_msg queue[CO_EMCY_QUEUE];
    size_t n;
    bool inhibited;    /* an EMCY went out less than 0x1015 ago */
    uint32_t since_us; /* wall time since the last EMCY went out */
    uint64_t dropped;  /* raised while the queue was full */
} co_emcy;

/** No EMCY sent yet, none waiting. */
void co_emcy_init(co_emcy *e);

/** Sets 0x603F = code, 0x1001 |= generic | reg and queues the EMCY. */
void co_emcy_raise(co_emcy *e, co_objs *o, uint8_t node_id, uint16_t code, uint8_t reg);

/** Clears 0x603F and 0x1001 and queues the "error reset" EMCY (code 0). */
void co_emcy_clear(co_emcy *e, co_objs *o, uint8_t node_id);

/** The EMCY frame of code with the error register in force into *out (the caller sends it now). */
void co_emcy_frame(const co_objs *o, uint8_t node_id, uint16_t code, can_msg *out);

/** An EMCY went out now outside the queue (co_emcy_frame): the inhibit time starts. */
void co_emcy_sent(co_emcy *e);

/** dt_us of wall time passed: the queued EMCYs 0x1015 lets out now (at most max); returns how many. */
size_t co_emcy_process(co_emcy *e, const co_objs *o, uint32_t dt_us, can_msg *out, size_t max);

#endif
