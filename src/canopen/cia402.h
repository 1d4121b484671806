/*
 * cia402.h - the CiA 402 power drive system of the node (prefix cia402_): the state
 * machine driven by the controlword 0x6040 and shown in the statusword 0x6041, the
 * modes of operation, and the drive's actual values, on the dictionary (co_od.h).
 *
 * States and statusword (bits 0-3, 5, 6; bit 4 voltage enabled, bit 9 remote, bit 10
 * target reached, bit 11 internal limit active: the torque was clamped by 0x6072, or the plant's
 * top drive clipped it to its envelope in the period last reported, TD_FbStatus LIMITED on the
 * DBC path, cia402_actuals):
 *   NOT READY TO SWITCH ON 0x00 -> SWITCH ON DISABLED 0x40 (at once)
 *   READY TO SWITCH ON 0x21, SWITCHED ON 0x23, OPERATION ENABLED 0x27,
 *   QUICK STOP ACTIVE 0x07, FAULT REACTION ACTIVE 0x0F, FAULT 0x08.
 * Controlword commands (bits 7, 3-0): shutdown 0xxx x110, switch on 0xxx 0111, enable
 * operation 0xxx 1111, disable voltage 0xxx xx0x, quick stop 0xxx x01x, disable
 * operation 0xxx 0111 (from OPERATION ENABLED); fault reset: the rising edge of bit 7.
 *
 * What the drive does with the motor (cia402_command, at each SYNC, for the period it starts):
 *   OPERATION ENABLED, in the mode in force (0x6061): a new 0x6060 takes effect, and shows in
 *   0x6061, when the drive has that mode (co_od_mode_supported); otherwise the mode stays:
 *     10 CST  torque 0x6071 (per mille of 0x6076), clamped to +-0x6072;
 *      4 PT   the same target reached at 0x6087 per mille per s;
 *      9 CSV  speed 0x60FF, closed by the emulator's own PI (the loop's speed loop:
 *             drive.kp, drive.ki, limit drive.torque_max);
 *      3 PV   the same target reached at 0x6083 (away from 0) / 0x6084 (towards 0);
 *             bit 10 target reached: the actual speed 0x606C within 0x606D of 0x60FF for 0x606E ms;
 *             bit 12 speed: 0x606C within 0x606F of 0 for 0x6070 ms (times of the plant);
 *      1 PP   the rising edge of controlword bit 4 takes 0x607A as the new set-point (bit 6: relative
 *             to the preceding target; bit 5: at once, else after the move in progress, one
 *             buffered), acknowledged by statusword bit 12 until bit 4 clears; a trapezoidal
 *             profile (0x6081 speed, 0x6083/0x6084) is followed by the speed command: the profile's
 *             speed + PP_KP_PER_S x the position error; bit 10 target reached: the profile done and
 *             0x6064 within 0x6067 of the target for 0x6068 ms. 0x60F2 bits 0-1 say what a relative
 *             set-point adds to: 0 the preceding target, 1 the position demand value 0x6062 (the
 *             profile's position), 2 the position actual value 0x6064. A target beyond the software
 *             limits 0x607D is cut to them (bit 11 internal limit active until the next set-point).
 *             0x60F4 = 0x6062 - 0x6064 of the period's end (cia402_actuals); bit 13 following error:
 *             |0x60F4| > 0x6065 for 0x6066 ms (0x6065 = 0xFFFFFFFF: never), shown only (no fault).
 *      6 HM   no motion (the speed ramps to 0 at 0x6084); the rising edge of controlword bit 4
 *             starts the homing of 0x6098: 35 and 37 make the current position the home, 0x6064
 *             = 0x607C at once; 0 (no homing required) leaves 0x6064 as it is. Statusword (bits
 *             13 12 10, CiA 402): 0 0 1 not started, 0 1 1 homing attained; these methods finish in
 *             the period they start and never fail (bit 13 homing error stays 0).
 *   Halt (controlword bit 8, in every mode, as 0x605D = 1): PP, PV, HM and CSV ramp the speed to 0
 *     at 0x6084, PT and CST the torque to 0 at 0x6087; bit 10 once there; the drive stays in
 *     OPERATION ENABLED and resumes the mode when bit 8 clears.
 *   QUICK STOP ACTIVE (every mode): the speed setpoint ramps to 0 at 0x6085 (0x605A 2, 6; 1, 5: at
 *     0x6084); once it is 0 and the shaft turns slower than 1 rpm, SWITCH ON DISABLED
 *     (0x605A 1, 2; 3, 4 as 2) or it stays (5, 6); 0x605A 0 coasts at once.
 *   A profile mode (re)starts from the actual speed and torque on entering OPERATION
 *   ENABLED or on a mode change. Every other state coasts (no torque). A fault (cia402_fault) coasts in
 *   FAULT REACTION ACTIVE until the period in progress ends (cia402_period_end) or, when no
 *   period ends (SYNC stopped in --clock sync), for one period of wall time (cia402_wall); then
 *   FAULT until a fault reset.
 * Ramps and slopes advance by the time the caller says elapsed (the plant's time: a period per
 * period, however many SYNCs came in it), never by a count of calls.
 * Velocities are in velocity units of cfg.velocity_unit_rpm (0.01 rpm by default),
 * positions in increments (0x608F per revolution), torques in per mille of 0x6076 (mN.m).
 * No allocation; every call is O(1).
 */
