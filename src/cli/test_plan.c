/* test_plan.c - see test_plan.h. */
#define _GNU_SOURCE
#include "cli/test_plan.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli_file.h"
#include "cli/test_place.h"
#include "cli/test_values.h"
#include "cli/xml_lib.h"
#include "run/values.h"

/* --- the plan --------------------------------------------------------------------------- */

/* word in single quotes, each ' as '\'' : the shell reads it back as the very bytes. */
static void quoted(FILE *f, const char *word)
{
    fputs("'", f);
    for (const char *c = word; *c != '\0'; c++) {
        if (*c == '\'') {
            fputs("'\\''", f);
        } else {
            fputc(*c, f);
        }
    }
    fputc('\'', f);
}

static void option(FILE *f, const char *name, const char *value)
{
    if (value != NULL) {
        fprintf(f, " %s ", name);
        quoted(f, value);
    }
}

static int absolute(const char *path, char out[PATH_MAX], char *msg, size_t len)
{
    if (realpath(path, out) == NULL) {
        const int e = errno;
        snprintf(msg, len, "%s: %s", path, strerror(e));
        return -e;
    }
    return 0;
}

static int print_line(FILE *f, const char *exe, const char *dir, const tpn_line_opts *o, const tpn_item *it, size_t k,
                      char *msg, size_t len)
{
    char scn[PATH_MAX], dbc[PATH_MAX], base[PATH_MAX], file[PATH_MAX + 300];
    int rc = absolute(it->path, scn, msg, len);
    rc = rc < 0 ? rc : absolute(o->dbc, dbc, msg, len);
    rc = rc < 0 || o->baseline == NULL ? rc : absolute(o->baseline, base, msg, len);
    if (rc < 0) {
        return rc;
    }
    quoted(f, exe);
    fputs(" test", f);
    option(f, "--iface", o->iface);
    fputs(o->netns ? " --netns" : "", f);
    option(f, "--controller", o->controller);
    option(f, "--dbc", dbc);
    option(f, "--baseline", o->baseline != NULL ? base : NULL);
    snprintf(file, sizeof file, "%s/%03zu-%s.xml", dir, k + 1u, it->name);
    option(f, "--junit", file);
    snprintf(file, sizeof file, "%s/%03zu-%s.json", dir, k + 1u, it->name);
    option(f, "--values-out", file);
    if (o->out != NULL) {
        snprintf(file, sizeof file, "%s/%03zu-%s", o->out, k + 1u, it->name);
        option(f, "--out", file);
    }
    fputc(' ', f);
    quoted(f, scn);
    fputc('\n', f);
    return 0;
}

int tpn_print(FILE *f, const char *dir, const tpn_line_opts *o, const tpn_item *items, size_t n, char *msg,
              size_t msg_len)
{
    char exe[4096], abs_dir[PATH_MAX], abs_out[PATH_MAX];
    int rc = tpl_sibling("drillhil", exe, sizeof exe, msg, msg_len);
    const int fd = rc < 0 ? rc : cli_file_dir_open(dir, true);
    if (rc == 0 && fd < 0) {
        snprintf(msg, msg_len, "--plan %s: %s", dir, cli_file_why(fd));
        return fd;
    }
    if (fd >= 0) {
        close(fd);
    }
    rc = rc < 0 ? rc : absolute(dir, abs_dir, msg, msg_len);
    if (rc == 0 && o->out != NULL) {
        const int ofd = cli_file_dir_open(o->out, true);
        rc = ofd < 0 ? ofd : absolute(o->out, abs_out, msg, msg_len);
        if (ofd < 0) {
            snprintf(msg, msg_len, "--out %s: %s", o->out, cli_file_why(ofd));
        } else {
            close(ofd);
        }
    }
    tpn_line_opts lo = *o;
    lo.out = o->out != NULL ? abs_out : NULL;
    for (size_t k = 0; rc == 0 && k < n; k++) {
        rc = print_line(f, exe, abs_dir, &lo, &items[k], k, msg, msg_len);
    }
    return rc;
}

/* --- the merge -------------------------------------------------------------------------- */

static int by_name(const struct dirent **a, const struct dirent **b)
{
    return strcmp((*a)->d_name, (*b)->d_name);
}

static bool ends_with(const char *s, const char *tail)
{
    const size_t n = strlen(s), t = strlen(tail);
    return n > t && strcmp(s + n - t, tail) == 0;
}

