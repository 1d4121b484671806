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
 * unit, receivers, simple multiplexing "M" / "mN"), CM_ (global, BU_, BO_, SG_),
 * VAL_, BA_DEF_ / BA_DEF_DEF_ / BA_ (the message attributes GenMsgCycleTime and
 * DrillhilE2E are interpreted; all other attributes are checked for syntax and
 * skipped), SIG_VALTYPE_ (1 = IEEE float 32, 2 = IEEE double 64).
 * Skipped after a syntax check up to their ';': NS_ (its indented list), BS_,
 * VAL_TABLE_, BO_TX_BU_, EV_, ENVVAR_DATA_, SGTYPE_, SIG_GROUP_, SIG_TYPE_REF_,
 * SG_MUL_VAL_, CAT_DEF_, CAT_, FILTER, BA_DEF_REL_, BA_REL_, BA_DEF_DEF_REL_,
 * BA_DEF_SGTYPE_, BA_SGTYPE_, SGTYPE_VAL_, BU_SG_REL_, BU_EV_REL_, BU_BO_REL_.
 *
 * Rejected with a diagnostic (file:line:col: message) and no partial result:
 * syntax errors, a line that ends early, numbers that do not parse or do not
 * fit, a signal that does not fit the message's DLC (or 64 bytes), float
 * signals whose length is not 32/64, duplicate message names or IDs, duplicate
 * signal names within a message, references (CM_, VAL_, BA_, SIG_VALTYPE_) to
 * unknown messages or signals, a multiplexed signal without a switch, more than
 * one switch in a message, unterminated strings.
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

/** Where and why a load failed. line and col are 1-based; 0 when unknown. */
typedef struct {
    char file[256];
    unsigned line;
    unsigned col;
    char message[200];
} dbc_diag;

typedef enum { DBC_INTEL, DBC_MOTOROLA } dbc_byte_order;
typedef enum { DBC_VT_INT, DBC_VT_FLOAT32, DBC_VT_FLOAT64 } dbc_value_type;
typedef enum {
    DBC_MUX_NONE,        /* always present */
    DBC_MUX_SWITCH,      /* "M": the multiplexer switch of its message */
    DBC_MUX_MULTIPLEXED, /* "mN": present when the switch's raw value is N */
} dbc_mux_kind;

/** One VAL_ entry: raw value -> name. */
typedef struct {
    int64_t value;
    char *name;
} dbc_value;

typedef struct {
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
    char *comment; /* NULL when none */
    dbc_mux_kind mux;
    uint32_t mux_value; /* DBC_MUX_MULTIPLEXED only */
    dbc_value *values;  /* VAL_ table, n_values entries, in file order */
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
    const dbc_signal *mux_switch; /* NULL when not multiplexed */
} dbc_message;

typedef struct {
    char *version;
    char **nodes;         /* BU_ */
    char **node_comments; /* parallel to nodes; NULL entries when none */
    size_t n_nodes;
    dbc_message *messages; /* in file order */
    size_t n_messages;
    char *comment; /* global CM_, NULL when none */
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

/** Release everything dbc_load_* allocated; *db becomes empty. NULL-safe. */
void dbc_free(dbc_db *db);

/** "file:line:col: message" into buf (always NUL-terminated when size > 0). Returns buf. */
char *dbc_diag_format(const dbc_diag *diag, char *buf, size_t size);

/** Lookups: NULL when not found. */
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

/** Name of a raw value in the signal's VAL_ table, or NULL. */
const char *dbc_value_name(const dbc_signal *sig, int64_t raw);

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
 * switch, for an mN signal true when the switch's raw value in data is N.
 * False when the switch lies beyond len.
 */
bool dbc_signal_active(const dbc_message *msg, const dbc_signal *sig, const uint8_t *data, size_t len);

#endif
