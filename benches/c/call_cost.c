/* Instructions per FMI call sequence, through a packaged FMU's C ABI, for callgrind.
 *
 *   call_cost <unzipped FMU dir> <model identifier> <guid> <scenario> <iterations>
 *   call_cost floor <iterations>
 *
 * "floor": the same loop on a hand-written exact plant step in plain C (floor_set_voltage,
 *   floor_do_step: a 5x5 matrix-vector product plus two input columns, floor_get_displacement),
 *   each not inlined, so callgrind counts them as it counts the FMU's three functions: what a
 *   set+doStep+get costs with no FMI layer and no checks at all.
 *
 * scenario "plant": fmi2SetReal(voltage) + fmi2DoStep(1 ms) + fmi2GetReal(body_displacement)
 *   per iteration; "controller": fmi2SetReal(measured_displacement) + fmi2DoStep(1 ms) +
 *   fmi2GetReal(voltage), one sample each; "plant2": the plant with two values each way,
 *   fmi2SetReal(voltage, road_height) + fmi2DoStep(1 ms) + fmi2GetReal(body_displacement,
 *   body_acceleration), as a master that sets all the plant's inputs in one call does; "road"
 *   and "bump": RoadProfile with its ISO 8608 road (profile 3, the studies' class C at 20 m/s)
 *   or the half-sine bump (profile 1), fmi2DoStep(1 ms) + fmi2GetReal(road_height) (it has no
 *   inputs). Run twice under `valgrind --tool=callgrind` with
 *   different iteration counts; the difference of the totals divided by the difference of the
 *   counts is the cost of one iteration, without start-up (benches/call_cost.sh does this).
 *
 * The inputs are computed before the loop, and the loop's wall time (CLOCK_MONOTONIC) is
 * printed to stderr as `ns_per_iteration <x>`: benches/call_time.sh runs this host without
 * valgrind for the time of a set+doStep+get against the floor's.
 */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#include "../../tests/c/host_logger.h" /* the C hosts' shared logger */

/* The floor: the exact step's arithmetic and nothing else. */
static double floor_ad[5][5], floor_bd[5][2], floor_x[5], floor_u[2];

__attribute__((noinline)) void floor_set_voltage(double v) { floor_u[0] = v; }

/* Written out, as a hand-tuned exact step would be: each row's 5 + 2 products, no loop. */
#define FLOOR_ROW(i) \
    (floor_ad[i][0] * x0 + floor_ad[i][1] * x1 + floor_ad[i][2] * x2 + floor_ad[i][3] * x3 + \
     floor_ad[i][4] * x4 + (floor_bd[i][0] * floor_u[0] + floor_bd[i][1] * floor_u[1]))

__attribute__((noinline)) void floor_do_step(void) {
    double x0 = floor_x[0], x1 = floor_x[1], x2 = floor_x[2], x3 = floor_x[3], x4 = floor_x[4];
    double y0 = FLOOR_ROW(0), y1 = FLOOR_ROW(1), y2 = FLOOR_ROW(2), y3 = FLOOR_ROW(3), y4 = FLOOR_ROW(4);
    floor_x[0] = y0, floor_x[1] = y1, floor_x[2] = y2, floor_x[3] = y3, floor_x[4] = y4;
}

__attribute__((noinline)) double floor_get_displacement(void) { return floor_x[0]; }

/* The loop's inputs, computed beforehand so that the timed loop is the three calls alone. */
static double *inputs(long n, int plant) {
    double *u = malloc((size_t)(n > 0 ? n : 1) * sizeof *u);
    if (!u) exit(2);
    for (long k = 0; k < n; k++) u[k] = plant ? sin(0.01 * (double)k) : 0.02 * (1.0 - exp(-0.01 * (double)k));
    return u;
}

static double seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void report(double t0, double t1, long n, double sum) {
    fprintf(stderr, "ns_per_iteration %.4f\n", n > 0 ? 1e9 * (t1 - t0) / (double)n : 0.0);
    printf("%.17g\n", sum);
}

