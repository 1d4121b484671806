/*
 * frontend_dbc.h - the DBC I/O map (sim/iomap.h) as a front end (sim/frontend.h).
 *
 * Its command message (TD_CMD by default) is a command event and ends a period; its
 * control message (EMU_CTRL) is a control event; every other frame is ignored. The
 * frames due are iomap_encode_due's, the final frame is the status message
 * (EMU_STATUS) when bound, and the receive filters pass exactly the command and
 * control identifiers. It answers nothing in the receive path.
 */
#ifndef DRILLHIL_SIM_FRONTEND_DBC_H
#define DRILLHIL_SIM_FRONTEND_DBC_H

#include "sim/frontend.h"
#include "sim/iomap.h"

/** Makes fe the front end of m (set up by iomap_init; it must outlive fe). */
void frontend_dbc(frontend *fe, iomap *m);

#endif
