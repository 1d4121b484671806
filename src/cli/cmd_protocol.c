/*
 * cmd_protocol.c - `drillhil protocol`: the message catalog of a DBC as
 * Markdown. `make docs` writes docs/protocol.md with it, so the document is
 * regenerated from the DBC instead of being edited by hand. Multiplexed signals name their
 * switch and the values that select them (SG_MUL_VAL_ ranges, nested switches).
 */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli_config.h"
#include "cli/commands.h"
#include "dbc/dbc.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: drillhil protocol --dbc FILE [--strict]\n"
            "\n"
            "Print the message catalog of a DBC as Markdown on stdout: nodes, a message\n"
            "table, and per message its signals (start bit, length, byte order, type,\n"
            "factor, offset, range, unit, receivers, comment; multiplexed signals with the\n"
            "switch and the values that select them, SG_MUL_VAL_ ranges and nested switches\n"
            "included), value tables, cycle time and E2E protection. `make docs` writes\n"
            "docs/protocol.md this way.\n"
            "The DBC is loaded leniently: problems are reported on stderr as\n"
            "FILE:LINE:COL: warning|error: ... and a file with warnings only is printed\n"
            "(rules: docs/traces.md); --strict refuses any warning.\n"
            "Exit status: 0 ok, 2 bad usage or a DBC that does not load.\n");
}

/* Text for a Markdown table cell: '|' escaped, line breaks as spaces. */
static void cell(const char *s)
{
    for (; s != NULL && *s != '\0'; s++) {
        if (*s == '|') {
            fputs("\\|", stdout);
        } else if (*s == '\n' || *s == '\r') {
            putchar(' ');
        } else {
            putchar(*s);
        }
    }
}

static void id_text(const dbc_message *m, char *buf, size_t n)
{
    snprintf(buf, n, m->extended ? "0x%08X (ext)" : "0x%03X", (unsigned)m->id);
}

static void receivers_of(const dbc_message *m)
{
    /* union of the signals' receivers, in first-seen order */
    bool first = true;
    for (size_t k = 0; k < m->n_signals; k++) {
        for (size_t r = 0; r < m->signals[k].n_receivers; r++) {
            const char *name = m->signals[k].receivers[r];
            bool seen = false;
            for (size_t k2 = 0; k2 <= k && !seen; k2++) {
                size_t lim = k2 == k ? r : m->signals[k2].n_receivers;
                for (size_t r2 = 0; r2 < lim; r2++) {
                    if (strcmp(m->signals[k2].receivers[r2], name) == 0) {
                        seen = true;
                        break;
                    }
                }
            }
            if (!seen) {
                printf("%s%s", first ? "" : ", ", name);
                first = false;
            }
        }
    }
}

/* "(when SW = 3)", "(when SW in 1..3, 5)", "(mux switch)", "(mux switch; when ...)". */
static void mux_text(const dbc_signal *s)
{
    if (s->mux == DBC_MUX_SWITCH) {
        printf(" (mux switch)");
        return;
    }
    if (s->mux != DBC_MUX_MULTIPLEXED) {
        return;
    }
    const char *sw = s->mux_parent != NULL ? s->mux_parent->name : "switch";
    printf(" (%swhen %s", s->is_switch ? "mux switch; " : "", sw);
    if (s->n_mux_ranges == 0) {
        printf(" = %u)", (unsigned)s->mux_value);
        return;
    }
    bool one = s->n_mux_ranges == 1 && s->mux_ranges[0].lo == s->mux_ranges[0].hi;
    printf(one ? " =" : " in");
    for (size_t r = 0; r < s->n_mux_ranges; r++) {
        const dbc_mux_range *g = &s->mux_ranges[r];
        printf("%s %llu", r > 0 ? "," : "", (unsigned long long)g->lo);
        if (g->hi != g->lo) {
            printf("..%llu", (unsigned long long)g->hi);
        }
    }
    printf(")");
}

