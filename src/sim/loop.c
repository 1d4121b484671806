/* loop.c - see loop.h. */
#include "sim/loop.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>

#define TWO_PI 6.283185307179586

static void reset_run(loop *l)
{
    plant_reset(l->plant);
    td_feedback_reset(&l->estimate, plant_outputs_get(l->plant));
    l->limited = false;
    chan_reset(&l->actuator);
    chan_reset(&l->speed_sensor);
    chan_reset(&l->torque_sensor);
    l->speed_loop.integral = 0.0;
    if (l->internal_drive != NULL) {
        l->internal_drive->integral = 0.0;
    }
    if (l->ssi != NULL) {
        ssi_reset(l->ssi);
    }
    l->diverged = false;
    l->faults = 0;
    l->active = (loop_command){LOOP_MODE_COAST, 0.0, 0.0};
    l->have_valid = false;
    l->pending_valid = false;
    l->pending_rejected = false;
    l->periods_without_valid = 0;
    l->newest_valid_rx_ns = INT64_MIN;
    l->period = 0;
    l->state = l->cfg.wait_for_start ? LOOP_STATE_READY : LOOP_STATE_RUNNING;
}

static loop_fb_status feedback_status(const loop *l)
{
    if (l->state == LOOP_STATE_STOPPED || l->state == LOOP_STATE_READY || l->state == LOOP_STATE_INIT || l->diverged) {
        return LOOP_FB_STOPPED;
    }
    if (l->state == LOOP_STATE_FAULT) {
        return LOOP_FB_WATCHDOG;
    }
    return l->pending_rejected ? LOOP_FB_E2E_REJECT : l->limited ? LOOP_FB_LIMITED : LOOP_FB_OK;
}

/* The report of the plant as it is now; sensors are sampled once per period. */
static const loop_report *make_report(loop *l, double torque_motor_nm)
{
    const plant_outputs *y = plant_outputs_get(l->plant);
    loop_report *r = &l->last;
    r->period = l->period;
    r->tick = l->tick;
    r->t_s = y->t_s;
    r->state = l->state;
    r->fb_status = feedback_status(l);
    r->faults = l->faults;
    r->fault_inject = l->fault_inject;
    double speed = y->omega_top_rad_s, torque = y->torque_string_nm;
    if (l->estimating) {
        td_feedback_sample(&l->estimate, y, &speed, &torque);
    }
    r->meas_speed_rad_s = chan_process(&l->speed_sensor, speed);
    r->meas_torque_nm = chan_process(&l->torque_sensor, torque);
    const double turns = floor(y->phi_top_rad / TWO_PI);
    r->top_revolutions = (int64_t)turns;
    r->top_angle_rad = y->phi_top_rad - turns * TWO_PI;
    if (r->top_angle_rad >= TWO_PI) { /* rounding at an exact multiple: the next turn's start */
        r->top_angle_rad = 0.0;
        r->top_revolutions++;
    }
    r->bit_speed_rad_s = y->omega_bit_rad_s;
    r->bit_torque_nm = y->torque_bit_nm;
    r->bit_stuck = stuck_below(y->omega_bit_rad_s, l->cfg.stuck_speed_rad_s);
    r->ssi = l->ssi != NULL ? ssi_value(l->ssi) : (double)NAN;
    /* An axial model (plant.h: depth is 0 in the others) reports the bit's own WOB, ROP and depth;
     * before its first step it has none, and the applied weight stands for the WOB. A model with
     * a hook (rgd2dof, hook.mode = driller) reports the force in the string at the hook, and its
     * WOB from the start (0: off bottom). */
    const int axial = y->depth_m > 0.0;
    const double wob_n = axial && (y->t_s > 0.0 || y->hook_load_n > 0.0) ? y->wob_n : l->wob_n;
    r->wob_n = wob_n;
    r->rop_m_s = axial ? y->rop_m_s : 0.0;
    r->depth_m = axial ? y->depth_m : l->cfg.depth_m;
    r->hook_load_n = axial && y->hook_load_n > 0.0 ? y->hook_load_n
        : l->cfg.string_weight_n > wob_n           ? l->cfg.string_weight_n - wob_n
                                                   : 0.0;
    r->torque_motor_nm = torque_motor_nm;
    r->friction_scale = l->friction_scale;
    r->setpoint_rpm = l->setpoint_rpm;
    r->rx_commands = l->rx_commands;
    r->rx_rejected = l->rx_rejected;
    r->overruns = l->overruns;
    return r;
}

