/* Start-up of one FMU through its C ABI, for benches/size_startup.sh:
 *
 *   startup <unzipped FMU dir> <model identifier> <guid> time <repeats>
 *   startup <unzipped FMU dir> <model identifier> <guid> heap <instances>
 *   gcc -std=c99 -O2 -I <fmpy>/c-code benches/c/startup.c -o startup -ldl
 *
 * `time`: per repeat, a fresh instance from fmi2Instantiate until the first fmi2DoStep (1 ms)
 * returns: instantiate, fmi2SetupExperiment, enter + exit initialisation mode, the first step
 * (for the plant the one-time matrix exponential of the step size), then fmi2FreeInstance
 * (untimed). Prints the first repeat (the first instance in the process) on its own, then the
 * median, min and max over the others, in ns, each also split into instantiate / setup + init /
 * first doStep:
 *   first total <ns> instantiate <ns> init <ns> first_step <ns>
 *   rest total <median> <min> <max> instantiate <median> init <median> first_step <median>
 * `heap`: creates <instances> instances, each up to its first doStep, and exits without freeing
 * them, so that valgrind's heap summary ("in use at exit", "total heap usage") differenced
 * between two instance counts gives the bytes one instance holds and allocates.
 */
#define _GNU_SOURCE /* clock_gettime */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#include "../../tests/c/host_logger.h" /* the C hosts' shared logger */

static fmi2InstantiateTYPE *instantiate;
static fmi2SetupExperimentTYPE *setup;
static fmi2EnterInitializationModeTYPE *enter;
static fmi2ExitInitializationModeTYPE *exit_init;
static fmi2DoStepTYPE *do_step;
static fmi2FreeInstanceTYPE *free_instance;

static void *symbol(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) { fprintf(stderr, "missing symbol %s\n", name); exit(2); }
    return p;
}

static long long now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (long long)t.tv_sec * 1000000000LL + t.tv_nsec;
}

/* One instance up to its first doStep; phase times in ns into t[0..2]. */
static fmi2Component start(const char *guid, const char *uri, long long t[3]) {
    long long t0 = now();
    fmi2Component c = instantiate("startup", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
    long long t1 = now();
    if (!c || setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) || enter(c) || exit_init(c)) {
        fprintf(stderr, "initialisation failed\n");
        exit(1);
    }
    long long t2 = now();
    if (do_step(c, 0.0, 1e-3, fmi2True)) { fprintf(stderr, "first doStep failed\n"); exit(1); }
    long long t3 = now();
    t[0] = t1 - t0, t[1] = t2 - t1, t[2] = t3 - t2;
    return c;
}

static int compare(const void *a, const void *b) {
    long long x = *(const long long *)a, y = *(const long long *)b;
    return (x > y) - (x < y);
}

static long long median(long long *v, int n) {
    qsort(v, n, sizeof *v, compare);
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

int main(int argc, char **argv) {
    if (argc != 6 || (strcmp(argv[4], "time") && strcmp(argv[4], "heap"))) {
        fprintf(stderr, "usage: %s dir id guid time|heap n\n", argv[0]);
        return 2;
    }
    char path[4096], uri[4200];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    instantiate = symbol(lib, "fmi2Instantiate");
    setup = symbol(lib, "fmi2SetupExperiment");
    enter = symbol(lib, "fmi2EnterInitializationMode");
    exit_init = symbol(lib, "fmi2ExitInitializationMode");
    do_step = symbol(lib, "fmi2DoStep");
    free_instance = symbol(lib, "fmi2FreeInstance");
    int n = atoi(argv[5]);
    if (n < 1) return 2;
    if (strcmp(argv[4], "heap") == 0) {
        long long t[3];
        for (int i = 0; i < n; i++) start(argv[3], uri, t); /* kept: valgrind counts them at exit */
        printf("instances %d\n", n);
        return 0;
    }
    if (n < 2) { fprintf(stderr, "time needs at least 2 repeats\n"); return 2; }
    long long *total = malloc(sizeof(long long) * n), *phase[3];
    for (int p = 0; p < 3; p++) phase[p] = malloc(sizeof(long long) * n);
    for (int i = 0; i < n; i++) {
        long long t[3];
        fmi2Component c = start(argv[3], uri, t);
        free_instance(c);
        total[i] = t[0] + t[1] + t[2];
        for (int p = 0; p < 3; p++) phase[p][i] = t[p];
    }
    printf("first total %lld instantiate %lld init %lld first_step %lld\n", total[0], phase[0][0], phase[1][0],
           phase[2][0]);
    long long med = median(total + 1, n - 1);
    printf("rest total %lld %lld %lld instantiate %lld init %lld first_step %lld\n", med, total[1], total[n - 1],
           median(phase[0] + 1, n - 1), median(phase[1] + 1, n - 1), median(phase[2] + 1, n - 1));
    return 0;
}