static void print_message(const dbc_message *m)
{
    char id[32];
    id_text(m, id, sizeof id);
    printf("## %s (%s)\n\n", m->name, id);
    if (m->comment != NULL) {
        cell(m->comment);
        printf("\n\n");
    }
    printf("DLC %u, sent by %s to ", m->dlc, m->sender);
    receivers_of(m);
    if (m->cycle_time_ms > 0) {
        printf(", every %d ms", m->cycle_time_ms);
    } else {
        printf(", on demand");
    }
    printf(".%s\n\n",
           m->e2e ? " E2E protected: byte 0 CRC-8/SAE-J1850 over ID low byte, ID high byte and bytes "
                    "1..7; low nibble of byte 1 alive counter."
                  : "");
    printf("| signal | start bit | length | byte order | type | factor | offset | min | max | unit | receivers "
           "| comment |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t k = 0; k < m->n_signals; k++) {
        const dbc_signal *s = &m->signals[k];
        const char *type = s->value_type == DBC_VT_FLOAT32 ? "float32"
            : s->value_type == DBC_VT_FLOAT64              ? "float64"
            : s->is_signed                                 ? "signed"
                                                           : "unsigned";
        printf("| %s", s->name);
        mux_text(s);
        printf(" | %u | %u | %s | %s | %.10g | %.10g | ", s->start_bit, s->length,
               s->order == DBC_INTEL ? "Intel" : "Motorola", type, s->factor, s->offset);
        if (s->has_range) {
            printf("%.10g | %.10g", s->min, s->max);
        } else {
            printf("- | -");
        }
        printf(" | ");
        cell(s->unit);
        printf(" | ");
        for (size_t r = 0; r < s->n_receivers; r++) {
            printf("%s%s", r > 0 ? ", " : "", s->receivers[r]);
        }
        printf(" | ");
        cell(s->comment);
        printf(" |\n");
    }
    bool any = false;
    for (size_t k = 0; k < m->n_signals; k++) {
        const dbc_signal *s = &m->signals[k];
        if (s->n_values == 0) {
            continue;
        }
        if (!any) {
            printf("\nValue tables:\n\n");
            any = true;
        }
        printf("- %s:", s->name);
        for (size_t v = 0; v < s->n_values; v++) {
            printf(" %lld = ", (long long)s->values[v].value);
            cell(s->values[v].name);
            printf("%s", v + 1 < s->n_values ? "," : "");
        }
        printf("\n");
    }
    printf("\n");
}

static void print_catalog(const dbc_db *db, const char *path)
{
    printf("# CAN protocol\n\n");
    printf("<!-- Generated by `drillhil protocol --dbc %s` (`make docs`). Edit the DBC, not this file. -->\n\n", path);
    printf("Source: `%s`", path);
    if (db->version != NULL && db->version[0] != '\0') {
        printf(" (VERSION \"%s\")", db->version);
    }
    printf(".\n\n");
    if (db->comment != NULL) {
        cell(db->comment);
        printf("\n\n");
    }
    if (db->n_nodes > 0) {
        printf("## Nodes\n\n| node | role |\n|---|---|\n");
        for (size_t i = 0; i < db->n_nodes; i++) {
            printf("| %s | ", db->nodes[i]);
            cell(db->node_comments[i]);
            printf(" |\n");
        }
        printf("\n");
    }
    printf("## Messages\n\n| ID | message | DLC | sender | receivers | cycle | E2E |\n|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < db->n_messages; i++) {
        const dbc_message *m = &db->messages[i];
        char id[32];
        id_text(m, id, sizeof id);
        printf("| %s | [%s](#", id, m->name);
        for (const char *c = m->name; *c != '\0'; c++) {
            putchar((*c >= 'A' && *c <= 'Z') ? *c - 'A' + 'a' : *c);
        }
        printf("-0x");
        for (const char *c = id + 2; *c != '\0' && *c != ' '; c++) {
            putchar((*c >= 'A' && *c <= 'Z') ? *c - 'A' + 'a' : *c);
        }
        printf(") | %u | %s | ", m->dlc, m->sender);
        receivers_of(m);
        if (m->cycle_time_ms > 0) {
            printf(" | %d ms", m->cycle_time_ms);
        } else {
            printf(" | on demand");
        }
        printf(" | %s |\n", m->e2e ? "yes" : "-");
    }
    printf("\n");
    for (size_t i = 0; i < db->n_messages; i++) {
        print_message(&db->messages[i]);
    }
}

int cmd_protocol(int argc, char **argv)
{
    static const struct option options[] = {
        {"help", no_argument, NULL, 'h'},
        {"dbc", required_argument, NULL, 256},
        {"strict", no_argument, NULL, 257},
        {NULL, 0, NULL, 0},
    };
    const char *path = NULL;
    bool strict = false;
    int c;
    optind = 0;
    while ((c = getopt_long(argc, argv, "+:h", options, NULL)) != -1) {
        if (c == 'h') {
            usage(stdout);
            return 0;
        }
        if (c == 257) {
            strict = true;
            continue;
        }
        if (c != 256) {
            cli_option_error("drillhil protocol", c, argv, options);
            return 2;
        }
        path = optarg;
    }
    if (optind < argc) {
        fprintf(stderr, "drillhil protocol: unexpected argument '%s' (see --help)\n", argv[optind]);
        return 2;
    }
    dbc_db db;
    if (cli_load_dbc_mode("drillhil protocol", path, strict, &db) < 0) {
        return 2;
    }
    print_catalog(&db, path);
    dbc_free(&db);
    if (fflush(stdout) != 0) {
        perror("drillhil protocol: write");
        return 1;
    }
    return 0;
}
