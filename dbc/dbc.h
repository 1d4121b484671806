/*
 * dbc.h - a runtime DBC engine: parse a DBC file once, then pack and unpack
 * signals between physical values and frame bytes.
 *
 * Set-up (dbc_load_*) allocates; everything that takes a loaded database
 * (lookups, encode, decode) never allocates, never blocks and runs in bounded
 * time (at most 64 iterations per signal, or the number of messages/signals
 * for a lookup by name), so it may be called from the real-time loop.
 *
 * What is parsed: VERSION, BU_, BO_ (bit 31 of the ID = extended 29-bit ID),
 * SG_ (both byte orders, signed/unsigned, 1..64 bits, factor/offset, [min|max],
 * unit, receivers, multiplexing "M" / "mN" / nested "mNM"), SG_MUL_VAL_ (the switch
 * and the value ranges of a multiplexed signal), CM_ (global, BU_, BO_, SG_),
 * VAL_, BA_DEF_ / BA_DEF_DEF_ / BA_ (the message attributes GenMsgCycleTime and
 * DrillhilE2E are interpreted; all other attributes are checked for syntax and
 * skipped), SIG_VALTYPE_ (1 = IEEE float 32, 2 = IEEE double 64).
 * Skipped after a syntax check up to their ';': NS_ (its indented list), BS_,
 * VAL_TABLE_, BO_TX_BU_, EV_, ENVVAR_DATA_, SGTYPE_, SIG_GROUP_, SIG_TYPE_REF_,
 * CAT_DEF_, CAT_, FILTER, BA_DEF_REL_, BA_REL_, BA_DEF_DEF_REL_,
 * BA_DEF_SGTYPE_, BA_SGTYPE_, SGTYPE_VAL_, BU_SG_REL_, BU_EV_REL_, BU_BO_REL_.
 *
 * Every problem of a file is reported in one pass, each as a diagnostic
 * (file:line:col: warning|error: message); a statement with an error is skipped
 * up to the next statement and parsing goes on.
 *
 * Warnings (the file loads; the repair is in the message and in docs/traces.md):
 * a UTF-8 byte-order mark (skipped), a missing ';' at the end of a line (the line
 * ends the statement), a name that starts with a digit (accepted), a duplicate
 * node name (the second ignored), something else than a name in BU_ (skipped), a
 * duplicate message name (lookups by name find the first), a 29-bit ID without the bit-31 flag (taken as
 * extended), [min|max] with min > max (no range), a signal that runs past its
 * message's DLC (kept; it decodes only from a frame long enough), CM_ SG_
 * without a signal name and CM_ / VAL_ / BA_ / SIG_VALTYPE_ / SG_MUL_VAL_
 * naming a message, signal or node that does not exist (the statement ignored),
 * SG_MUL_VAL_ for a signal that is not multiplexed (ignored), unknown keywords
 * (the statement skipped).
 *
 * Errors (the load fails, no partial result): syntax errors, a line that ends
 * early, numbers that do not parse or do not fit, a zero factor, a signal of 0 or
 * more than 64 bits, float signals whose length is not 32/64, an ID beyond 29
 * bits, duplicate message IDs, duplicate signal names within a message,
 * a multiplexed signal without a switch (or with several and no SG_MUL_VAL_
 * saying which), an SG_MUL_VAL_ switch that is not a switch, a multiplexer cycle,
 * a non-integer switch, unterminated strings, NUL bytes.
 * With dbc_load_opts.strict every warning is an error (the historical behaviour;
 * dbc_load_file and dbc_load_string load strictly).
 *
 * Byte orders: @1 = Intel (little endian), the start bit is the LSB, bits are
 * numbered 8*byte + bit. @0 = Motorola (big endian), the start bit is the MSB in
 * the same "sawtooth" numbering (bit 7 of byte 0 is 7, bit 0 of byte 1 is 8),
 * the following bits go towards bit 0 of that byte, then on to bit 7 of the
 * next byte.
 */
#ifndef DRILLHIL_DBC_H
#define DRILLHIL_DBC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/** Positive return of dbc_signal_encode*: the value was clamped (and written). */
#define DBC_SATURATED 1

/** Largest frame the engine packs: CAN FD, 64 bytes. */
#define DBC_MAX_DLC 64u

