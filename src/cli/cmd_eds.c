/*
 * cmd_eds.c - `drillhil eds --node-id N [--dcf] [--bitrate N]`: the CiA 306 electronic data sheet
 * of the CiA 402 node (`drillhil run --protocol cia402`), written from the one object table of
 * src/canopen/co_od.c, so the master's configuration tool imports exactly what the node has; with
 * --dcf the device configuration file of that node: [DeviceComissioning] NodeID and Baudrate, and
 * each entry's ParameterValue (its value on node N at power-on, $NODEID resolved).
 * The defaults are those of the configuration given (--preset, --config, --set): 0x1006 from
 * loop.cmd_period (0: the catalog's 10 ms), 0x6076 from drive.torque_max, the velocity unit
 * from canopen.velocity_unit (said in [Comments], with the modes and homing methods of the tables).
 */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "canopen/co_od.h"
#include "cli/cli_config.h"
#include "cli/cli_trace.h"
#include "cli/commands.h"
#include "config/hil.h"
#include "config/preset.h"

#define DEFAULT_PERIOD_S 0.01 /* TD_CMD's GenMsgCycleTime in the catalog: the loop's default period */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: drillhil eds --node-id N [--dcf] [--bitrate N] [--preset NAME] [--config FILE]\n"
            "                    [--set section.key=value]...\n\n"
            "Print the CiA 306 electronic data sheet (EDS, INI format) of the CiA 402 drive node that\n"
            "`drillhil run --protocol cia402 --node-id N` is, for a CANopen master's configuration tool.\n"
            "Every object of the node's dictionary is listed with its type, access, PDO mapping,\n"
            "limits and default; COB-IDs as $NODEID+... The configuration sets 0x1006 (loop.cmd_period),\n"
            "0x6076 (drive.torque_max) and the velocity unit (canopen.velocity_unit). docs/canopen.md.\n\n"
            "  --node-id N   1..127 (required; the file's [DeviceComissioning] NodeID)\n"
            "  --dcf         a device configuration file (DCF) instead: each entry's ParameterValue is\n"
            "                its value on node N at power-on ($NODEID resolved)\n"
            "  --bitrate N   the bus's bit rate in bit/s, a CiA 301 one: 10000 20000 50000 125000 250000\n"
            "                500000 800000 1000000 (default 500000; [DeviceComissioning] Baudrate in kbit/s)\n"
            "  --preset, --config, --set   as for drillhil run\n\n"
            "Exit status: 0 written, 1 a write error, 2 bad usage or configuration.\n");
}

typedef struct {
    long node_id;
    long bitrate; /* bit/s */
    bool dcf;
} eds_args;

/* The values a file shows: the defaults ($NODEID symbolic) and, for a DCF, node N's. */
typedef struct {
    const co_objs *def;  /* node ID 0: the table's own numbers */
    const co_objs *node; /* NULL: an EDS */
} eds_values;

/* EDS AccessType, indexed by co_access. */
static const char *const access_names[] = {[CO_RO] = "ro", [CO_RW] = "rw", [CO_CONST] = "const"};

/* The full range of an integer type: limits inside it are written as LowLimit/HighLimit. */
static void type_range(co_type t, int64_t *lo, int64_t *hi)
{
    const int bits = t == CO_I8 || t == CO_U8 ? 8 : t == CO_I16 || t == CO_U16 ? 16 : 32;
    const bool is_signed = t == CO_I8 || t == CO_I16 || t == CO_I32;
    *lo = is_signed ? -((int64_t)1 << (bits - 1)) : 0;
    *hi = is_signed ? ((int64_t)1 << (bits - 1)) - 1 : ((int64_t)1 << bits) - 1;
}

