/*
 * dbc_impl.h - what the parts of the DBC engine share; not a public header (callers use dbc.h).
 *
 *   dbc_load.c   dbc_load_*, dbc_diag_format: drives the parser (on top)
 *   dbc_parse.c  one function per statement (BO_, SG_, CM_, VAL_, BA_DEF_, BA_, ...)
 *   dbc_mux.c    SG_MUL_VAL_, resolving (nested) multiplexers
 *   dbc_ref.c    references to a message by ID and to its signals by name
 *   dbc_lex.c    the tokenizer, the statement keywords, the token readers (dbc_take_*), diagnostics
 *   dbc_format.c values as text for decoders (dbc_value_format)
 *   dbc_pack.c   lookups, value tables, pack/unpack
 *   dbc.c        the database: dbc_free, the ID hash table (at the bottom; its types are dbc.h's)
 * Each uses only those listed below it (the parser the multiplexing, references and lexer; the
 * multiplexing the references and lexer; pack the database), never one above.
 *
 * The parser builds the database in place. Each problem becomes a diagnostic in db->diags
 * (dbc_set_diag: an error, dbc_warn: a warning, an error under --strict). p->err is the
 * current statement's first error: every reader returns false or NULL once it is set, so a
 * statement stops at its first problem; dbc_load.c then drops what the statement half built and
 * skips to the next statement (a keyword first on its line), so that one pass reports every
 * problem. -ENOMEM is fatal (p->oom).
 */
#ifndef DRILLHIL_DBC_IMPL_H
#define DRILLHIL_DBC_IMPL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dbc/dbc.h"

/* The statement keywords (dbc_lex.c spells them). DBC_KW_SKIPPED: a statement that is read past
 * (VAL_TABLE_, BO_TX_BU_, SIG_GROUP_, ...); DBC_KW_NONE: no keyword. */
typedef enum {
    DBC_KW_NONE,
    DBC_KW_VERSION,
    DBC_KW_NS,
    DBC_KW_BS,
    DBC_KW_BU,
    DBC_KW_BO,
    DBC_KW_SG,
    DBC_KW_CM,
    DBC_KW_BA_DEF,
    DBC_KW_BA_DEF_DEF,
    DBC_KW_BA,
    DBC_KW_VAL,
    DBC_KW_SIG_VALTYPE,
    DBC_KW_SG_MUL_VAL,
    DBC_KW_SKIPPED,
} dbc_keyword;

/* DBC_TOK_BAD: a character no token starts with (already reported by the lexer). */
typedef enum { DBC_TOK_EOF, DBC_TOK_IDENT, DBC_TOK_NUM, DBC_TOK_STR, DBC_TOK_PUNCT, DBC_TOK_BAD } dbc_tok_kind;

typedef struct {
    dbc_tok_kind kind;
    const char *start; /* DBC_TOK_STR: after the opening quote */
    size_t len;        /* DBC_TOK_STR: raw length between the quotes */
    unsigned line, col;
    unsigned end_line, end_col; /* position just after the token */
    bool bol;                   /* the first token of its line */
    bool digit_start;           /* DBC_TOK_IDENT that starts with a digit ("2WD_State") */
} dbc_token;

/* An SG_MUL_VAL_ read: signal sig of message msg selects on signal sw (indices, resolved to
 * pointers by dbc_parse_finish once no array moves any more). */
typedef struct {
    size_t msg, sig, sw;
    unsigned line, col;
} dbc_mulval;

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
    const char *name;
    dbc_db *db;
    dbc_msg_attr *attr; /* one per db->messages, same index */
    dbc_mulval *mulval;
    size_t n_mulval;
    long cycle_default;
    int e2e_default;
    int err;          /* the current statement's first error, 0 while fine */
    bool oom;         /* out of memory: parsing stops */
    bool limit_hit;   /* DBC_MAX_MESSAGES exceeded: parsing stops after that one error */
    bool strict;      /* warnings are errors */
    bool quiet;       /* skipping a failed statement: its later problems are consequences */
    const char *stmt; /* keyword of the statement being parsed, for diagnostics */
    bool orphan_sg;   /* the last BO_ failed: its SG_ lines are skipped without a word */
    bool sg_added;    /* the current SG_ has added its signal (to drop when it fails) */
    bool bo_added;    /* the current BO_ has added its message (else a failure drops none) */
} dbc_parser;