/**
 * Most messages a DBC may define: a load with more fails ("FILE:LINE:COL: more than N
 * messages"). Checks of a new message against the earlier ones are linear, so this bounds a
 * load to a fraction of a second; real catalogs have a few thousand messages at most.
 */
#define DBC_MAX_MESSAGES 8192u

/** At most this many diagnostics are kept per load (dbc_db.diags); the rest are counted. */
#define DBC_MAX_DIAGS 1000u

typedef enum { DBC_SEV_ERROR, DBC_SEV_WARNING } dbc_severity;

/** Where and why a load failed (or warned). line and col are 1-based; 0 when unknown. */
typedef struct {
    char file[256];
    unsigned line;
    unsigned col;
    char message[200];
    dbc_severity severity;
} dbc_diag;

/** How dbc_load_*_opts loads. Zero-initialised: lenient. */
typedef struct {
    bool strict; /* every warning is an error: the load fails */
} dbc_load_opts;

typedef enum { DBC_INTEL, DBC_MOTOROLA } dbc_byte_order;
typedef enum { DBC_VT_INT, DBC_VT_FLOAT32, DBC_VT_FLOAT64 } dbc_value_type;
typedef enum {
    DBC_MUX_NONE,        /* always present */
    DBC_MUX_SWITCH,      /* "M": the multiplexer switch of its message */
    DBC_MUX_MULTIPLEXED, /* "mN": present when the switch's raw value is N */
} dbc_mux_kind;

/** Switch raw values lo..hi (inclusive) for which a multiplexed signal is present. */
typedef struct {
    uint64_t lo, hi;
} dbc_mux_range;

/** One VAL_ entry: raw value -> name. */
typedef struct {
    int64_t value;
    char *name;
} dbc_value;

typedef struct dbc_signal {
    char *name;
    unsigned start_bit; /* as written in the DBC (Intel: LSB, Motorola: MSB) */
    unsigned length;    /* bits, 1..64 */
    dbc_byte_order order;
    bool is_signed;
    dbc_value_type value_type;
    double factor; /* physical = raw * factor + offset */
    double offset;
    double min; /* [min|max] as written; has_range false for [0|0] */
    double max;
    bool has_range;
    char *unit;       /* "" when none */
    char **receivers; /* n_receivers names (Vector__XXX included as written) */
    size_t n_receivers;
    char *comment;                       /* NULL when none */
    dbc_mux_kind mux;                    /* "mNM" (nested) is DBC_MUX_MULTIPLEXED with is_switch set */
    uint32_t mux_value;                  /* DBC_MUX_MULTIPLEXED only: the N of mN as written */
    bool is_switch;                      /* "M" or "mNM": other signals select on its raw value */
    const struct dbc_signal *mux_parent; /* multiplexed: the switch it selects on (SG_MUL_VAL_,
                                          * else the message's only "M") */
    dbc_mux_range *mux_ranges;           /* SG_MUL_VAL_ ranges (n_mux_ranges); none: present at mux_value */
    size_t n_mux_ranges;
    dbc_value *values; /* VAL_ table, n_values entries, in file order */
    size_t n_values;
    unsigned layout_pos; /* derived: Intel = start_bit; Motorola = MSB as 8*byte + (7 - bit) */
} dbc_signal;

typedef struct {
    uint32_t id; /* 11- or 29-bit identifier, without the bit-31 flag */
    bool extended;
    char *name;
    unsigned dlc; /* bytes, 0..64 */
    char *sender;
    char *comment;       /* NULL when none */
    int cycle_time_ms;   /* GenMsgCycleTime (its BA_DEF_DEF_ default, else 0) */
    bool e2e;            /* DrillhilE2E = 1: byte 0 CRC, low nibble of byte 1 counter (dbc/e2e.h) */
    dbc_signal *signals; /* n_signals, in file order */
    size_t n_signals;
    const dbc_signal *mux_switch; /* the (first) top-level switch "M"; NULL when not multiplexed */
} dbc_message;