/* KEY=the value of e in o; symbolic: a node-ID relative default as $NODEID+... */
static void value(const char *key, const co_od_entry *e, const co_objs *o, bool symbolic)
{
    if (e->type == CO_VSTR) {
        printf("%s=%s\n", key, (const char *)o + e->offset);
    } else if (symbolic && (e->flags & CO_F_NODEID) != 0) {
        printf("%s=$NODEID+0x%" PRIX64 "\n", key, (uint64_t)e->def);
    } else if (e->type == CO_U32) { /* identifiers, mapping entries, bit fields: hex reads best */
        printf("%s=0x%08" PRIX64 "\n", key, (uint64_t)co_od_get(o, e));
    } else {
        printf("%s=%" PRId64 "\n", key, co_od_get(o, e));
    }
}

static void entry(const co_od_entry *e, const eds_values *v, bool in_record)
{
    if (in_record) {
        printf("[%04Xsub%X]\n", e->index, e->sub);
    } else {
        printf("[%04X]\n", e->index);
    }
    printf("ParameterName=%s\nObjectType=0x7\nDataType=0x%04X\nAccessType=%s\n", co_od_sub_name(e), (unsigned)e->type,
           access_names[e->access]);
    if (e->type != CO_VSTR) {
        int64_t lo;
        int64_t hi;
        type_range(e->type, &lo, &hi);
        if (e->min != lo || e->max != hi) {
            printf("LowLimit=%" PRId64 "\nHighLimit=%" PRId64 "\n", e->min, e->max);
        }
    }
    value("DefaultValue", e, v->def, true);
    if (v->node != NULL) {
        value("ParameterValue", e, v->node, false);
    }
    printf("PDOMapping=%d\n\n", e->pdo ? 1 : 0);
}

/* One object: a variable, or a record/array header and its sub-entries (t[i] is its sub 0). */
static size_t object(const co_od_entry *t, size_t n, size_t i, const eds_values *v)
{
    size_t j = i + 1;
    while (j < n && t[j].index == t[i].index) {
        j++;
    }
    if (t[i].objcode == CO_VAR) {
        entry(&t[i], v, false);
        return j;
    }
    printf("[%04X]\nParameterName=%s\nObjectType=0x%X\nSubNumber=%zu\n\n", t[i].index, t[i].name,
           (unsigned)t[i].objcode, j - i);
    for (size_t k = i; k < j; k++) {
        entry(&t[k], v, true);
    }
    return j;
}

/* The object list of one [MandatoryObjects]-style section: indices for which keep() holds. */
static void object_list(const char *section, const co_od_entry *t, size_t n, bool (*keep)(uint16_t))
{
    size_t count = 0;
    for (size_t i = 0; i < n; i++) {
        count += t[i].sub == 0 && keep(t[i].index) ? 1u : 0u;
    }
    printf("[%s]\nSupportedObjects=%zu\n", section, count);
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (t[i].sub == 0 && keep(t[i].index)) {
            printf("%zu=0x%04X\n", ++k, t[i].index);
        }
    }
    putchar('\n');
}

static bool mandatory(uint16_t index)
{
    return index == 0x1000 || index == 0x1001 || index == 0x1018;
}

static bool optional(uint16_t index)
{
    return !mandatory(index) && (index < 0x2000 || index >= 0x6000);
}

static bool manufacturer(uint16_t index)
{
    return index >= 0x2000 && index < 0x6000;
}

/* "1 PP, 3 PV, ..." of the mode table (co_od_mode_supported) and "0, 35, 37" of the homing methods. */
static void comment_lists(char *modes, size_t mn, char *methods, size_t hn)
{
    size_t k = 0;
    modes[0] = '\0';
    for (int m = -128; m <= 127; m++) {
        if (co_od_mode_supported(m) && k < mn) {
            k += (size_t)snprintf(modes + k, mn - k, "%s%d %s", k > 0 ? ", " : "", m, co_od_mode_name(m));
        }
    }
    k = 0;
    methods[0] = '\0';
    for (int h = -128; h <= 127; h++) {
        if (co_od_homing_supported(h) && k < hn) {
            k += (size_t)snprintf(methods + k, hn - k, "%s%d", k > 0 ? ", " : "", h);
        }
    }
}