/* The attribute name of suite as a whole number (absent: 0). */
static int count_attr(const xl_api *X, xmlNode *suite, const char *name, unsigned long *v, const char *path, char *msg,
                      size_t len)
{
    xmlChar *text = X->GetProp(suite, (const xmlChar *)name);
    *v = 0;
    if (text == NULL) {
        return 0;
    }
    char *end;
    errno = 0;
    *v = strtoul((const char *)text, &end, 10);
    const bool ok = errno == 0 && end != (const char *)text && *end == '\0' && text[0] != '-';
    if (!ok) {
        snprintf(msg, len, "%s:%ld: <testsuite %s=\"%.40s\">: not a whole number", path, (long)X->GetLineNo(suite),
                 name, (const char *)text);
    }
    X->Free(text);
    return ok ? 0 : -EBADMSG;
}

static int add_suite(const xl_api *X, xmlNode *root, xmlNode *suite, tpn_totals *t, const char *path, char *msg,
                     size_t len)
{
    unsigned long c[4];
    const char *names[4] = {"tests", "failures", "errors", "skipped"};
    for (size_t i = 0; i < 4; i++) {
        const int rc = count_attr(X, suite, names[i], &c[i], path, msg, len);
        if (rc < 0) {
            return rc;
        }
    }
    xmlChar *time = X->GetProp(suite, (const xmlChar *)"time");
    if (time != NULL) {
        t->time_s += strtod((const char *)time, NULL);
        X->Free(time);
    }
    t->tests += c[0];
    t->failures += c[1];
    t->errors += c[2];
    t->skipped += c[3];
    t->suites++;
    return X->AddChild(root, X->DocCopyNode(suite, root->doc, 1)) != NULL ? 0 : -ENOMEM;
}

static int add_file(const xl_api *X, xmlNode *root, const char *path, tpn_totals *t, char *msg, size_t len)
{
    xmlDoc *doc = X->ReadFile(path, NULL,
                              XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING | XML_PARSE_NOBLANKS);
    if (doc == NULL) {
        const xmlError *e = X->GetLastError();
        snprintf(msg, len, "%s:%d: not XML: %s", path, e != NULL ? e->line : 0,
                 e != NULL && e->message != NULL ? e->message : "unreadable\n");
        msg[strcspn(msg, "\n")] = '\0';
        return -EBADMSG;
    }
    xmlNode *top = X->DocGetRootElement(doc);
    int rc = 0;
    if (top != NULL && X->StrEqual(top->name, (const xmlChar *)"testsuite")) {
        rc = add_suite(X, root, top, t, path, msg, len);
    } else if (top != NULL && X->StrEqual(top->name, (const xmlChar *)"testsuites")) {
        for (xmlNode *s = top->children; rc == 0 && s != NULL; s = s->next) {
            rc = s->type == XML_ELEMENT_NODE && X->StrEqual(s->name, (const xmlChar *)"testsuite")
                ? add_suite(X, root, s, t, path, msg, len)
                : 0;
        }
    } else {
        snprintf(msg, len, "%s: the root element is <%s>, not <testsuites> or <testsuite>", path,
                 top != NULL ? (const char *)top->name : "");
        rc = -EBADMSG;
    }
    X->FreeDoc(doc);
    t->files += rc == 0;
    return rc;
}

static int write_whole(const char *path, const char *label, const char *data, size_t n, char *msg, size_t len)
{
    cli_file_tx tx;
    int rc = cli_file_begin(&tx, path);
    if (rc == 0) {
        (void)fwrite(data, 1, n, tx.f);
        rc = cli_file_commit(&tx);
    }
    if (rc < 0) {
        snprintf(msg, len, "%s %s: %s", label, path, cli_file_why(rc));
    }
    return rc;
}

static int write_junit(const xl_api *X, xmlDoc *doc, const tpn_totals *t, const char *path, char *msg, size_t len)
{
    xmlNode *root = X->DocGetRootElement(doc);
    char num[64];
    const unsigned long v[4] = {t->tests, t->failures, t->errors, t->skipped};
    const char *names[4] = {"tests", "failures", "errors", "skipped"};
    for (size_t i = 0; i < 4; i++) {
        snprintf(num, sizeof num, "%lu", v[i]);
        X->SetProp(root, (const xmlChar *)names[i], (const xmlChar *)num);
    }
    snprintf(num, sizeof num, "%.3f", t->time_s);
    X->SetProp(root, (const xmlChar *)"time", (const xmlChar *)num);
    xmlChar *mem = NULL;
    int size = 0;
    X->DocDumpFormatMemoryEnc(doc, &mem, &size, "UTF-8", 1);
    if (mem == NULL) {
        snprintf(msg, len, "--junit %s: out of memory", path);
        return -ENOMEM;
    }
    const int rc = write_whole(path, "--junit", (const char *)mem, (size_t)size, msg, len);
    X->Free(mem);
    return rc;
}

/* The checks and events of one more values file appended to *all. */
typedef struct {
    val_entry *e;
    size_t n;
    val_fired *ev;
    size_t n_ev;
} merged_values;

