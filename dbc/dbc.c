/*
 * dbc.c - loading and freeing a DBC database (see dbc.h). The statements are parsed by
 * dbc_parse.c on the tokens of dbc_lex.c; pack/unpack and lookups are in dbc_pack.c.
 *
 * The database is built in place and freed on the first error, so a caller never sees a
 * half-loaded catalog.
 */
#include "dbc/dbc.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dbc/dbc_impl.h"

#define MAX_FILE_BYTES (16L * 1024L * 1024L)

int dbc_load_string(dbc_db *db, const char *text, const char *name, dbc_diag *diag)
{
    if (db == NULL || text == NULL) {
        return -EINVAL;
    }
    memset(db, 0, sizeof *db);
    if (diag != NULL) {
        memset(diag, 0, sizeof *diag);
    }
    dbc_parser p = {.text = text,
                    .line = 1,
                    .col = 1,
                    .diag = diag,
                    .name = name != NULL ? name : "<string>",
                    .db = db,
                    .prev_line = 1,
                    .prev_col = 1};
    dbc_lex(&p);
    while (p.err == 0 && p.tok.kind != DBC_TOK_EOF) {
        dbc_parse_statement(&p);
    }
    if (p.err == 0) {
        dbc_parse_finish(&p);
    }
    free(p.attr);
    if (p.err != 0) {
        dbc_free(db);
        return p.err;
    }
    return 0;
}

int dbc_load_file(dbc_db *db, const char *path, dbc_diag *diag)
{
    if (db == NULL || path == NULL) {
        return -EINVAL;
    }
    memset(db, 0, sizeof *db);
    if (diag != NULL) {
        memset(diag, 0, sizeof *diag);
        snprintf(diag->file, sizeof diag->file, "%s", path);
    }
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        int e = errno;
        if (diag != NULL) {
            snprintf(diag->message, sizeof diag->message, "cannot open: %s", strerror(e));
        }
        return -e;
    }
    char *buf = malloc((size_t)MAX_FILE_BYTES + 1u);
    if (buf == NULL) {
        fclose(f);
        return -ENOMEM;
    }
    size_t n = fread(buf, 1, (size_t)MAX_FILE_BYTES + 1u, f);
    int rerr = ferror(f) ? errno : 0;
    fclose(f);
    if (rerr != 0 || n > (size_t)MAX_FILE_BYTES) {
        if (diag != NULL) {
            snprintf(diag->message, sizeof diag->message, "%s", rerr != 0 ? strerror(rerr) : "file larger than 16 MiB");
        }
        free(buf);
        return rerr != 0 ? -rerr : -EFBIG;
    }
    buf[n] = '\0';
    int rc;
    if (memchr(buf, '\0', n) != NULL) {
        const char *z = memchr(buf, '\0', n);
        unsigned line = 1, col = 1;
        for (const char *c = buf; c < z; c++) {
            line = *c == '\n' ? line + 1u : line;
            col = *c == '\n' ? 1u : col + 1u;
        }
        if (diag != NULL) {
            diag->line = line;
            diag->col = col;
            snprintf(diag->message, sizeof diag->message, "NUL byte in a text file");
        }
        rc = -EBADMSG;
    } else {
        rc = dbc_load_string(db, buf, path, diag);
    }
    free(buf);
    return rc;
}

void dbc_free(dbc_db *db)
{
    if (db == NULL) {
        return;
    }
    for (size_t i = 0; i < db->n_messages; i++) {
        dbc_message *m = &db->messages[i];
        for (size_t k = 0; k < m->n_signals; k++) {
            dbc_signal *s = &m->signals[k];
            free(s->name);
            free(s->unit);
            free(s->comment);
            for (size_t r = 0; r < s->n_receivers; r++) {
                free(s->receivers[r]);
            }
            free(s->receivers);
            for (size_t v = 0; v < s->n_values; v++) {
                free(s->values[v].name);
            }
            free(s->values);
        }
        free(m->signals);
        free(m->name);
        free(m->sender);
        free(m->comment);
    }
    free(db->messages);
    for (size_t i = 0; i < db->n_nodes; i++) {
        free(db->nodes[i]);
        free(db->node_comments[i]);
    }
    free(db->nodes);
    free(db->node_comments);
    free(db->version);
    free(db->comment);
    memset(db, 0, sizeof *db);
}

char *dbc_diag_format(const dbc_diag *diag, char *buf, size_t size)
{
    if (buf == NULL || size == 0) {
        return buf;
    }
    if (diag == NULL) {
        buf[0] = '\0';
    } else if (diag->line == 0) {
        snprintf(buf, size, "%s: %s", diag->file, diag->message);
    } else {
        snprintf(buf, size, "%s:%u:%u: %s", diag->file, diag->line, diag->col, diag->message);
    }
    return buf;
}