#ifndef DRILLHIL_CANOPEN_CIA402_H
#define DRILLHIL_CANOPEN_CIA402_H

#include <stdbool.h>
#include <stdint.h>

#include "canopen/co_od.h"
#include "loop_io.h"

typedef enum {
    CIA402_NOT_READY,
    CIA402_SWITCH_ON_DISABLED,
    CIA402_READY,
    CIA402_SWITCHED_ON,
    CIA402_OP_ENABLED,
    CIA402_QUICK_STOP,
    CIA402_FAULT_REACTION,
    CIA402_FAULT,
} cia402_state;

typedef struct {
    double velocity_unit_rpm; /* one velocity unit [rpm], > 0 */
} cia402_config;

typedef struct {
    cia402_config cfg;
    cia402_state state;
    bool reset_bit;     /* controlword bit 7 as last seen */
    double ramp_rad_s;  /* PV and quick stop: the speed setpoint in force */
    double torque_pm;   /* PT: the torque setpoint in force [per mille] */
    double speed_rad_s; /* the last actual speed */
    bool limited;       /* the torque was clamped this period (0x6072, PP: 0x607D) */
    bool plant_limited; /* the top drive's envelope clipped the command in the period last reported */
    bool target_reached;
    bool bit12, bit13;          /* the mode-specific statusword bits of this period */
    bool homed;                 /* homing attained (since the last start of a homing) */
    bool cw_bit4;               /* controlword bit 4 as last seen (homing start, PP new set-point) */
    bool bit4_edge;             /* its rising edge since the last period started (taken by the next) */
    bool pp_acked;              /* PP: the set-point of bit 4's last rising edge taken (statusword bit 12) */
    bool pp_moving;             /* PP: a move to pp_target in progress */
    bool pp_buffered;           /* PP: a set-point waits behind it (pp_next) */
    int64_t pp_target, pp_next; /* PP: targets [increments] */
    double pp_pos;              /* PP: the profile's position setpoint [increments] */
    double pp_vel;              /* PP: the profile's speed [increments/s] */
    double window_s;            /* PV: time the actual speed has been within 0x606D of 0x60FF */
    double still_s;             /* PV: time the actual speed has been within 0x606F of 0 */
    double follow_s;            /* PP: time the following error has been beyond 0x6065 */
    double pp_dt;               /* PP: the plant's time the profile advanced since the last actuals */
    bool pp_active;             /* PP: the last command was the profile's (0x6062, 0x60F4 follow it) */
    bool pp_following;          /* PP: statusword bit 13 as the last actual values judged it */
    bool pp_limited;            /* PP: the last set-point was cut to the software limits 0x607D */
    int64_t raw_position;       /* the encoder's count [increments] before the home offset */
    int64_t home_shift;         /* 0x6064 = raw_position + home_shift (homing sets it) */
    int8_t mode;                /* the mode in force (0x6061; a change starts the profiles afresh) */
    uint32_t reaction_us;       /* wall time spent in FAULT REACTION ACTIVE */
} cia402;

/** NOT READY TO SWITCH ON; the statusword in o follows. */
void cia402_init(cia402 *d, const cia402_config *cfg, co_objs *o);

/** Applies the controlword in o (a transition, or none) and updates the statusword. */
void cia402_control(cia402 *d, co_objs *o);

/** A fault (EMCY sent by the caller): FAULT REACTION ACTIVE, then FAULT. */
void cia402_fault(cia402 *d, co_objs *o);

/** Quick stop (0x6007 = 3 on a lost connection) or disable voltage (2): the transition it makes. */
void cia402_quick_stop(cia402 *d, co_objs *o);
void cia402_disable_voltage(cia402 *d, co_objs *o);

/**
 * The motor command for the period a SYNC starts (see above), the ramps advanced by elapsed_s
 * (>= 0: the time since they last advanced; 0 for a further SYNC in the same period); updates
 * the statusword.
 */
loop_command cia402_command(cia402 *d, co_objs *o, double elapsed_s);

/** Takes the actual values of report into 0x6064, 0x606C, 0x6077, and its fb_status LIMITED
 * (the drive's envelope clipped the command) into statusword bit 11 until the next report. */
void cia402_actuals(cia402 *d, co_objs *o, const loop_report *r);

/** A period of the plant ended: a fault reaction is complete. */
void cia402_period_end(cia402 *d, co_objs *o);

/** dt_us of wall time passed: a fault reaction older than period_us is complete. */
void cia402_wall(cia402 *d, co_objs *o, uint32_t dt_us, uint32_t period_us);

/** Whether the state is FAULT (a fault reset is expected). */
bool cia402_in_fault(const cia402 *d);

#endif