int loop_init(loop *l, const loop_config *cfg, plant *p, ssi *meter)
{
    if (cfg->steps_per_period == 0 || !(cfg->dt_s > 0.0) || cfg->cmd_timeout_periods == 0 || !(cfg->wob_n >= 0.0) ||
        !isfinite(cfg->wob_n) || !(cfg->friction_scale >= 0.0) || !isfinite(cfg->friction_scale) ||
        !isfinite(cfg->setpoint_rpm) || !(cfg->stuck_speed_rad_s > 0.0) || !isfinite(cfg->stuck_speed_rad_s) ||
        p == NULL) {
        return -EINVAL;
    }
    *l = (loop){.cfg = *cfg,
                .plant = p,
                .ssi = meter,
                .wob_n = cfg->wob_n,
                .friction_scale = cfg->friction_scale,
                .setpoint_rpm = cfg->setpoint_rpm};
    if (chan_init(&l->actuator, cfg->actuator_delay_periods, 0.0, 0.0, 0) < 0 ||
        chan_init(&l->speed_sensor, cfg->sensor_delay_periods, cfg->speed_noise_rad_s, cfg->speed_quantum_rad_s,
                  cfg->noise_seed) < 0 ||
        chan_init(&l->torque_sensor, cfg->sensor_delay_periods, cfg->torque_noise_nm, cfg->torque_quantum_nm,
                  cfg->noise_seed ^ 0x5DEECE66Du) < 0) {
        return -EINVAL;
    }
    td_feedback_init(&l->estimate, plant_params_get(p));
    l->estimating = td_feedback_on(plant_params_get(p)) != 0;
    drive_params speed = cfg->speed_loop;
    speed.source = DRIVE_SPEED;
    speed.speed_rpm = 0.0;
    speed.ramp_s = 0.0; /* the controller under test ramps its own setpoint */
    if (drive_init(&l->speed_loop, &speed) < 0) {
        return -EINVAL;
    }
    reset_run(l);
    make_report(l, 0.0);
    return 0;
}

void loop_use_internal_drive(loop *l, drive *d)
{
    l->internal_drive = d;
}

void loop_set_stop_flag(loop *l, const volatile sig_atomic_t *flag)
{
    l->stop_flag = flag;
}

void loop_set_step_observer(loop *l, loop_step_observer fn, void *ctx)
{
    l->observer = fn;
    l->observer_ctx = ctx;
}

void loop_command_received(loop *l, const loop_command *cmd, bool valid)
{
    l->rx_commands++;
    if (valid) {
        l->pending = *cmd;
        l->pending_valid = true;
        l->pending_rejected = false;
    } else {
        l->rx_rejected++;
        l->pending_rejected = true;
        l->faults |= LOOP_FAULT_E2E;
    }
}

void loop_command_received_at(loop *l, const loop_command *cmd, bool valid, int64_t rx_ns)
{
    loop_command_received(l, cmd, valid);
    if (valid && rx_ns > l->newest_valid_rx_ns) {
        l->newest_valid_rx_ns = rx_ns;
    }
}

void loop_control_received(loop *l, const loop_control *ctrl)
{
    l->control = *ctrl;
    l->have_control = true;
}

void loop_set_operating_point(loop *l, double wob_n, double friction_scale, double setpoint_rpm)
{
    if (isfinite(wob_n) && wob_n >= 0.0) {
        l->wob_n = wob_n;
    }
    if (isfinite(friction_scale) && friction_scale >= 0.0) {
        l->friction_scale = friction_scale;
    }
    if (isfinite(setpoint_rpm)) {
        l->setpoint_rpm = setpoint_rpm;
    }
}

