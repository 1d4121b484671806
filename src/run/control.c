/* control.c - see control.h. */
#include "run/control.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define EPS_S 1e-9
#define MAX_TOKENS 5u

/* The plant parameter configured by key, PLANT_PARAM_NONE when key names none. */
static plant_param param_of(const char *key)
{
    for (int i = PLANT_PARAM_NONE + 1; i < PLANT_PARAM_COUNT; i++) {
        if (strcmp(plant_param_key((plant_param)i), key) == 0) {
            return (plant_param)i;
        }
    }
    return PLANT_PARAM_NONE;
}

/* The plant's inputs that change during a run through the loop, not plant_set_param. */
static const char *wob_key(void)
{
    return sim_config_key_name(offsetof(sim_config, wob_n));
}

static const char *friction_scale_key(void)
{
    return sim_config_key_name(offsetof(sim_config, friction_scale));
}

int control_runtime_key(plant_model m, const char *key)
{
    if (key == NULL) {
        return 0;
    }
    if (strcmp(key, wob_key()) == 0 || strcmp(key, friction_scale_key()) == 0) {
        return 1;
    }
    const plant_param which = param_of(key);
    return which != PLANT_PARAM_NONE && plant_param_runtime(m, which);
}

/* "KEY cannot change during a run on MODEL (run-time keys: ...)" */
static int not_runtime(plant_model m, const char *key, char *msg, size_t msg_len)
{
    char keys[400];
    snprintf(keys, sizeof keys, "%s, %s", wob_key(), friction_scale_key());
    size_t used = strlen(keys);
    for (int i = PLANT_PARAM_NONE + 1; i < PLANT_PARAM_COUNT && used < sizeof keys; i++) {
        if (plant_param_runtime(m, (plant_param)i)) {
            const int w = snprintf(keys + used, sizeof keys - used, ", %s", plant_param_key((plant_param)i));
            used += w > 0 ? (size_t)w : 0u;
        }
    }
    snprintf(msg, msg_len, "%s cannot change during a run on %s (run-time keys: %s)", key, plant_model_name(m), keys);
    return -EINVAL;
}

int control_parse_set(const config *cfg, plant_model m, sim_config *scratch, const char *key, const char *value,
                      control_set *out, char *msg, size_t msg_len)
{
    const config_key *k = config_find(cfg, key);
    if (k == NULL) {
        snprintf(msg, msg_len, "%s: unknown key (see drillhil config)", key);
        return -ENOENT;
    }
    if (!control_runtime_key(m, key) || k->type != CONFIG_DOUBLE) {
        return not_runtime(m, key, msg, msg_len);
    }
    char why[200];
    const int rc = config_parse(k, scratch, value, why, sizeof why);
    if (rc < 0) {
        snprintf(msg, msg_len, "%s: %s", key, why);
        return rc;
    }
    memcpy(&out->value, (const char *)scratch + k->offset, sizeof out->value);
    out->param = param_of(key);
    out->kind = out->param != PLANT_PARAM_NONE ? CONTROL_SET_PLANT
        : strcmp(key, wob_key()) == 0          ? CONTROL_SET_WOB
                                               : CONTROL_SET_FRICTION_SCALE;
    return 0;
}

void control_none(control_chan *c)
{
    memset(c, 0, sizeof *c);
    c->fd = -1;
}

static bool all_digits(const char *s)
{
    for (; *s != '\0'; s++) {
        if (!isdigit((unsigned char)*s)) {
            return false;
        }
    }
    return true;
}

/* Binds a datagram socket at path into c->fd: 0 or -errno with msg. */
static int bind_path(control_chan *c, const char *path, char *msg, size_t msg_len)
{
    struct sockaddr_un a = {.sun_family = AF_UNIX};
    if (strlen(path) >= sizeof a.sun_path) {
        snprintf(msg, msg_len, "--control %s: a socket path has at most %zu characters", path, sizeof a.sun_path - 1u);
        return -EINVAL;
    }
    memcpy(a.sun_path, path, strlen(path) + 1u);
    c->fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (c->fd < 0 || bind(c->fd, (const struct sockaddr *)&a, sizeof a) < 0) {
        const int err = errno;
        snprintf(msg, msg_len, "--control %s: %s%s", path, strerror(err),
                 err == EADDRINUSE ? " (a socket of an earlier run? remove it)" : "");
        return -err;
    }
    snprintf(c->path, sizeof c->path, "%s", path);
    return 0;
}

