/* test_proc.c - see test_proc.h. */
#define _GNU_SOURCE /* pipe2 */
#include "cli/test_proc.h"

#include "cli/cli_file.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define POLL_NS 20000000L
#define STOP_GRACE_S 2.0

static void nap(void)
{
    const struct timespec ts = {0, POLL_NS};
    nanosleep(&ts, NULL);
}

/* Appends s (n bytes) to the buffer; false when it does not fit. */
static bool put(char *buf, size_t len, size_t *used, const char *s, size_t n)
{
    if (*used + n >= len) {
        return false;
    }
    memcpy(buf + *used, s, n);
    *used += n;
    return true;
}

/* One character of a word, or a whole substitution when "{key}" starts at *p. */
static bool put_char(const char **p, const tp_subst *subst, size_t n_subst, char *buf, size_t len, size_t *used)
{
    if (**p == '{') {
        for (size_t i = 0; i < n_subst; i++) {
            const size_t k = strlen(subst[i].key);
            if (strncmp(*p + 1, subst[i].key, k) == 0 && (*p)[k + 1u] == '}') {
                *p += k + 2u;
                return put(buf, len, used, subst[i].value, strlen(subst[i].value));
            }
        }
    }
    return put(buf, len, used, (*p)++, 1u);
}

int tp_split(const char *line, const tp_subst *subst, size_t n_subst, char *buf, size_t buf_len,
             char *argv[TP_MAX_WORDS + 1u])
{
    size_t used = 0;
    int n = 0;
    const char *p = line;
    for (;;) {
        p += strspn(p, " \t\n");
        if (*p == '\0') {
            break;
        }
        if ((size_t)n == TP_MAX_WORDS) {
            return -EINVAL;
        }
        argv[n++] = buf + used;
        char quote = '\0';
        while (*p != '\0' && (quote != '\0' || strchr(" \t\n", *p) == NULL)) {
            if (quote == '\0' && (*p == '\'' || *p == '"')) {
                quote = *p++;
            } else if (*p == quote) {
                quote = '\0';
                p++;
            } else if (!put_char(&p, subst, n_subst, buf, buf_len, &used)) {
                return -EINVAL;
            }
        }
        if (quote != '\0' || !put(buf, buf_len, &used, "", 1u)) {
            return -EINVAL;
        }
    }
    argv[n] = NULL;
    return n > 0 ? n : -EINVAL;
}

/* The child: output to the log, then exec; on failure its errno goes up the pipe. */
static void child(char *const argv[], const char *log_path, int report_fd)
{
    (void)setpgid(0, 0); /* a group of its own: what it starts is ended with it */
    const int fd = cli_file_open_fd(log_path != NULL ? log_path : "/dev/null");
    if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
    }
    execvp(argv[0], argv);
    const int e = errno;
    (void)!write(report_fd, &e, sizeof e);
    _exit(127);
}

int tp_spawn(char *const argv[], const char *log_path, pid_t *pid, char *msg, size_t msg_len)
{
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) < 0) {
        snprintf(msg, msg_len, "pipe: %s", strerror(errno));
        return -errno;
    }
    fflush(NULL);
    const pid_t p = fork();
    if (p < 0) {
        const int e = errno;
        close(fds[0]);
        close(fds[1]);
        snprintf(msg, msg_len, "fork: %s", strerror(e));
        return -e;
    }
    if (p == 0) {
        close(fds[0]);
        child(argv, log_path, fds[1]);
    }
    close(fds[1]);
    (void)setpgid(p, p); /* as the child does: whichever runs first (EACCES once it has exec'd) */
    int e = 0;
    const ssize_t got = read(fds[0], &e, sizeof e); /* 0 bytes: the exec closed the pipe */
    close(fds[0]);
    if (got == (ssize_t)sizeof e) {
        waitpid(p, NULL, 0);
        snprintf(msg, msg_len, "cannot start '%s': %s", argv[0], strerror(e));
        return -e;
    }
    *pid = p;
    return 0;
}

int tp_spawn_line(const char *line, const tp_subst *subst, size_t n_subst, const char *log_path, pid_t *pid, char *msg,
                  size_t msg_len)
{
    static char buf[TP_LINE_MAX];
    char *argv[TP_MAX_WORDS + 1u];
    if (tp_split(line, subst, n_subst, buf, sizeof buf, argv) < 0) {
        snprintf(msg, msg_len, "controller '%s': empty, too long or an unmatched quote", line);
        return -EINVAL;
    }
    return tp_spawn(argv, log_path, pid, msg, msg_len);
}

