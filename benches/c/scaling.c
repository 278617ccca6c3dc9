/* The FMU closed loop for a given simulated duration, through the C ABI, for benches/scaling.py:
 *
 *   scaling <unzipped RoadProfile> <unzipped AdrcController> <unzipped VcmQuarterCar> <guid road> <guid ctrl>
 *           <guid plant> <bump|cam> <seconds> <runs>
 *   gcc -O2 -I <fmpy>/c-code benches/c/scaling.c benches/c/loop_native.c -o scaling -ldl
 *
 * Each run instantiates and initialises the three FMUs (the scenarios of tools/cosim.py:
 * `bump`, RoadProfile's profile 1, setpoint 0; `cam`, profile 2, the controller saturated at
 * 24 V; the controller's default 1 ms sample time), runs round(seconds / 1 ms) steps of
 * tools/cosim.py's Gauss-Seidel sequence (fmpy_split_loop, the 11 calls per step that
 * benches/fmpy_split.py times from Python), and frees them. One untimed run first (page faults,
 * the plant's one-time matrix exponential in a fresh process). Per timed run it prints
 *
 *   run <i> ns <loop time> heap_init <bytes> heap_end <bytes> x <body displacement at the end>
 *
 * with the loop's wall time (CLOCK_MONOTONIC, instantiation excluded) and the bytes the process
 * has allocated from malloc (glibc mallinfo2: in use in the arena + mmapped blocks) after
 * initialisation and after the last step, before the instances are freed: the loop's heap
 * growth is heap_end - heap_init.
 *
 * With SCALING_FLUSH_SUBNORMALS=1 in the environment (x86-64 only) the host sets the SSE
 * control bits flush-to-zero and denormals-are-zero before the loop; the FMUs run in its
 * thread, so their arithmetic flushes subnormal results and inputs to zero. This is a
 * measurement of what subnormals cost (benches/scaling.py's fmu-ftz engine), not a setting for
 * simulations: it changes results below 2.2e-308.
 */
#define _GNU_SOURCE /* clock_gettime, mallinfo2 */
#include <dlfcn.h>
#include <malloc.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#if defined(__x86_64__)
#include <xmmintrin.h>
#endif

#include "loop_native.h"

#include "../../tests/c/host_logger.h" /* the C hosts' shared logger */

typedef struct {
    void *lib;
    const char *dir, *guid;
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2SetIntegerTYPE *set_integer;
    fmi2SetBooleanTYPE *set_boolean;
    fmi2SetRealTYPE *set_real;
    fmi2FreeInstanceTYPE *free_instance;
    Fmu f;
} Library;

static void *symbol(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) { fprintf(stderr, "missing symbol %s\n", name); exit(2); }
    return p;
}

static void load(Library *l, const char *dir, const char *id, const char *guid) {
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    l->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!l->lib) { fprintf(stderr, "%s\n", dlerror()); exit(2); }
    l->dir = dir;
    l->guid = guid;
    l->instantiate = symbol(l->lib, "fmi2Instantiate");
    l->setup = symbol(l->lib, "fmi2SetupExperiment");
    l->enter = symbol(l->lib, "fmi2EnterInitializationMode");
    l->exit_init = symbol(l->lib, "fmi2ExitInitializationMode");
    l->set_integer = symbol(l->lib, "fmi2SetInteger");
    l->set_boolean = symbol(l->lib, "fmi2SetBoolean");
    l->set_real = symbol(l->lib, "fmi2SetReal");
    l->free_instance = symbol(l->lib, "fmi2FreeInstance");
    l->f.get_real = symbol(l->lib, "fmi2GetReal");
    l->f.set_real = symbol(l->lib, "fmi2SetReal");
    l->f.do_step = symbol(l->lib, "fmi2DoStep");
}

