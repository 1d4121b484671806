/*
 * dbc_impl.h - what the parts of the DBC engine share; not a public header (callers use dbc.h).
 *
 *   dbc_lex.c    the tokenizer and the token readers (dbc_take_*), diagnostics
 *   dbc_parse.c  one function per statement (BO_, SG_, CM_, VAL_, BA_DEF_, BA_, ...)
 *   dbc.c        dbc_load_*, dbc_free, dbc_diag_format
 *   dbc_pack.c   lookups, value tables, pack/unpack
 *
 * The parser builds the database in place and records only the first error (p->err, a
 * negative errno: -EBADMSG with p->diag filled, or -ENOMEM); every reader returns false or
 * NULL once it has failed, so a statement stops at its first problem.
 */
#ifndef DRILLHIL_DBC_IMPL_H
#define DRILLHIL_DBC_IMPL_H

#include <stdbool.h>
#include <stddef.h>

#include "dbc/dbc.h"

typedef enum { DBC_TOK_EOF, DBC_TOK_IDENT, DBC_TOK_NUM, DBC_TOK_STR, DBC_TOK_PUNCT } dbc_tok_kind;

typedef struct {
    dbc_tok_kind kind;
    const char *start; /* DBC_TOK_STR: after the opening quote */
    size_t len;        /* DBC_TOK_STR: raw length between the quotes */
    unsigned line, col;
    unsigned end_line, end_col; /* position just after the token */
} dbc_token;

/* Parse-time attributes of one message, resolved against the defaults by dbc_parse_finish(). */
typedef struct {
    long cycle_ms; /* -1 = not assigned */
    int e2e;       /* -1 = not assigned */
    unsigned line; /* of its BO_, for diagnostics */
} dbc_msg_attr;

typedef struct {
    const char *text;
    size_t pos;
    unsigned line, col;
    dbc_token tok;                /* current, not yet consumed */
    unsigned prev_line, prev_col; /* just after the last consumed token */
    dbc_diag *diag;
    const char *name;
    dbc_db *db;
    dbc_msg_attr *attr; /* one per db->messages, same index */
    long cycle_default;
    int e2e_default;
    int err; /* first error, 0 while fine */
} dbc_parser;

/* --- dbc_lex.c ----------------------------------------------------------- */

/** Record a syntax error (-EBADMSG) at line:col; a later error does not replace the first. */
void dbc_set_diag(dbc_parser *p, unsigned line, unsigned col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/** Record -ENOMEM. */
void dbc_set_oom(dbc_parser *p);

bool dbc_is_digit(char c);

/** Read the next token into p->tok; a lexical error sets p->err and yields DBC_TOK_EOF. */
void dbc_lex(dbc_parser *p);

/** Step past the current token (remembering where it ended, for dbc_expected). */
void dbc_consume(dbc_parser *p);

bool dbc_tok_is(const dbc_parser *p, dbc_tok_kind k, const char *text);
bool dbc_tok_punct(const dbc_parser *p, char c);

/** Error "expected what": at the end of the previous line when the line ended early. */
void dbc_expected(dbc_parser *p, const char *what);

/** Consume punctuation c, or record an error and return false. */
bool dbc_expect_punct(dbc_parser *p, char c);

/** Consume tokens up to and including the next ';'. */
void dbc_skip_to_semicolon(dbc_parser *p);

/* Token readers: consume the token and return it converted, or record an error (what names
 * the expected item) and return NULL / false without consuming it. */
char *dbc_take_ident(dbc_parser *p, const char *what);
char *dbc_take_string(dbc_parser *p, const char *what); /* \" and \\ unescaped */
bool dbc_take_double(dbc_parser *p, const char *what, double *out);
/** Integer in [lo, hi]; only an optional sign and digits. out_s and out_u may be NULL. */
bool dbc_take_int(dbc_parser *p, const char *what, long long lo, unsigned long long hi, long long *out_s,
                  unsigned long long *out_u);
bool dbc_take_uint(dbc_parser *p, const char *what, unsigned long long hi, unsigned long long *out);

/** Resize *arr to n elements of elem bytes; false (and -ENOMEM recorded) when that fails. */
bool dbc_grow(dbc_parser *p, void **arr, size_t n, size_t elem);

/* --- dbc_parse.c --------------------------------------------------------- */

/** Parse one statement, starting at its keyword (p->tok). */
void dbc_parse_statement(dbc_parser *p);

/** Multiplexing and attribute defaults, once every statement is in. */
void dbc_parse_finish(dbc_parser *p);

/* --- dbc_pack.c ---------------------------------------------------------- */

/** Signal of m named by name[0..len-1] (not NUL-terminated), or NULL. */
dbc_signal *dbc_find_sig(const dbc_message *m, const char *name, size_t len);

/** The pseudo-message that holds signals of no message: its ID and layout are not checked. */
bool dbc_is_independent_msg(const char *name);

#endif