typedef struct {
    char *version;
    char **nodes;         /* BU_ */
    char **node_comments; /* parallel to nodes; NULL entries when none */
    size_t n_nodes;
    dbc_message *messages; /* in file order */
    size_t n_messages;
    char *comment;      /* global CM_, NULL when none */
    uint32_t *id_slots; /* hash of (ID, extended) -> message index + 1; id_mask + 1 slots */
    size_t id_mask;
    dbc_diag *diags; /* dbc_load_*_opts: every diagnostic in file order (at most
                      * DBC_MAX_DIAGS), freed by dbc_free */
    size_t n_diags;
    size_t n_errors; /* counted, also beyond DBC_MAX_DIAGS */
    size_t n_warnings;
} dbc_db;

/**
 * Parse the DBC file at path into *db (which need not be initialised).
 * Returns 0, or on failure a negative code with *diag filled and *db empty
 * (safe to dbc_free):
 *   -EINVAL db or path NULL, -errno of fopen/read (e.g. -ENOENT), -EFBIG file
 *   larger than 16 MiB, -ENOMEM, -EBADMSG malformed content (diag says where and why).
 * diag may be NULL.
 */
int dbc_load_file(dbc_db *db, const char *path, dbc_diag *diag);

/** As dbc_load_file, from a NUL-terminated string (-EINVAL: db or text NULL); name is used
 * in diagnostics. */
int dbc_load_string(dbc_db *db, const char *text, const char *name, dbc_diag *diag);

/**
 * As dbc_load_file / dbc_load_string, lenient unless opts->strict (opts NULL: lenient), and
 * keeping every diagnostic in db->diags: on success the warnings, on failure (-EBADMSG) the
 * errors and warnings; *db then holds no messages but the diagnostics, so a caller must
 * dbc_free it after either outcome. first (may be NULL) gets the first error, or when there is
 * none the first warning (message empty when the file is clean).
 */
int dbc_load_file_opts(dbc_db *db, const char *path, const dbc_load_opts *opts, dbc_diag *first);
int dbc_load_string_opts(dbc_db *db, const char *text, const char *name, const dbc_load_opts *opts, dbc_diag *first);

/** Release everything dbc_load_* allocated; *db becomes empty. NULL-safe. */
void dbc_free(dbc_db *db);

/** "file:line:col: error: message" ("warning: " for a warning; "file: message" when the line
 * is unknown) into buf (always NUL-terminated when size > 0). Returns buf. */
char *dbc_diag_format(const dbc_diag *diag, char *buf, size_t size);

/** Lookups: NULL when not found. dbc_message_by_id takes constant time (a hash table). */
const dbc_message *dbc_message_by_name(const dbc_db *db, const char *name);
const dbc_message *dbc_message_by_id(const dbc_db *db, uint32_t id, bool extended);
const dbc_signal *dbc_signal_by_name(const dbc_message *msg, const char *name);
/** Index of a signal in the database-wide catalog order (messages in file order, their
 * signals in file order). Lets a caller keep a flat table. -EINVAL on NULL, -ENOENT when
 * sig is not in db. */
long dbc_signal_index(const dbc_db *db, const dbc_signal *sig);

/** Decimals that show one raw step of an integer signal exactly (from factor and
 * offset, at most 15), for printing values. -EDOM for float/double signals (no fixed
 * step), -EINVAL on NULL. */
int dbc_signal_decimals(const dbc_signal *sig);

/** How dbc_value_format prints one signal (dbc_value_format_init fills it; caller-owned). 32
 * bytes: a decoder holds one per signal, and a frame's few share cache lines. */
typedef struct {
    long long scale; /* factor * 10^decimals (1 when plain) */
    long long bias;  /* offset * 10^decimals (0 when plain) */
    int decimals;    /* dbc_signal_decimals, or -1 for floats */
    bool fixed;      /* the value is (raw * scale + bias) / 10^decimals exactly */
    bool plain;      /* factor 1, offset 0: the raw integer itself */
    bool in_range;   /* fixed, and raw * scale + bias cannot overflow for any raw of the signal */
    /* dbc_value_format_word: the signal read from a frame's first 8 bytes as one word */
    bool word;      /* it applies: plain or in_range, at most 63 bits, within the first 8 bytes */
    bool big;       /* Motorola: the word is big-endian */
    bool is_signed; /* the raw value is sign-extended */
    uint8_t shift;  /* the raw value's place in the word */
    uint8_t length; /* its bits (1..63) */
} dbc_value_fmt;

