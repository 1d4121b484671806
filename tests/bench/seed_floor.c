/*
 * seed_floor.c - the plain-C floor of octave_ratio (make bench, tests/bench/octave_bench.sh):
 * the seed-lab model (seed2dof, RK4, h = 0.01 s, the sine drive of src/config/preset.c) as one C
 * function with its state in locals - the 4 RK4 stages, sin() at the step's two new times,
 * nothing else: no plant_step, no outputs, no check, no SSI window, no CSV. Built with the house's
 * flags (-O2 -ffp-contract=off -fno-fast-math) and the operations in the order of
 * src/plant/seed2dof.c and plant_rk4, so that its final state equals `drillhil batch --preset
 * seed-lab --duration TEND`'s bit for bit (octave_bench.sh checks it). What drillhil's batch
 * costs above this is its own doing; what Octave costs above it, the interpreter's.
 *
 *   seed_floor TEND    prints: seed_floor steps=N cpu_s=S phi_top=.. phi_bit=.. omega_top=.. omega_bit=..
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define N_STATE 6

/* seed-lab's parameters (src/config/preset.c) */
static const double J_TOP = 0.518, J_BIT = 0.0318, K = 0.073, C = 0.0001;
static const double C_TOP = 0.18, T_C_TOP = 0.7, C_BIT = 0.03, T_C_BIT = 0.4;
static const double AMPLITUDE_NM = 1.2, SINE_PI = 3.1416, PERIOD_S = 2.0, H = 0.01;

static double sgn(double v)
{
    return (v > 0.0 ? 1.0 : 0.0) + (v < 0.0 ? -1.0 : 0.0);
}

static double drive_nm(double t)
{
    return AMPLITUDE_NM * sin(2.0 * SINE_PI * t / PERIOD_S);
}

/* seed_rhs with the motor torque tm given */
static void rhs(double tm, const double *x, double *dx)
{
    const double ts = K * (x[0] - x[1]) + C * (x[2] - x[3]);
    const double fr = C_TOP * x[2] + T_C_TOP * sgn(x[2]);
    const double fb = C_BIT * x[3] + T_C_BIT * sgn(x[3]);
    dx[0] = x[2];
    dx[1] = x[3];
    dx[2] = (tm - ts - fr) / J_TOP;
    dx[3] = (ts - fb) / J_BIT;
    dx[4] = tm * x[2];
    dx[5] = C * (x[2] - x[3]) * (x[2] - x[3]) + fr * x[2] + fb * x[3];
}

static void run(long steps, double *x)
{
    double t = 0.0, tm_t = drive_nm(0.0);
    for (long n = 0; n < steps; n++) {
        double k[4][N_STATE], xt[N_STATE];
        const double h2 = H / 2.0;
        const double tm_half = drive_nm(t + h2), tm_end = drive_nm(t + H);
        rhs(tm_t, x, k[0]);
        for (int i = 0; i < N_STATE; i++) {
            xt[i] = x[i] + h2 * k[0][i];
        }
        rhs(tm_half, xt, k[1]);
        for (int i = 0; i < N_STATE; i++) {
            xt[i] = x[i] + h2 * k[1][i];
        }
        rhs(tm_half, xt, k[2]);
        for (int i = 0; i < N_STATE; i++) {
            xt[i] = x[i] + H * k[2][i];
        }
        rhs(tm_end, xt, k[3]);
        for (int i = 0; i < N_STATE; i++) {
            x[i] += H / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
        t += H;
        tm_t = tm_end; /* the next step's first time is this one's last, bit for bit */
    }
}

int main(int argc, char **argv)
{
    char *end;
    errno = 0;
    const double tend = argc == 2 ? strtod(argv[1], &end) : -1.0;
    if (argc != 2 || errno != 0 || *end != '\0' || !(tend >= 0.0) || tend > 1e9) {
        fprintf(stderr, "usage: seed_floor TEND (simulated seconds, 0..1e9)\n");
        return 2;
    }
    const long steps = lround(tend / H) + 1; /* as the batch: the state after t = 0 .. TEND */
    double x[N_STATE] = {0};
    const clock_t c0 = clock();
    run(steps, x);
    const double cpu_s = (double)(clock() - c0) / CLOCKS_PER_SEC;
    printf("seed_floor steps=%ld cpu_s=%.3f phi_top=%.17g phi_bit=%.17g omega_top=%.17g omega_bit=%.17g\n", steps,
           cpu_s, x[0], x[1], x[2], x[3]);
    return 0;
}
