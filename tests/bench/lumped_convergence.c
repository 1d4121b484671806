/*
 * lumped_convergence.c - the table "lumped converges to wave" of docs/model.md:
 *   lumped_convergence [SECONDS]        (default 30 s of simulated time per run)
 * The experiment is lumped_wave.h's (Well B plant alone, no bit friction, 10 kN.m for 1 s);
 * tests/unit/test_plant_models.c asserts the same convergence. Prints a markdown table.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "tests/unit/helpers/lumped_wave.h"

int main(int argc, char **argv)
{
    char *end = NULL;
    const double dur = argc > 1 ? strtod(argv[1], &end) : 30.0;
    static const int cells[] = {896, 1800, 3600};
    static const int segs[] = {25, 50, 100, 200, 400, 800};
    lw_trace ref, t;
    if ((end && *end != '\0') || !(dur >= 5.0) || lw_run(PLANT_WAVE, 100, cells[0], dur, &ref) < 0) {
        fprintf(stderr, "usage: lumped_convergence [SECONDS >= 5]\n");
        return 2;
    }
    const double scale = lw_rms(&ref);
    printf("Reference: wave, %d cells (field-wave), %.0f s; RMS bit speed %.4f rad/s.\n\n", cells[0], dur, scale);
    printf("| model | f1 [Hz] | f1 vs wave | RMS(w_bit - w_bit,wave) [rad/s] | relative |\n");
    printf("|---|---|---|---|---|\n");
    for (size_t i = 0; i < sizeof cells / sizeof cells[0] + sizeof segs / sizeof segs[0]; i++) {
        const int is_wave = i < sizeof cells / sizeof cells[0];
        const int n = is_wave ? cells[i] : segs[i - sizeof cells / sizeof cells[0]];
        if (lw_run(is_wave ? PLANT_WAVE : PLANT_LUMPED, n, n, dur, &t) < 0) {
            fprintf(stderr, "run failed (%s %d)\n", is_wave ? "wave" : "lumped", n);
            return 1;
        }
        const double e = lw_rms_diff(&t, &ref);
        printf("| %s %d | %.6f | %+.1e | %.2e | %.2e |\n", is_wave ? "wave, cells" : "lumped N =", n, t.f1_hz,
               t.f1_hz / ref.f1_hz - 1.0, e, e / scale);
        lw_free(&t);
    }
    lw_free(&ref);
    return 0;
}