static void header(const eds_args *a, double unit_rpm)
{
    char modes[160];
    char methods[80];
    comment_lists(modes, sizeof modes, methods, sizeof methods);
    printf("[FileInfo]\nFileName=drillhil-cia402.%s\nFileVersion=1\nFileRevision=0\nEDSVersion=4.0\n"
           "Description=drillhil: the drill-string emulator as a CiA 402 drive node\nCreatedBy=drillhil eds\n\n"
           "[DeviceInfo]\nVendorName=drillhil\nVendorNumber=0x00000000\n"
           "ProductName=drillhil CiA 402 top drive emulator\nProductNumber=0x00000402\n"
           "RevisionNumber=0x00010000\nOrderCode=drillhil\n"
           "BaudRate_10=1\nBaudRate_20=1\nBaudRate_50=1\nBaudRate_125=1\nBaudRate_250=1\nBaudRate_500=1\n"
           "BaudRate_800=1\nBaudRate_1000=1\nSimpleBootUpMaster=0\nSimpleBootUpSlave=1\nGranularity=8\n"
           "DynamicChannelsSupported=0\nGroupMessaging=0\nNrOfRXPDO=%u\nNrOfTXPDO=%u\nLSS_Supported=0\n\n"
           "[DummyUsage]\nDummy0001=0\nDummy0002=0\nDummy0003=0\nDummy0004=0\nDummy0005=0\nDummy0006=0\n"
           "Dummy0007=0\n\n"
           "[Comments]\nLines=5\nLine1=Velocities (0x606C, 0x60FF) in units of %.9g rpm, ramps (0x6083-0x6085) in "
           "those units per s\nLine2=Torques (0x6071, 0x6072, 0x6077) in per mille of 0x6076 (mN.m); positions "
           "(0x6062, 0x6064, 0x607A) in increments, 0x608F per revolution\nLine3=SDO abort codes and the state "
           "machine: docs/canopen.md\nLine4=Modes of operation (0x6060, 0x6502 = 0x%04" PRIX32 "): %s\n"
           "Line5=Homing methods (0x6098): %s\n\n"
           "[DeviceComissioning]\nNodeID=%ld\nNodeName=drillhil\nBaudrate=%ld\nNetNumber=1\nNetworkName=drillhil\n"
           "CANopenManager=0\nLSS_SerialNumber=1\n\n",
           a->dcf ? "dcf" : "eds", CO_PDO_COUNT, CO_PDO_COUNT, unit_rpm, co_od_supported_modes(), modes, methods,
           a->node_id, a->bitrate / 1000);
}

/* --bitrate: one of CiA 301's bit rates [bit/s]. */
static int parse_bitrate(const char *arg, long *out)
{
    static const long rates[] = {10000, 20000, 50000, 125000, 250000, 500000, 800000, 1000000};
    if (cli_parse_long("drillhil eds", "bitrate", arg, 10000, 1000000, out) != 0) {
        return -1;
    }
    for (size_t i = 0; i < sizeof rates / sizeof rates[0]; i++) {
        if (rates[i] == *out) {
            return 0;
        }
    }
    fprintf(stderr,
            "drillhil eds: --bitrate %s: not a CiA 301 bit rate (10000 20000 50000 125000 250000 500000 "
            "800000 1000000)\n",
            arg);
    return -1;
}

/* One of eds's own options: 0, or -1 after a message. */
static int own_option(int c, const char *arg, eds_args *a)
{
    enum { OPT_NODE_ID = CLI_OPT_OWN, OPT_DCF, OPT_BITRATE };
    if (c == OPT_DCF) {
        a->dcf = true;
        return 0;
    }
    if (c == OPT_BITRATE) {
        return parse_bitrate(arg, &a->bitrate);
    }
    char *end = NULL;
    a->node_id = strtol(arg, &end, 10);
    if (end == arg || *end != '\0' || a->node_id < 1 || a->node_id > 127) {
        fprintf(stderr, "drillhil eds: --node-id %s: expected a CANopen node ID 1..127\n", arg);
        return -1;
    }
    return 0;
}