void loop_overruns(loop *l, unsigned n)
{
    if (n > 0) {
        l->overruns += n;
        l->faults |= LOOP_FAULT_OVERRUN;
    }
}

void loop_bus_fault(loop *l)
{
    l->faults |= LOOP_FAULT_BUS;
}

static void apply_control(loop *l)
{
    if (!l->have_control) {
        return;
    }
    const loop_control *c = &l->control;
    l->have_control = false;
    if (isfinite(c->wob_n) && c->wob_n >= 0.0) {
        l->wob_n = c->wob_n;
    }
    if (isfinite(c->friction_scale) && c->friction_scale >= 0.0) {
        l->friction_scale = c->friction_scale;
    }
    l->fault_inject = c->fault_inject;
    switch (c->request) {
    case LOOP_REQ_START:
        if (l->state == LOOP_STATE_STOPPED) {
            reset_run(l); /* a stopped run starts afresh; a paused one resumes */
        }
        if (l->state != LOOP_STATE_FAULT) {
            l->state = LOOP_STATE_RUNNING;
        }
        break;
    case LOOP_REQ_STOP:
        l->state = LOOP_STATE_STOPPED;
        break;
    case LOOP_REQ_PAUSE:
        if (l->state == LOOP_STATE_RUNNING) {
            l->state = LOOP_STATE_READY;
        }
        break;
    case LOOP_REQ_RESET:
        reset_run(l);
        break;
    case LOOP_REQ_NOP:
        break;
    }
}

static void run_watchdog(loop *l, bool answered)
{
    if (answered) {
        l->periods_without_valid = 0;
        if (l->state == LOOP_STATE_FAULT && !l->cfg.resume_needs_reset && !l->diverged) {
            l->state = LOOP_STATE_RUNNING;
            l->faults &= ~LOOP_FAULT_WATCHDOG;
        }
        return;
    }
    /* the timeout counts periods in which commands drive the plant: a paused or
     * waiting emulator, or one turned by its internal drive, expects none */
    if (l->internal_drive != NULL || (l->state != LOOP_STATE_RUNNING && l->state != LOOP_STATE_FAULT)) {
        return;
    }
    if (l->periods_without_valid < UINT32_MAX) {
        l->periods_without_valid++;
    }
    if (l->state == LOOP_STATE_RUNNING && l->periods_without_valid >= l->cfg.cmd_timeout_periods) {
        l->state = LOOP_STATE_FAULT;
        l->faults |= LOOP_FAULT_WATCHDOG;
        l->watchdog_trips++;
    }
}

/* Sets the motor torque of one plant step into u, given the command in force. */
static void motor_torque(loop *l, const loop_command *cmd, double delayed_torque_nm, plant_input *u)
{
    const plant_outputs *y = plant_outputs_get(l->plant);
    u->torque_fn = NULL;
    u->torque_ctx = NULL;
    switch (cmd->mode) {
    case LOOP_MODE_TORQUE:
        u->torque_motor_nm = delayed_torque_nm;
        return;
    case LOOP_MODE_SPEED:
        l->speed_loop.prm.speed_rpm = plant_rpm(cmd->speed_rad_s);
        drive_apply(&l->speed_loop, y->t_s, y->omega_top_rad_s, l->cfg.dt_s, u);
        return;
    case LOOP_MODE_COAST:
        break;
    }
    u->torque_motor_nm = 0.0;
}

const loop_report *loop_period(loop *l)
{
    return loop_period_since(l, INT64_MAX);
}

/* Checks the plant's outputs; a divergence freezes the plant (loop_plant_fault). true when sane. */
static bool plant_sane(loop *l, const plant_outputs *y)
{
    if (plant_outputs_check(y, &l->fault) == 0) {
        return true;
    }
    l->diverged = true;
    l->fault_period = l->period + 1u;
    l->state = LOOP_STATE_FAULT;
    l->faults |= LOOP_FAULT_PLANT;
    return false;
}