/* --- dbc_lex.c ----------------------------------------------------------- */

/** Record an error (-EBADMSG) at line:col that stops the statement; only the statement's
 * first one is reported. */
void dbc_set_diag(dbc_parser *p, unsigned line, unsigned col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/** Record a tolerated deviation at line:col (an error under strict); the statement goes on. */
void dbc_warn(dbc_parser *p, unsigned line, unsigned col, const char *fmt, ...) __attribute__((format(printf, 4, 5)));

/** The statement keyword token t spells (DBC_KW_NONE for any other token). */
dbc_keyword dbc_keyword_of(const dbc_token *t);

/** Its spelling ("BO_"); NULL for DBC_KW_NONE and DBC_KW_SKIPPED. */
const char *dbc_keyword_name(dbc_keyword k);

/** True when the current token is a statement keyword that starts its line (where a failed
 * or unterminated statement ends). */
bool dbc_at_statement(const dbc_parser *p);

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

/** The ';' that ends a statement; a missing one at the end of a line is a warning. */
void dbc_expect_semicolon(dbc_parser *p);

/** Consume tokens up to and including the next ';' (or up to the next statement). */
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

/* --- dbc_ref.c ----------------------------------------------------------- */

/** `id` of a reference (CM_, VAL_, BA_, SIG_VALTYPE_, SG_MUL_VAL_): its message; NULL after a
 * syntax error or, for an unknown ID, after a warning and skipping the statement. */
dbc_message *dbc_ref_message(dbc_parser *p);

/** A signal name of m, as dbc_ref_message. */
dbc_signal *dbc_ref_signal(dbc_parser *p, dbc_message *m);

/* --- dbc_mux.c ----------------------------------------------------------- */

/** SG_MUL_VAL_ msg-id signal switch lo-hi, ... ; */
void dbc_parse_mul_val(dbc_parser *p);

/** Each multiplexed signal's switch, checked (a switch, acyclic, integer). */
void dbc_mux_resolve(dbc_parser *p, size_t msg_index);

/* --- dbc_parse.c --------------------------------------------------------- */

/** Parse one statement, starting at its keyword (p->tok). */
void dbc_parse_statement(dbc_parser *p);

/** Drop what a failed statement half built (a message or signal without all its fields). */
void dbc_parse_drop_partial(dbc_parser *p, const dbc_token *kw);

/** Multiplexing, attribute defaults and the ID index, once every statement is in. */
void dbc_parse_finish(dbc_parser *p);

/* --- dbc_pack.c ---------------------------------------------------------- */

/** Signal of m named by name[0..len-1] (not NUL-terminated), or NULL. */
dbc_signal *dbc_find_sig(const dbc_message *m, const char *name, size_t len);

/* --- dbc.c --------------------------------------------------------------- */

void dbc_free_signal(dbc_signal *s);
void dbc_free_message(dbc_message *m);

/** The pseudo-message that holds signals of no message: its ID and layout are not checked. */
bool dbc_is_independent_msg(const char *name);

/** Slot of (id, extended) in db->id_slots: its message, or the empty slot it would take. */
size_t dbc_id_slot(const dbc_db *db, uint32_t id, bool extended);

/** (Re)build db->id_slots for dbc_message_by_id; 0, or -ENOMEM. */
int dbc_build_id_index(dbc_db *db);

/* The 8 bytes from p as a little- or big-endian word (compilers make it one load; pack and
 * the decoder's word path read the same bits). */
static inline uint64_t dbc_word(const uint8_t *p, bool big)
{
    if (big) {
        return (uint64_t)p[0] << 56 | (uint64_t)p[1] << 48 | (uint64_t)p[2] << 40 | (uint64_t)p[3] << 32 |
            (uint64_t)p[4] << 24 | (uint64_t)p[5] << 16 | (uint64_t)p[6] << 8 | (uint64_t)p[7];
    }
    return (uint64_t)p[7] << 56 | (uint64_t)p[6] << 48 | (uint64_t)p[5] << 40 | (uint64_t)p[4] << 32 |
        (uint64_t)p[3] << 24 | (uint64_t)p[2] << 16 | (uint64_t)p[1] << 8 | (uint64_t)p[0];
}

#endif
