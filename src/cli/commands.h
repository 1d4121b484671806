/*
 * commands.h - the drillhil subcommands, one file each (src/cli/cmd_*.c).
 *
 * Each takes the arguments after the subcommand name (argv[0] is the
 * subcommand itself) and returns the process exit status:
 *   0 success, 1 runtime failure (I/O, bus), 2 bad usage or bad input.
 * Only this layer prints or exits; the modules below return error codes.
 *
 * A command's large state (configurations, dictionaries, buffers) is allocated on the heap when
 * the command starts, never kept in function statics: the binary's .bss holds every command's
 * statics, and `drillhil run --rt`'s mlockall locks and faults in all of it (6 MB before).
 */
#ifndef DRILLHIL_CLI_COMMANDS_H
#define DRILLHIL_CLI_COMMANDS_H

/** `drillhil batch`: offline run of a plant with an internal drive source. */
int cmd_batch(int argc, char **argv);
/** `drillhil presets`: list the built-in parameter presets. */
int cmd_presets(int argc, char **argv);
/** `drillhil config`: list every configuration key (`--markdown` for docs). */
int cmd_config(int argc, char **argv);
/** `drillhil decode`: candump -L log to readable lines or CSV through a DBC. */
int cmd_decode(int argc, char **argv);
/** `drillhil protocol`: the message catalog of a DBC as Markdown (docs/protocol.md). */
int cmd_protocol(int argc, char **argv);
/** `drillhil test`: controller test scenarios with verdicts (docs/testing.md). */
int cmd_test(int argc, char **argv);
/** `drillhil run`: the HIL emulator on a SocketCAN interface. */
int cmd_run(int argc, char **argv);
/** `drillhil stats`: timing, integrity and bus load of a candump -L trace. */
int cmd_stats(int argc, char **argv);
/** `drillhil monitor`: live view of a CAN bus through a DBC (read-only). */
int cmd_monitor(int argc, char **argv);
/** `drillhil eds`: the CiA 306 EDS of the CiA 402 node (`run --protocol cia402`). */
int cmd_eds(int argc, char **argv);
/** `drillhil plot`: signals of a candump -L trace through gnuplot, one panel per unit. */
int cmd_plot(int argc, char **argv);
/** `drillhil sweep`: the stick-slip map over (rpm, WOB), local workers or a plan to fan out. */
int cmd_sweep(int argc, char **argv);
/** `drillhil send`: a frame of a DBC message from signal values by name, once or cyclically. */
int cmd_send(int argc, char **argv);
/** `drillhil ctl`: an EMU_CTRL to a running emulator and its EMU_STATUS answer. */
int cmd_ctl(int argc, char **argv);
/** `drillhil sdo`: SDO client and NMT master for a CANopen node (read, write, nmt). */
int cmd_sdo(int argc, char **argv);

#endif