/** The format of sig's values (-EINVAL on NULL). */
int dbc_value_format_init(dbc_value_fmt *f, const dbc_signal *sig);

/**
 * The physical value of raw as text: integers exactly; scaled integers with the decimals of
 * one raw step, as the exact decimal of raw * factor + offset (what "%.*f" of the double
 * prints, without its noise); floats with 9 (float) / 17 (double) significant digits.
 * NUL-terminated; returns the length (truncated to size - 1), or 0 when size is 0.
 * No allocation: for a decoder's inner loop.
 */
size_t dbc_value_format(const dbc_value_fmt *f, const dbc_signal *sig, uint64_t raw, char *buf, size_t size);

#define DBC_VALUE_WORD_MAX 32u /* the room dbc_value_format_word writes to, NUL included */

/**
 * The same text as dbc_value_format for a signal whose f->word is set, read from the frame's
 * first 8 bytes (data holds at least 8): one load, no bounds to check, no branch on the
 * signal's kind. buf holds DBC_VALUE_WORD_MAX bytes; the text is NUL-terminated, its length
 * returned (at most 21). For a decoder's inner loop; 0 and
 * nothing written when f->word is false.
 */
size_t dbc_value_format_word(const dbc_value_fmt *f, const uint8_t *data, char *buf);

/** Name of a raw value in the signal's VAL_ table, or NULL. */
const char *dbc_value_name(const dbc_signal *sig, int64_t raw);

/** The raw value of a name in the signal's VAL_ table (exact match) into *raw: 0, or -ENOENT. */
int dbc_value_of(const dbc_signal *sig, const char *name, int64_t *raw);

/**
 * Raw bits of the signal from data[0..len-1]. *raw holds the bit pattern
 * (zero-extended; for signed integer signals use dbc_raw_to_signed).
 * Returns 0, -EINVAL on NULL arguments, -ERANGE when the signal reaches beyond len.
 */
int dbc_signal_decode_raw(const dbc_signal *sig, const uint8_t *data, size_t len, uint64_t *raw);

/**
 * Write the low `length` bits of raw into the signal's place in data; the other
 * bits of data are kept. Returns 0, -EINVAL on NULL, -ERANGE when the signal
 * reaches beyond len or raw does not fit in length bits (as an unsigned value,
 * or as a sign-extended value for signed signals).
 */
int dbc_signal_encode_raw(const dbc_signal *sig, uint64_t raw, uint8_t *data, size_t len);

/** Sign-extend a raw pattern of a signed integer signal (identity for unsigned). */
int64_t dbc_raw_to_signed(const dbc_signal *sig, uint64_t raw);

/** Physical value of a raw pattern: raw * factor + offset, IEEE reinterpretation for floats. */
double dbc_raw_to_physical(const dbc_signal *sig, uint64_t raw);

/** Physical value of the signal in data. Returns as dbc_signal_decode_raw. */
int dbc_signal_decode(const dbc_signal *sig, const uint8_t *data, size_t len, double *physical);

/**
 * Pack a physical value. Out-of-range values are clamped to [min|max] (when the
 * DBC gives a range) and to what the raw field can hold; the clamped value is
 * written and DBC_SATURATED returned. Rounding is to the nearest raw step, so a
 * written value may lie up to half a step outside [min|max].
 * A double holds 53 bits: integer signals wider than that are exact only through
 * dbc_signal_encode_raw.
 * Returns 0, DBC_SATURATED, -EINVAL on NULL or a NaN value (nothing written),
 * -ERANGE when the signal reaches beyond len (nothing written).
 */
int dbc_signal_encode(const dbc_signal *sig, double physical, uint8_t *data, size_t len);

/**
 * Whether sig is carried by this frame: true for non-multiplexed signals and the
 * top-level switch; for a multiplexed signal true when its switch is carried and
 * the switch's raw value in data is in its SG_MUL_VAL_ ranges (or is its mN
 * value when it has none), following nested switches up to the top one.
 * False when a switch lies beyond len. Bounded: at most n_signals levels.
 */
bool dbc_signal_active(const dbc_message *msg, const dbc_signal *sig, const uint8_t *data, size_t len);

#endif