/* The period's plant steps under cmd (delayed: its torque after the actuator channel); returns the
 * motor torque applied in the last step. */
static double run_steps(loop *l, const loop_command *cmd, double delayed)
{
    plant_input u = PLANT_INPUT_INIT;
    u.wob_n = l->wob_n;
    u.friction_scale = l->friction_scale;
    double applied = 0.0;
    for (unsigned i = 0; i < l->cfg.steps_per_period; i++) {
        if (l->internal_drive != NULL && l->state == LOOP_STATE_RUNNING) {
            const plant_outputs *y = plant_outputs_get(l->plant);
            drive_apply(l->internal_drive, y->t_s, y->omega_top_rad_s, l->cfg.dt_s, &u);
        } else {
            motor_torque(l, cmd, delayed, &u);
        }
        (void)plant_step(l->plant, &u, l->cfg.dt_s); /* dt fixed at creation: cannot fail */
        const plant_outputs *y = plant_outputs_get(l->plant);
        applied = y->torque_motor_nm;
        l->limited = l->limited || y->torque_limited != 0;
        if (l->observer != NULL) {
            if (!plant_sane(l, y)) { /* no diverged row reaches the observer */
                break;
            }
            l->observer(l->observer_ctx, y);
        }
        if (l->stop_flag != NULL && *l->stop_flag != 0) {
            break;
        }
    }
    return applied;
}

/* The command the plant runs on in this state (the fail-safe's in FAULT). */
static loop_command command_in_force(const loop *l)
{
    if (l->state != LOOP_STATE_FAULT) {
        return l->active;
    }
    switch (l->cfg.failsafe) {
    case LOOP_FAILSAFE_COAST:
        return (loop_command){LOOP_MODE_COAST, 0.0, 0.0};
    case LOOP_FAILSAFE_BRAKE:
        return (loop_command){LOOP_MODE_SPEED, 0.0, 0.0};
    case LOOP_FAILSAFE_HOLD:
        break;
    }
    return l->active;
}

const loop_report *loop_period_since(loop *l, int64_t since_ns)
{
    l->tick++;
    apply_control(l);
    if (l->pending_valid) {
        l->active = l->pending;
        l->have_valid = true;
    }
    run_watchdog(l, l->pending_valid || l->newest_valid_rx_ns >= since_ns);
    l->pending_valid = false;

    if ((l->state != LOOP_STATE_RUNNING && l->state != LOOP_STATE_FAULT) || l->diverged) {
        const loop_report *r = make_report(l, 0.0);
        l->pending_rejected = false;
        return r;
    }
    const loop_command cmd = command_in_force(l);
    /* the actuator delay acts on the torque command as the drive sent it */
    const double delayed = chan_process(&l->actuator, cmd.mode == LOOP_MODE_TORQUE ? cmd.torque_nm : 0.0);
    const double applied = run_steps(l, &cmd, delayed);
    const plant_outputs *y = plant_outputs_get(l->plant);
    if (!l->diverged) {
        (void)plant_sane(l, y);
    }
    if (l->ssi != NULL) {
        ssi_push(l->ssi, y->omega_bit_rad_s, y->omega_top_rad_s);
    }
    l->period++;
    const loop_report *r = make_report(l, applied);
    l->pending_rejected = false;
    l->limited = false;
    return r;
}

const plant_fault *loop_plant_fault(const loop *l, uint64_t *period)
{
    if (period != NULL) {
        *period = l->diverged ? l->fault_period : 0u;
    }
    return l->diverged ? &l->fault : NULL;
}

const loop_report *loop_last_report(const loop *l)
{
    return &l->last;
}

const loop_report *loop_stop(loop *l)
{
    l->state = l->diverged ? LOOP_STATE_FAULT : LOOP_STATE_STOPPED; /* the last word on a diverged run */
    l->last.state = l->state;
    l->last.fb_status = LOOP_FB_STOPPED;
    return &l->last;
}
