/*
 * co_pdo.h - the node's process data objects (prefix co_pdo_): four RPDOs and four
 * TPDOs laid out by their mapping parameters in the dictionary (co_od.h; remapped by
 * SDO, whose checks are co_od_write's).
 *
 * RPDOs: a frame on a valid RPDO's COB-ID, at least as long as its mapping, is
 * unpacked into the mapped objects: at once for event types (254/255), at the next
 * SYNC for synchronous ones (1..240), so that data received before a SYNC acts in the
 * period that SYNC starts. A shorter frame is dropped and counted; the first of a run of
 * them is reported (CO_PDO_RX_SHORT: the caller's EMCY 0x8210). Deadline
 * monitoring: an RPDO received once and then not for its event timer (sub 5, ms;
 * 0 = off) is reported once by co_pdo_rx_lost, until it arrives again.
 * TPDOs: synchronous types are sent on every n-th SYNC; event types (254/255) when
 * their data changed and the inhibit time (100 us) has passed, or when their event
 * timer (ms) expires, and once when the node becomes OPERATIONAL.
 * The caller calls these only in OPERATIONAL. Time is injected (dt_us). No allocation.
 *
 *     co_pdo p;  co_pdo_init(&p);
 *     co_pdo_rx(&p, &objs, &frame);   co_pdo_sync(&p, &objs);
 *     n = co_pdo_tx(&p, &objs, dt_us, out, max);   lost = co_pdo_rx_lost(&p, &objs, dt_us);
 */
#ifndef DRILLHIL_CANOPEN_CO_PDO_H
#define DRILLHIL_CANOPEN_CO_PDO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "canbus/can_msg.h"
#include "canopen/co_od.h"

typedef struct {
    uint8_t pending[CO_PDO_COUNT][8]; /* synchronous RPDO data waiting for the SYNC */
    bool has_pending[CO_PDO_COUNT];
    bool rx_seen[CO_PDO_COUNT]; /* deadline monitoring runs once an RPDO came */
    uint32_t rx_elapsed_us[CO_PDO_COUNT];
    uint64_t rx_short;            /* RPDO frames shorter than their mapping */
    bool short_run[CO_PDO_COUNT]; /* the last frame of that RPDO was short */
    unsigned syncs[CO_PDO_COUNT]; /* SYNCs counted towards a TPDO's type */
    bool sync_due[CO_PDO_COUNT];
    uint32_t tx_event_us[CO_PDO_COUNT];
    uint32_t tx_inhibit_us[CO_PDO_COUNT];
    uint8_t last[CO_PDO_COUNT][8]; /* event TPDOs: the data last sent */
    bool sent[CO_PDO_COUNT];
} co_pdo;

/** Clears every PDO's state (start, NMT reset, entering OPERATIONAL). */
void co_pdo_init(co_pdo *p);

/* The predefined connection set's PDO COB-IDs (+ node ID): PDO n at base + 0x100 (n - 1). */
#define CO_TPDO1_ID 0x180u
#define CO_RPDO1_ID 0x200u

#define CO_PDO_RX_NONE (-1)    /* not an RPDO of this node */
#define CO_PDO_RX_SHORT (-2)   /* shorter than its mapping, the first of a run: dropped, to report */
#define CO_PDO_RX_DROPPED (-3) /* shorter than its mapping again: dropped */

/** A received frame: the RPDO number 0..3 it was taken for, or CO_PDO_RX_*. */
int co_pdo_rx(co_pdo *p, co_objs *o, const can_msg *f);

/** A SYNC: synchronous RPDO data takes effect, synchronous TPDOs count it. */
void co_pdo_sync(co_pdo *p, co_objs *o);

/** dt_us passed since the last call: the TPDO frames due now (at most max); returns how many. */
size_t co_pdo_tx(co_pdo *p, const co_objs *o, uint32_t dt_us, can_msg *out, size_t max);

/** dt_us passed: bit n set for RPDO n+1 when it is overdue now (reported once). */
unsigned co_pdo_rx_lost(co_pdo *p, const co_objs *o, uint32_t dt_us);

/** The bytes of a mapping (its entries' bits / 8). */
size_t co_pdo_map_bytes(const co_pdo_map *m);

#endif