/* profile >= 0: RoadProfile's `profile`; limit > 0: the controller's voltage limit. */
static void start(Library *l, const char *instance, int profile, double limit) {
    char uri[4200];
    snprintf(uri, sizeof uri, "file://%s/resources", l->dir);
    l->f.c = l->instantiate(instance, fmi2CoSimulation, l->guid, uri, &callbacks, fmi2False, fmi2False);
    if (!l->f.c || l->setup(l->f.c, fmi2False, 0.0, 0.0, fmi2False, 0.0) || l->enter(l->f.c)) {
        fprintf(stderr, "initialising %s failed\n", instance);
        exit(2);
    }
    /* RoadProfile's `profile` is value reference 1 (the model description). */
    fmi2ValueReference vr = 1;
    if (profile >= 0 && l->set_integer(l->f.c, &vr, 1, &profile)) exit(2);
    /* The controllers' limit_voltage (Boolean) is 21, voltage_limit (Real) 22. */
    fmi2ValueReference vr_on = 21, vr_limit = 22;
    fmi2Boolean on = fmi2True;
    if (limit > 0 && (l->set_boolean(l->f.c, &vr_on, 1, &on) || l->set_real(l->f.c, &vr_limit, 1, &limit))) exit(2);
    if (l->exit_init(l->f.c)) exit(2);
}

static size_t heap_bytes(void) {
    struct mallinfo2 m = mallinfo2();
    return m.uordblks + m.hblkhd;
}

int main(int argc, char **argv) {
    if (argc != 10 || (strcmp(argv[7], "bump") && strcmp(argv[7], "cam"))) {
        fprintf(stderr, "usage: %s road_dir ctrl_dir plant_dir road_guid ctrl_guid plant_guid bump|cam seconds runs\n",
                argv[0]);
        return 2;
    }
    Library road, ctrl, plant;
    load(&road, argv[1], "RoadProfile", argv[4]);
    load(&ctrl, argv[2], "AdrcController", argv[5]);
    load(&plant, argv[3], "VcmQuarterCar", argv[6]);
    const double h = 1e-3;
    int cam = strcmp(argv[7], "cam") == 0;
    long steps = lround(atof(argv[8]) / h);
    int runs = atoi(argv[9]);
    /* Value references (the model descriptions; tests/c/closed_loop.c uses the same): road
     * height 0; the plant's voltage 0, road height 1, outputs 2..10; the controller's
     * reference 0, measured displacement 1, voltage 2. */
    Refs refs = {0, 1, 0, {2, 3, 4, 5, 6, 7, 8, 9, 10}, 0, 1, 2};
    double outputs[9];
    const char *flush = getenv("SCALING_FLUSH_SUBNORMALS");
    if (flush && strcmp(flush, "1") == 0) {
#if defined(__x86_64__)
        _mm_setcsr(_mm_getcsr() | 0x8040); /* FTZ (bit 15) | DAZ (bit 6) */
#else
        fprintf(stderr, "SCALING_FLUSH_SUBNORMALS is for x86-64 only\n");
        return 2;
#endif
    }
    for (int run = -1; run < runs; run++) {
        start(&road, "road", cam ? 2 : 1, 0.0);
        start(&ctrl, "controller", -1, cam ? 24.0 : 0.0);
        start(&plant, "plant", -1, 0.0);
        size_t heap_init = heap_bytes();
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        long failed = fmpy_split_loop(&road.f, &ctrl.f, &plant.f, &refs, 0, steps, h, 0.0, outputs);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        size_t heap_end = heap_bytes();
        if (failed) { fprintf(stderr, "step %ld failed\n", failed - 1); return 1; }
        if (run >= 0)
            printf("run %d ns %lld heap_init %zu heap_end %zu x %.17g\n", run,
                   (long long)(t1.tv_sec - t0.tv_sec) * 1000000000LL + (t1.tv_nsec - t0.tv_nsec), heap_init, heap_end,
                   outputs[0]);
        road.free_instance(road.f.c);
        ctrl.free_instance(ctrl.f.c);
        plant.free_instance(plant.f.c);
    }
    return 0;
}
