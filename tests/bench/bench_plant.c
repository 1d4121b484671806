/*
 * bench_plant.c - plant step throughput on one core (docs/performance.md).
 *   bench_plant MODEL_PRESET SECONDS_OF_SIM [key=value...]
 * Runs SECONDS_OF_SIM of simulated time BENCH_REPEATS times from the reset state and prints
 * the median over the runs: preset, cells, steps per run, CPU and wall seconds, steps/s and
 * real-time factor. The rates use the process CPU time: the machine is a shared VM, and wall
 * time there also counts the time other jobs held the core (both are printed).
 * The motor torque is a constant (zero-order hold) so the figure is the plant's own cost:
 * drive.torque with drive.source=torque, else 1.2 N.m (seed2dof) or 30 kN.m (a slipping bit).
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "config/config.h"
#include "config/preset.h"
#include "plant/plant.h"

#define BENCH_REPEATS 5

static double seconds(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, size_t n)
{
    qsort(v, n, sizeof v[0], cmp_double);
    return v[n / 2];
}

int main(int argc, char **argv)
{
    sim_config sc;
    config cfg;
    char msg[256];
    if (argc < 3 || preset_apply(argv[1], &sc) < 0) {
        fprintf(stderr, "usage: bench_plant PRESET SIM_SECONDS [section.key=value...]\n");
        return 2;
    }
    config_init(&cfg);
    (void)sim_config_register(&cfg, &sc);
    for (int i = 3; i < argc; i++) {
        if (config_set_arg(&cfg, argv[i], msg, sizeof msg) < 0) {
            fprintf(stderr, "%s\n", msg);
            return 2;
        }
    }
    plant *p;
    plant_diag pd;
    if (plant_create(&sc.plant, sc.dt_s, &p, &pd) < 0) {
        plant_diag_format(&pd, msg, sizeof msg);
        fprintf(stderr, "%s\n", msg);
        return 2;
    }
    char *end;
    const double sim_s = strtod(argv[2], &end);
    if (*end != '\0' || !(sim_s > 0.0)) {
        fprintf(stderr, "bench_plant: SIM_SECONDS: not a positive number: %s\n", argv[2]);
        return 2;
    }
    const long steps = (long)(sim_s / sc.dt_s);
    plant_input u = PLANT_INPUT_INIT;
    u.wob_n = sc.wob_n;
    /* drive.source=torque selects the constant; otherwise a torque that keeps the bit slipping */
    if (sc.drive.source == DRIVE_TORQUE) {
        u.torque_motor_nm = sc.drive.torque_nm;
    } else {
        u.torque_motor_nm = sc.plant.model == PLANT_SEED2DOF ? 1.2 : 30e3;
    }
    double cpu[BENCH_REPEATS], wall[BENCH_REPEATS];
    for (int r = 0; r < BENCH_REPEATS; r++) {
        plant_reset(p);
        const double c0 = seconds(CLOCK_PROCESS_CPUTIME_ID), w0 = seconds(CLOCK_MONOTONIC);
        for (long k = 0; k < steps; k++) {
            (void)plant_step(p, &u, sc.dt_s);
        }
        cpu[r] = seconds(CLOCK_PROCESS_CPUTIME_ID) - c0;
        wall[r] = seconds(CLOCK_MONOTONIC) - w0;
    }
    const double c = median(cpu, BENCH_REPEATS), w = median(wall, BENCH_REPEATS);
    printf("%-13s %-8s cells=%-5d substeps=%d steps=%ld median of %d: cpu=%.3f s wall=%.3f s  "
           "%.3g steps/s  %.4gx real time  (omega_bit %.3f)\n",
           argv[1], plant_model_name(sc.plant.model), plant_size(p), plant_substeps(p), steps, BENCH_REPEATS, c, w,
           (double)steps / c, (double)steps * sc.dt_s / c, plant_outputs_get(p)->omega_bit_rad_s);
    plant_free(p);
    return 0;
}