static int run_floor(long n) {
    for (int i = 0; i < 5; i++) {
        for (int j = 0; j < 5; j++) floor_ad[i][j] = (i == j ? 0.9 : 0.01) / (1.0 + i + j);
        floor_bd[i][0] = 1e-3 * (i + 1);
        floor_bd[i][1] = 1e-4 * (i + 1);
    }
    double *u = inputs(n, 1), sum = 0.0, t0 = seconds();
    for (long k = 0; k < n; k++) {
        floor_set_voltage(u[k]);
        floor_do_step();
        sum += floor_get_displacement();
    }
    report(t0, seconds(), n, sum);
    free(u);
    return 0;
}

#define SYM(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name); if (!name) { fprintf(stderr, "no %s\n", #name); return 2; }

int main(int argc, char **argv) {
    if (argc == 3 && strcmp(argv[1], "floor") == 0) return run_floor(atol(argv[2]));
    if (argc != 6) {
        fprintf(stderr, "usage: %s dir id guid plant|plant2|controller|road|bump iterations | %s floor iterations\n", argv[0], argv[0]);
        return 2;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    void *lib = dlopen(path, RTLD_NOW);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    SYM(fmi2Instantiate) SYM(fmi2SetupExperiment) SYM(fmi2EnterInitializationMode)
    SYM(fmi2ExitInitializationMode) SYM(fmi2SetReal) SYM(fmi2GetReal) SYM(fmi2DoStep)
    SYM(fmi2FreeInstance) SYM(fmi2SetInteger)
    int two = strcmp(argv[4], "plant2") == 0, plant = two || strcmp(argv[4], "plant") == 0;
    int road = strcmp(argv[4], "road") == 0 || strcmp(argv[4], "bump") == 0;
    long n = atol(argv[5]);
    fmi2Component c = fmi2Instantiate("bench", fmi2CoSimulation, argv[3], "", &callbacks, fmi2False, fmi2False);
    if (!c) return 2;
    if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) || fmi2EnterInitializationMode(c)) return 2;
    /* The plant: voltage is vr 0, body_displacement vr 2. The controllers: reference vr 0,
     * measured_displacement vr 1, voltage vr 2. */
    fmi2ValueReference in = plant ? 0 : 1, out = 2, ref = 0;
    /* plant2: voltage and road_height in (vr 0, 1), body_displacement and body_acceleration
     * out (vr 2, 4). */
    const fmi2ValueReference ins[2] = {0, 1}, outs[2] = {2, 4};
    double us[2], xs[2];
    double reference = 0.02;
    /* RoadProfile: road_height is vr 0, profile vr 1. */
    const fmi2ValueReference profile_vr = 1;
    const fmi2Integer profile = strcmp(argv[4], "road") == 0 ? 3 : 1;
    if (road && fmi2SetInteger(c, &profile_vr, 1, &profile)) return 2;
    if (!plant && !road && fmi2SetReal(c, &ref, 1, &reference)) return 2;
    if (fmi2ExitInitializationMode(c)) return 2;
    const double h = 1e-3;
    double *u = inputs(n, plant), x = 0.0, sum = 0.0, t0 = seconds();
    for (long k = 0; k < n; k++) {
        int failed;
        if (road) {
            fmi2ValueReference height = 0;
            failed = fmi2DoStep(c, (double)k * h, h, fmi2True) || fmi2GetReal(c, &height, 1, &x);
        } else if (two) {
            us[0] = u[k], us[1] = 1e-3 * u[k];
            failed = fmi2SetReal(c, ins, 2, us) || fmi2DoStep(c, (double)k * h, h, fmi2True) || fmi2GetReal(c, outs, 2, xs);
            x = xs[0] + 1e-6 * xs[1];
        } else {
            failed = fmi2SetReal(c, &in, 1, &u[k]) || fmi2DoStep(c, (double)k * h, h, fmi2True) || fmi2GetReal(c, &out, 1, &x);
        }
        if (failed) {
            fprintf(stderr, "failed at %ld\n", k);
            return 1;
        }
        sum += x;
    }
    double t1 = seconds();
    fmi2FreeInstance(c);
    report(t0, t1, n, sum);
    free(u);
    return 0;
}