int control_open(control_chan *c, const char *spec, const control_target *to, char *msg, size_t msg_len)
{
    control_none(c);
    c->to = *to;
    if (spec == NULL) {
        return 0;
    }
    if (spec[0] == '\0') {
        snprintf(msg, msg_len, "--control: needs a descriptor number or a socket path");
        return -EINVAL;
    }
    if (!all_digits(spec)) {
        return bind_path(c, spec, msg, msg_len);
    }
    const long fd = strtol(spec, NULL, 10);
    int type = 0;
    socklen_t len = sizeof type;
    if (fd > 1000000 || getsockopt((int)fd, SOL_SOCKET, SO_TYPE, &type, &len) < 0 || type != SOCK_DGRAM) {
        snprintf(msg, msg_len, "--control %s: not an open datagram socket (a socketpair(AF_UNIX, SOCK_DGRAM) end)",
                 spec);
        return -EINVAL;
    }
    c->fd = (int)fd;
    (void)fcntl(c->fd, F_SETFD, FD_CLOEXEC);
    return 0;
}

void control_close(control_chan *c)
{
    if (c->fd >= 0) {
        close(c->fd);
        if (c->path[0] != '\0') {
            unlink(c->path);
        }
    }
    c->fd = -1;
}

static double now_s(const control_chan *c)
{
    return loop_last_report(c->to.lp)->t_s;
}

static void answer(const control_chan *c, const struct sockaddr_un *to, socklen_t to_len, const char *text)
{
    const size_t n = strlen(text);
    if (to_len > (socklen_t)sizeof(sa_family_t)) {
        (void)sendto(c->fd, text, n, MSG_DONTWAIT, (const struct sockaddr *)to, to_len);
    } else {
        (void)send(c->fd, text, n, MSG_DONTWAIT); /* a connected pair */
    }
}

typedef struct {
    char *tok[MAX_TOKENS];
    size_t n;
    double at_s; /* NAN: now */
} request;

/* Splits line in place; 0, or -EINVAL with msg. */
static int split(char *line, request *rq, char *msg, size_t msg_len)
{
    rq->n = 0;
    rq->at_s = NAN;
    char *save = NULL;
    for (char *t = strtok_r(line, " \t\r\n", &save); t != NULL; t = strtok_r(NULL, " \t\r\n", &save)) {
        if (strncmp(t, "at=", 3) == 0) {
            char *end;
            rq->at_s = strtod(t + 3, &end);
            if (end == t + 3 || *end != '\0' || !isfinite(rq->at_s) || rq->at_s < 0.0) {
                snprintf(msg, msg_len, "%s: not a time in s", t);
                return -EINVAL;
            }
        } else if (rq->n == MAX_TOKENS) {
            snprintf(msg, msg_len, "too many words");
            return -EINVAL;
        } else {
            rq->tok[rq->n++] = t;
        }
    }
    return 0;
}

/* A counted fault "drop|corrupt MSG N" (bf_count): 0 or -EINVAL with msg. */
static int add_fault(control_chan *c, const request *rq, bool corrupt, bool apply, char *msg, size_t msg_len)
{
    const dbc_message *m = rq->n == 3 ? dbc_message_by_name(c->to.db, rq->tok[1]) : NULL;
    char *end = NULL;
    const long n = rq->n == 3 ? strtol(rq->tok[2], &end, 10) : 0;
    if (rq->n != 3 || m == NULL || end == rq->tok[2] || *end != '\0' || n < 1) {
        snprintf(msg, msg_len, "usage: %s MESSAGE N (a message of the catalog, N >= 1)%s%s", rq->tok[0],
                 rq->n == 3 && m == NULL ? ": no message " : "", rq->n == 3 && m == NULL ? rq->tok[1] : "");
        return -EINVAL;
    }
    if (apply && bf_count(c->to.faults, m->id, m->extended, n, corrupt) < 0) {
        snprintf(msg, msg_len, "more than %u counted faults in force", BF_MAX_COUNTED);
        return -EINVAL;
    }
    return 0;
}

/* Checks the request and, when apply, carries it out. 0 or -errno with msg. */
static int perform(control_chan *c, const request *rq, bool apply, char *msg, size_t msg_len)
{
    const char *verb = rq->n > 0 ? rq->tok[0] : "";
    if (strcmp(verb, "set") == 0 && rq->n == 3) {
        control_set s = {0};
        int rc = control_parse_set(c->to.cfg, c->to.model, &c->scratch, rq->tok[1], rq->tok[2], &s, msg, msg_len);
        if (rc < 0 || !apply) {
            return rc;
        }
        plant_diag pd;
        if (s.kind == CONTROL_SET_PLANT && (rc = plant_set_param(c->to.plant, s.param, s.value, &pd)) < 0) {
            plant_diag_format(&pd, msg, msg_len);
            return rc;
        }
        const double keep = NAN;
        loop_set_operating_point(c->to.lp, s.kind == CONTROL_SET_WOB ? s.value : keep,
                                 s.kind == CONTROL_SET_FRICTION_SCALE ? s.value : keep, keep);
        return 0;
    }
    if (c->to.faults == NULL &&
        (strcmp(verb, "silence") == 0 || strcmp(verb, "drop") == 0 || strcmp(verb, "corrupt") == 0)) {
        snprintf(msg, msg_len, "%s: this run has no bus faults", verb);
        return -EINVAL;
    }
    if (strcmp(verb, "silence") == 0 && rq->n == 2) {
        char *end;
        const double s = strtod(rq->tok[1], &end);
        if (end == rq->tok[1] || *end != '\0' || !isfinite(s) || !(s > 0.0)) {
            snprintf(msg, msg_len, "silence %s: not a duration > 0 in s", rq->tok[1]);
            return -EINVAL;
        }
        const bf_request silence = {BF_SILENCE, s, s, CAN_SOCKET_STATE_UNKNOWN};
        return apply ? bf_start(c->to.faults, &silence, now_s(c)) : 0; /* s > 0: bf_start takes it */
    }
    if (strcmp(verb, "drop") == 0 || strcmp(verb, "corrupt") == 0) {
        return add_fault(c, rq, verb[0] == 'c', apply, msg, msg_len);
    }
    snprintf(msg, msg_len, "unknown request '%s' (set KEY VALUE, silence S, drop MSG N, corrupt MSG N, time)", verb);
    return -EINVAL;
}