static int append_values(merged_values *all, const val_set *s)
{
    val_entry *e = realloc(all->e, (all->n + s->n + 1u) * sizeof *e);
    if (e != NULL) {
        all->e = e;
    }
    val_fired *ev = e != NULL ? realloc(all->ev, (all->n_ev + s->n_ev + 1u) * sizeof *ev) : NULL;
    if (ev == NULL) {
        return -ENOMEM;
    }
    all->ev = ev;
    memcpy(all->e + all->n, s->e, s->n * sizeof *s->e);
    memcpy(all->ev + all->n_ev, s->ev, s->n_ev * sizeof *s->ev);
    all->n += s->n;
    all->n_ev += s->n_ev;
    return 0;
}

static int write_values(const merged_values *all, const char *path, char *msg, size_t len)
{
    val_event *ev = calloc(all->n_ev + 1u, sizeof *ev);
    if (ev == NULL) {
        snprintf(msg, len, "out of memory writing --values-out");
        return -ENOMEM;
    }
    for (size_t i = 0; i < all->n_ev; i++) {
        ev[i] = (val_event){.fired = &all->ev[i].fired};
        memcpy(ev[i].scenario, all->ev[i].scenario, sizeof ev[i].scenario);
        memcpy(ev[i].event, all->ev[i].event, sizeof ev[i].event);
    }
    const int rc = tv_write_entries(path, all->e, all->n, ev, all->n_ev, msg, len);
    free(ev);
    return rc;
}

static int merge_values(const char *dir, struct dirent **names, int n, const char *path, char *msg, size_t len)
{
    merged_values all = {0};
    int rc = 0;
    for (int k = 0; rc == 0 && k < n; k++) {
        if (!ends_with(names[k]->d_name, ".json")) {
            continue;
        }
        char file[PATH_MAX + 256];
        snprintf(file, sizeof file, "%s/%s", dir, names[k]->d_name);
        val_set s = {0};
        val_diag d;
        rc = val_load(&s, file, &d);
        if (rc < 0 && d.line > 0) {
            snprintf(msg, len, "%s:%d:%d: %s", file, d.line, d.column, d.msg);
        } else if (rc < 0) {
            snprintf(msg, len, "%s: %s", file, d.msg);
        } else if ((rc = append_values(&all, &s)) < 0) {
            snprintf(msg, len, "out of memory merging %s", file);
        }
        val_free(&s);
    }
    rc = rc < 0 ? rc : write_values(&all, path, msg, len);
    free(all.e);
    free(all.ev);
    return rc;
}

static int merge_junit(const char *dir, struct dirent **names, int n, const char *path, tpn_totals *t, char *msg,
                       size_t len)
{
    const xl_api *X;
    const int lrc = xl_load(&X, msg, len);
    if (lrc < 0) {
        return lrc;
    }
    xmlDoc *doc = X->NewDoc((const xmlChar *)"1.0");
    xmlNode *root = doc != NULL ? X->NewNode(NULL, (const xmlChar *)"testsuites") : NULL;
    if (root == NULL) {
        X->FreeDoc(doc);
        snprintf(msg, len, "out of memory");
        return -ENOMEM;
    }
    X->DocSetRootElement(doc, root);
    X->SetProp(root, (const xmlChar *)"name", (const xmlChar *)"drillhil test");
    int rc = 0;
    for (int k = 0; rc == 0 && k < n; k++) {
        char file[PATH_MAX + 256];
        snprintf(file, sizeof file, "%s/%s", dir, names[k]->d_name);
        rc = ends_with(names[k]->d_name, ".xml") ? add_file(X, root, file, t, msg, len) : 0;
    }
    if (rc == 0 && t->files == 0) {
        snprintf(msg, len, "--merge %s: no JUnit file (*.xml) in it", dir);
        rc = -ENOENT;
    }
    rc = rc < 0 ? rc : write_junit(X, doc, t, path, msg, len);
    X->FreeDoc(doc);
    return rc;
}

int tpn_merge(const char *dir, const char *junit, const char *values, tpn_totals *t, char *msg, size_t msg_len)
{
    *t = (tpn_totals){0};
    struct dirent **names;
    const int n = scandir(dir, &names, NULL, by_name);
    if (n < 0) {
        const int e = errno;
        snprintf(msg, msg_len, "--merge %s: %s", dir, strerror(e));
        return -e;
    }
    int rc = merge_junit(dir, names, n, junit, t, msg, msg_len);
    rc = rc < 0 || values == NULL ? rc : merge_values(dir, names, n, values, msg, msg_len);
    for (int k = 0; k < n; k++) {
        free(names[k]);
    }
    free(names);
    return rc;
}