static int parse(int argc, char **argv, cli_sources *src, eds_args *a)
{
    static const struct option opts[] = {
        {"help", no_argument, NULL, 'h'},
        CLI_SOURCE_OPTIONS,
        {"node-id", required_argument, NULL, CLI_OPT_OWN},
        {"dcf", no_argument, NULL, CLI_OPT_OWN + 1},
        {"bitrate", required_argument, NULL, CLI_OPT_OWN + 2},
        {NULL, 0, NULL, 0},
    };
    int c;
    optind = 0;
    while ((c = getopt_long(argc, argv, "+:h", opts, NULL)) != -1) {
        const int rc = cli_sources_option(src, "drillhil eds", c, optarg);
        if (rc < 0) {
            return -1;
        }
        if (rc == 1) {
            continue;
        }
        if (c == 'h') {
            usage(stdout);
            exit(0);
        }
        if (c < CLI_OPT_OWN || c > CLI_OPT_OWN + 2) {
            cli_option_error("drillhil eds", c, argv, opts);
            return -1;
        }
        if (own_option(c, optarg, a) != 0) {
            return -1;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "drillhil eds: unexpected argument '%s' (see --help)\n", argv[optind]);
        return -1;
    }
    if (a->node_id == 0) {
        fprintf(stderr, "drillhil eds: --node-id N is required (1..127)\n");
        return -1;
    }
    return 0;
}

/* The command's large state, on the heap (commands.h). */
typedef struct eds_command {
    sim_config sc;
    hil_config hc;
    config cfg;
    co_objs def;
    co_objs node;
} eds_command;

static int cmd_eds_body(void *state, int argc, char **argv)
{
    eds_command *const c = state;
    sim_config *const sc = &c->sc;
    hil_config *const hc = &c->hc;
    config *const cfg = &c->cfg;
    cli_sources src = {.preset = "field-wave"};
    eds_args a = {.bitrate = 500000};
    if (parse(argc, argv, &src, &a) < 0 || cli_load_config("drillhil eds", &src, sc, hc, cfg) < 0) {
        return 2;
    }
    const double period_s = hc->cmd_period_s > 0.0 ? hc->cmd_period_s : DEFAULT_PERIOD_S;
    const uint32_t cycle_us = (uint32_t)llround(period_s * 1e6);
    const uint32_t rated_mnm = (uint32_t)llround(fmin(sc->drive.torque_max_nm * 1e3, 4e9));
    co_objs *const def = &c->def;
    co_objs *const node = &c->node;
    co_od_defaults(def, 0, cycle_us, rated_mnm);
    co_od_defaults(node, (uint8_t)a.node_id, cycle_us, rated_mnm);
    const eds_values v = {def, a.dcf ? node : NULL};
    size_t n;
    const co_od_entry *t = co_od_table(&n);
    header(&a, hc->co_velocity_unit_rpm);
    object_list("MandatoryObjects", t, n, mandatory);
    object_list("OptionalObjects", t, n, optional);
    object_list("ManufacturerObjects", t, n, manufacturer);
    for (size_t i = 0; i < n;) {
        i = object(t, n, i, &v);
    }
    errno = 0; /* a full disk: the last write's errno, or the flush's */
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "drillhil eds: writing the %s to stdout failed: %s\n", a.dcf ? "DCF" : "EDS",
                errno != 0 ? strerror(errno) : "write error");
        return 1;
    }
    return 0;
}

int cmd_eds(int argc, char **argv)
{
    return cli_run_with_state("drillhil eds", sizeof(eds_command), cmd_eds_body, argc, argv);
}