/* Carries out line now and answers it. */
static void run_line(control_chan *c, const char *line, const struct sockaddr_un *from, socklen_t from_len)
{
    char copy[CONTROL_LINE_MAX], msg[400], text[480];
    snprintf(copy, sizeof copy, "%s", line);
    request rq;
    const int rc = split(copy, &rq, msg, sizeof msg) < 0 ? -EINVAL : perform(c, &rq, true, msg, sizeof msg);
    if (rc < 0) {
        c->refused++;
        snprintf(text, sizeof text, "error %s", msg);
    } else {
        snprintf(text, sizeof text, "ok t=%.9g", now_s(c));
    }
    answer(c, from, from_len, text);
}

/* One datagram: refused at once when malformed, held when its time is to come, else run. */
static void take(control_chan *c, const char *line, const struct sockaddr_un *from, socklen_t from_len)
{
    char copy[CONTROL_LINE_MAX], msg[400], text[480];
    snprintf(copy, sizeof copy, "%s", line);
    request rq;
    c->requests++;
    int rc = split(copy, &rq, msg, sizeof msg);
    if (rc == 0 && rq.n == 1 && strcmp(rq.tok[0], "time") == 0) {
        snprintf(text, sizeof text, "ok t=%.9g", now_s(c));
        answer(c, from, from_len, text);
        return;
    }
    if (rc == 0) {
        rc = perform(c, &rq, false, msg, sizeof msg);
    }
    if (rc == 0 && !isnan(rq.at_s) && rq.at_s > now_s(c) + EPS_S && c->n_pending == CONTROL_MAX_PENDING) {
        snprintf(msg, sizeof msg, "busy: %u requests wait for their time", CONTROL_MAX_PENDING);
        rc = -EBUSY;
    }
    if (rc < 0) {
        c->refused++;
        snprintf(text, sizeof text, "error %s", msg);
        answer(c, from, from_len, text);
    } else if (!isnan(rq.at_s) && rq.at_s > now_s(c) + EPS_S) {
        control_pending *p = &c->pending[c->n_pending++];
        p->at_s = rq.at_s;
        snprintf(p->line, sizeof p->line, "%s", line);
        p->from = *from;
        p->from_len = from_len;
    } else {
        run_line(c, line, from, from_len);
    }
}

/* The held requests whose time has come, in the order they came. */
static void run_due(control_chan *c)
{
    size_t kept = 0;
    for (size_t i = 0; i < c->n_pending; i++) {
        const control_pending *p = &c->pending[i];
        if (p->at_s <= now_s(c) + EPS_S) {
            run_line(c, p->line, &p->from, p->from_len);
        } else {
            c->pending[kept++] = *p;
        }
    }
    c->n_pending = kept;
}

void control_poll(control_chan *c)
{
    if (c->fd < 0) {
        return;
    }
    for (unsigned i = 0; i < CONTROL_MAX_PER_POLL; i++) {
        char line[CONTROL_LINE_MAX];
        struct sockaddr_un from;
        socklen_t from_len = sizeof from;
        memset(&from, 0, sizeof from);
        const ssize_t n = recvfrom(c->fd, line, sizeof line - 1u, MSG_DONTWAIT | MSG_TRUNC, (struct sockaddr *)&from,
                                   &from_len);
        if (n < 0) {
            break;
        }
        if ((size_t)n >= sizeof line) {
            c->requests++;
            c->refused++;
            char text[80];
            snprintf(text, sizeof text, "error request longer than %u characters", CONTROL_LINE_MAX - 1u);
            answer(c, &from, from_len, text);
            continue;
        }
        line[n] = '\0';
        take(c, line, &from, from_len);
    }
    run_due(c);
}
