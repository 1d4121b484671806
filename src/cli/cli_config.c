/* cli_config.c - see cli_config.h. */
#include "cli/cli_config.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cli_sources_option(cli_sources *src, const char *prog, int c, const char *arg)
{
    switch (c) {
    case CLI_OPT_PRESET:
        src->preset = arg;
        return 1;
    case CLI_OPT_CONFIG:
        src->config_path = arg;
        return 1;
    case CLI_OPT_DURATION:
        src->duration = arg;
        return 1;
    case CLI_OPT_SET:
        if (src->n_sets >= CLI_MAX_SETS) {
            fprintf(stderr, "%s: more than %d --set options\n", prog, CLI_MAX_SETS);
            return -ENOSPC;
        }
        src->sets[src->n_sets++] = arg;
        return 1;
    default:
        return 0;
    }
}

int cli_run_with_state(const char *prog, size_t size, int (*body)(void *state, int argc, char **argv), int argc,
                       char **argv)
{
    void *state = calloc(1, size);
    if (state == NULL) {
        fprintf(stderr, "%s: out of memory\n", prog);
        return 1;
    }
    const int rc = body(state, argc, argv);
    free(state);
    return rc;
}

void cli_option_error(const char *prog, int c, char *const *argv, const struct option *longopts)
{
    char msg[200];
    config_getopt_error(c, argv, longopts, msg, sizeof msg);
    fprintf(stderr, "%s: %s\n", prog, msg);
}

int cli_load_config(const char *prog, const cli_sources *src, sim_config *sc, hil_config *hc, config *cfg)
{
    char msg[512];
    if (preset_apply(src->preset, sc) < 0) {
        fprintf(stderr, "%s: --preset %s: unknown preset (see drillhil presets)\n", prog, src->preset);
        return -EINVAL;
    }
    hil_config_default(hc);
    config_init(cfg);
    if (sim_config_register(cfg, sc) < 0 || hil_config_register(cfg, hc) < 0) {
        fprintf(stderr, "%s: too many configuration keys\n", prog);
        return -EINVAL;
    }
    if (src->config_path != NULL && config_load_file(cfg, src->config_path, msg, sizeof msg) < 0) {
        fprintf(stderr, "%s: %s\n", prog, msg);
        return -EINVAL;
    }
    for (size_t i = 0; i < src->n_sets; i++) {
        if (config_set_arg(cfg, src->sets[i], msg, sizeof msg) < 0) {
            fprintf(stderr, "%s: %s\n", prog, msg);
            return -EINVAL;
        }
    }
    if (src->duration != NULL &&
        config_set(cfg, sim_config_key_name(offsetof(sim_config, duration_s)), src->duration, "--duration", msg,
                   sizeof msg) < 0) {
        fprintf(stderr, "%s: %s\n", prog, msg);
        return -EINVAL;
    }
    if (sim_config_resolve(cfg, sc, msg, sizeof msg) < 0 || sim_config_check(cfg, sc, msg, sizeof msg) < 0) {
        fprintf(stderr, "%s: %s\n", prog, msg);
        return -EINVAL;
    }
    return 0;
}

/* Each diagnostic as file:line:col: warning|error: message, then what became of the file. */
static void print_dbc_diags(const char *prog, const char *path, const dbc_db *db, bool loaded)
{
    char msg[512];
    for (size_t i = 0; i < db->n_diags; i++) {
        fprintf(stderr, "%s\n", dbc_diag_format(&db->diags[i], msg, sizeof msg));
    }
    const size_t total = db->n_errors + db->n_warnings;
    if (total > db->n_diags) {
        fprintf(stderr, "%s: %s: %zu more problems not shown\n", prog, path, total - db->n_diags);
    }
    if (!loaded) {
        fprintf(stderr, "%s: %s: %zu error%s, %zu warning%s: not loaded\n", prog, path, db->n_errors,
                db->n_errors == 1 ? "" : "s", db->n_warnings, db->n_warnings == 1 ? "" : "s");
    } else if (db->n_warnings > 0) {
        fprintf(stderr, "%s: %s: loaded with %zu warning%s (--strict refuses them)\n", prog, path, db->n_warnings,
                db->n_warnings == 1 ? "" : "s");
    }
}

int cli_load_dbc_mode(const char *prog, const char *path, bool strict, dbc_db *db)
{
    if (path == NULL) {
        fprintf(stderr, "%s: --dbc FILE is required (see --help)\n", prog);
        return -EINVAL;
    }
    const dbc_load_opts opts = {.strict = strict};
    dbc_diag first;
    const int rc = dbc_load_file_opts(db, path, &opts, &first);
    if (rc != 0 && rc != -EBADMSG) {
        char msg[512];
        fprintf(stderr, "%s: %s\n", prog, dbc_diag_format(&first, msg, sizeof msg));
        dbc_free(db);
        return -EINVAL;
    }
    print_dbc_diags(prog, path, db, rc == 0);
    if (rc != 0) {
        dbc_free(db);
        return -EINVAL;
    }
    return 0;
}

int cli_load_dbc(const char *prog, const char *path, dbc_db *db)
{
    return cli_load_dbc_mode(prog, path, false, db);
}