int tp_exited(pid_t pid, int *status)
{
    return waitpid(pid, status, WNOHANG) == pid;
}

static void describe_exit(int status, char *buf, size_t len)
{
    if (WIFSIGNALED(status)) {
        snprintf(buf, len, "killed by signal %d", WTERMSIG(status));
    } else {
        snprintf(buf, len, "exit status %d", WEXITSTATUS(status));
    }
}

/* text anywhere in the file: read in blocks, each searched with the end of the one before it (so
 * a text across two blocks is found). A text of TP_LINE_MAX or more is never found. */
static bool log_has(const char *path, const char *text)
{
    char buf[2 * TP_LINE_MAX + 1];
    const size_t keep = strlen(text) > 0 ? strlen(text) - 1u : 0u;
    if (keep >= TP_LINE_MAX) {
        return false;
    }
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        return false;
    }
    bool found = false;
    size_t have = 0, n;
    while (!found && (n = fread(buf + have, 1, sizeof buf - 1u - have, f)) > 0) {
        have += n;
        buf[have] = '\0';
        found = strstr(buf, text) != NULL;
        if (have > keep) {
            memmove(buf, buf + have - keep, keep);
            have = keep;
        }
    }
    fclose(f);
    return found;
}

int tp_wait_ready(pid_t pid, const char *log_path, const char *text, double timeout_s, char *msg, size_t msg_len)
{
    const long polls = (long)(timeout_s * 1e9 / (double)POLL_NS);
    for (long i = 0; i <= polls; i++) {
        if (log_has(log_path, text)) {
            return 0;
        }
        int status;
        if (tp_exited(pid, &status)) {
            char how[64];
            describe_exit(status, how, sizeof how);
            snprintf(msg, msg_len, "controller exited before it was ready (%s)", how);
            return -ECHILD;
        }
        nap();
    }
    snprintf(msg, msg_len, "controller printed no line with '%s' within %g s", text, timeout_s);
    return -ETIMEDOUT;
}

/* Reaps what of group pg has ended (those of it that are our children: the leader, orphans
 * come back to a subreaper); true when nothing of the group is left. */
static bool group_gone(pid_t pg, int *status, bool *leader_done)
{
    int st;
    pid_t w;
    while ((w = waitpid(-pg, &st, WNOHANG)) > 0) {
        if (w == pg) {
            *status = st;
            *leader_done = true;
        }
    }
    return kill(-pg, 0) < 0 && errno == ESRCH;
}

/* SIGTERM to the whole group pg, SIGKILL after STOP_GRACE_S to what is left of it, then a wait
 * (as long again at most) until nothing is left. */
static void end_group(pid_t pg, int *status, bool *leader_done)
{
    const long polls = (long)(STOP_GRACE_S * 1e9 / (double)POLL_NS);
    const int sig[] = {SIGTERM, SIGKILL};
    for (size_t k = 0; k < 2u; k++) {
        if (group_gone(pg, status, leader_done) || kill(-pg, sig[k]) < 0) {
            return;
        }
        for (long i = 0; i < polls; i++) {
            if (group_gone(pg, status, leader_done)) {
                return;
            }
            nap();
        }
    }
}

void tp_end_group(pid_t pid)
{
    int status;
    bool leader_done = true; /* the caller waited for it */
    end_group(pid, &status, &leader_done);
}

int tp_become_subreaper(void)
{
    return prctl(PR_SET_CHILD_SUBREAPER, 1L, 0L, 0L, 0L) < 0 ? -errno : 0;
}

int tp_stop(pid_t pid, int *status, char *msg, size_t msg_len)
{
    if (tp_exited(pid, status)) {
        char how[64];
        describe_exit(*status, how, sizeof how);
        snprintf(msg, msg_len, "controller died during the run (%s)", how);
        tp_end_group(pid);
        return -ECHILD;
    }
    bool leader_done = false;
    end_group(pid, status, &leader_done);
    if (!leader_done) {
        waitpid(pid, status, 0); /* killed: it cannot take long */
    }
    return 0;
}
