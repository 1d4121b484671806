/* frontend.c - see frontend.h. */
#include "sim/frontend.h"

#include <errno.h>

size_t frontend_consume(const frontend *fe, const can_msg *frame, fe_event *ev, can_msg *replies, size_t max)
{
    return fe->ops->consume(fe->state, frame, ev, replies, max);
}

size_t frontend_frames_due(const frontend *fe, const loop_report *report, can_msg *out, size_t max)
{
    return fe->ops->frames_due(fe->state, report, out, max);
}

bool frontend_has_tick(const frontend *fe)
{
    return fe->ops->tick != NULL;
}

size_t frontend_tick(const frontend *fe, int64_t now_ns, can_msg *out, size_t max, int64_t *next_ns)
{
    if (fe->ops->tick == NULL) {
        *next_ns = INT64_MAX;
        return 0;
    }
    return fe->ops->tick(fe->state, now_ns, out, max, next_ns);
}

size_t frontend_final_frames(const frontend *fe, const loop_report *report, can_msg *out, size_t max)
{
    return fe->ops->final_frames(fe->state, report, out, max);
}

size_t frontend_filters(const frontend *fe, can_filter_rule *out, size_t max)
{
    return fe->ops->filters(fe->state, out, max);
}

double frontend_period_s(const frontend *fe)
{
    return fe->ops->period_s(fe->state);
}

uint64_t frontend_saturated(const frontend *fe)
{
    return fe->ops->saturated(fe->state);
}

void frontend_deliver(const fe_event *ev, loop *lp)
{
    switch (ev->kind) {
    case FE_COMMAND:
        loop_command_received(lp, &ev->cmd, ev->valid);
        break;
    case FE_CONTROL:
        if (ev->valid) {
            loop_control_received(lp, &ev->ctrl);
        }
        break;
    case FE_IGNORED:
        break;
    }
}

int frontend_fault(const frontend *fe, const fe_fault *f, can_msg *out, size_t max)
{
    return fe->ops->fault != NULL ? fe->ops->fault(fe->state, f, out, max) : -ENOTSUP;
}
