/* A plain C FMI 2.0 host: loads RoadProfile, a controller (AdrcController or PidController) and
 * VcmQuarterCar from their unzipped FMUs, runs the closed loop Gauss-Seidel (road, plant outputs
 * to the controller, controller step, plant step, road step) for 1 s at 1 ms, saves the three
 * FMU states half way, serializes and deserializes them, finishes, restores them and runs the
 * second half again, and checks both halves agree bit for bit. Prints the peak body displacement.
 * Run under valgrind memcheck by tests/python/test_c_host.py; exits non-zero on any failure.
 *
 * Portable: on Linux it loads binaries/linux64/<id>.so with dlopen; built for Windows
 * (mingw-w64, _WIN32) it loads binaries/win64/<id>.dll with LoadLibrary, and
 * tests/python/test_platforms.py runs it under Wine and compares the traces of both.
 *
 *   closed_loop <unzipped RoadProfile> <unzipped controller> <unzipped VcmQuarterCar> <controller id> <guid road> <guid ctrl> <guid plant> [<road profile> <setpoint> [trace]]
 *
 * The road profile (RoadProfile's `profile`, default 1 = bump) and the controller's setpoint
 * [m] (default 0) choose the scenario. With `trace`, every sample k is printed as one line
 * "k xr u x x' x'' xw xw' xw-x xr-xw ia F" (road height, command, the plant's nine outputs after
 * the step), each value as the 16 hex digits of its IEEE 754 bits, so traces compare bit for bit.
 */
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <math.h>
#include <stdint.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "host_logger.h"

typedef struct {
    void *lib;
    fmi2Component c;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *state_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
} Fmu;

static int failures = 0;

#define CHECK(call)                                                             \
    do {                                                                        \
        fmi2Status s_ = (call);                                                 \
        if (s_ != fmi2OK) {                                                     \
            fprintf(stderr, "%s:%d: %s returned %d\n", __FILE__, __LINE__, #call, s_); \
            exit(2);                                                            \
        }                                                                       \
    } while (0)

#ifdef _WIN32
#define PLATFORM "win64"
#define EXTENSION "dll"
static void *open_library(const char *path) { return (void *)LoadLibraryA(path); }
static void *library_symbol(void *lib, const char *name) { return (void *)GetProcAddress((HMODULE)lib, name); }
static void close_library(void *lib) { FreeLibrary((HMODULE)lib); }
static const char *library_error(void) {
    static char message[64];
    snprintf(message, sizeof message, "LoadLibrary error %lu", (unsigned long)GetLastError());
    return message;
}
#else
#define PLATFORM "linux64"
#define EXTENSION "so"
static void *open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *library_symbol(void *lib, const char *name) { return dlsym(lib, name); }
static void close_library(void *lib) { dlclose(lib); }
static const char *library_error(void) { return dlerror(); }
#endif

static void *symbol(void *lib, const char *name) {
    void *p = library_symbol(lib, name);
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

static void load(Fmu *f, const char *dir, const char *id, const char *guid, const char *instance) {
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s." EXTENSION, dir, id);
    f->lib = open_library(path);
    if (!f->lib) {
        fprintf(stderr, "loading %s: %s\n", path, library_error());
        exit(2);
    }
    f->instantiate = symbol(f->lib, "fmi2Instantiate");
    f->free_instance = symbol(f->lib, "fmi2FreeInstance");
    f->setup = symbol(f->lib, "fmi2SetupExperiment");
    f->enter = symbol(f->lib, "fmi2EnterInitializationMode");
    f->exit_init = symbol(f->lib, "fmi2ExitInitializationMode");
    f->terminate = symbol(f->lib, "fmi2Terminate");
    f->get_real = symbol(f->lib, "fmi2GetReal");
    f->set_real = symbol(f->lib, "fmi2SetReal");
    f->set_integer = symbol(f->lib, "fmi2SetInteger");
    f->do_step = symbol(f->lib, "fmi2DoStep");
    f->get_state = symbol(f->lib, "fmi2GetFMUstate");
    f->set_state = symbol(f->lib, "fmi2SetFMUstate");
    f->free_state = symbol(f->lib, "fmi2FreeFMUstate");
    f->state_size = symbol(f->lib, "fmi2SerializedFMUstateSize");
    f->serialize = symbol(f->lib, "fmi2SerializeFMUstate");
    f->deserialize = symbol(f->lib, "fmi2DeSerializeFMUstate");
    char uri[4200];
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    f->c = f->instantiate(instance, fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
    if (!f->c) {
        fprintf(stderr, "fmi2Instantiate %s failed\n", id);
        exit(2);
    }
    CHECK(f->setup(f->c, fmi2False, 0.0, 0.0, fmi2True, 1.0));
    CHECK(f->enter(f->c));
}

/* Saves the state of f as bytes and returns a fresh state deserialized from them. */
static fmi2FMUstate round_trip(Fmu *f, fmi2FMUstate state) {
    size_t size = 0;
    CHECK(f->state_size(f->c, state, &size));
    fmi2Byte *bytes = malloc(size);
    CHECK(f->serialize(f->c, state, bytes, size));
    fmi2FMUstate copy = NULL;
    CHECK(f->deserialize(f->c, bytes, size, &copy));
    free(bytes);
    return copy;
}

/* Value references, from the model descriptions (checked by the caller's test). */
enum { ROAD_HEIGHT = 0, ROAD_PROFILE = 1 };
enum { PLANT_VOLTAGE = 0, PLANT_ROAD = 1, PLANT_BODY = 2, PLANT_OUTPUTS = 9 };
enum { CTRL_REFERENCE = 0, CTRL_MEASURED = 1, CTRL_VOLTAGE = 2 };

enum { STEPS = 1000, HALF = 500, COLUMNS = 2 + PLANT_OUTPUTS };
/* Per sample: road height, command, the plant's outputs (value references 2..10) after the step. */
static double trace[STEPS][COLUMNS];

static void print_bits(double value) {
    uint64_t bits;
    memcpy(&bits, &value, sizeof bits);
    /* Two 32-bit halves: portable printf formats, also with the Windows C runtime. */
    printf(" %08lx%08lx", (unsigned long)(bits >> 32), (unsigned long)(bits & 0xffffffffu));
}

static void run(Fmu *road, Fmu *ctrl, Fmu *plant, double setpoint, int from, int to, double *body) {
    const double h = 1e-3;
    for (int k = from; k < to; k++) {
        double t = k * h, xr, x, u;
        fmi2ValueReference vr;
        vr = ROAD_HEIGHT;
        CHECK(road->get_real(road->c, &vr, 1, &xr));
        vr = PLANT_ROAD;
        CHECK(plant->set_real(plant->c, &vr, 1, &xr));
        vr = PLANT_BODY;
        CHECK(plant->get_real(plant->c, &vr, 1, &x));
        vr = CTRL_REFERENCE;
        CHECK(ctrl->set_real(ctrl->c, &vr, 1, &setpoint));
        vr = CTRL_MEASURED;
        CHECK(ctrl->set_real(ctrl->c, &vr, 1, &x));
        CHECK(ctrl->do_step(ctrl->c, t, h, fmi2True));
        vr = CTRL_VOLTAGE;
        CHECK(ctrl->get_real(ctrl->c, &vr, 1, &u));
        vr = PLANT_VOLTAGE;
        CHECK(plant->set_real(plant->c, &vr, 1, &u));
        CHECK(plant->do_step(plant->c, t, h, fmi2True));
        CHECK(road->do_step(road->c, t, h, fmi2True));
        vr = PLANT_BODY;
        CHECK(plant->get_real(plant->c, &vr, 1, &body[k]));
        fmi2ValueReference outputs[PLANT_OUTPUTS];
        for (int i = 0; i < PLANT_OUTPUTS; i++) outputs[i] = PLANT_BODY + i;
        trace[k][0] = xr;
        trace[k][1] = u;
        CHECK(plant->get_real(plant->c, outputs, PLANT_OUTPUTS, &trace[k][2]));
    }
}

int main(int argc, char **argv) {
    if (argc != 8 && argc != 10 && !(argc == 11 && strcmp(argv[10], "trace") == 0)) {
        fprintf(stderr,
                "usage: %s road_dir ctrl_dir plant_dir ctrl_id guid_road guid_ctrl guid_plant [profile setpoint [trace]]\n",
                argv[0]);
        return 2;
    }
    const fmi2Integer profile = argc > 8 ? atoi(argv[8]) : 1;
    const double setpoint = argc > 9 ? strtod(argv[9], NULL) : 0.0;
    const int print_trace = argc > 10;
    Fmu road, ctrl, plant;
    load(&road, argv[1], "RoadProfile", argv[5], "road");
    load(&ctrl, argv[2], argv[4], argv[6], "controller");
    load(&plant, argv[3], "VcmQuarterCar", argv[7], "plant");
    const fmi2ValueReference profile_vr = ROAD_PROFILE;
    CHECK(road.set_integer(road.c, &profile_vr, 1, &profile));
    CHECK(road.exit_init(road.c));
    CHECK(ctrl.exit_init(ctrl.c));
    CHECK(plant.exit_init(plant.c));

    static double first[STEPS], second[STEPS];
    run(&road, &ctrl, &plant, setpoint, 0, HALF, first);
    Fmu *all[3] = {&road, &ctrl, &plant};
    fmi2FMUstate saved[3], copies[3];
    for (int i = 0; i < 3; i++) {
        saved[i] = NULL;
        CHECK(all[i]->get_state(all[i]->c, &saved[i]));
        copies[i] = round_trip(all[i], saved[i]);
    }
    run(&road, &ctrl, &plant, setpoint, HALF, STEPS, first);
    for (int i = 0; i < 3; i++) {
        CHECK(all[i]->set_state(all[i]->c, copies[i]));
        CHECK(all[i]->free_state(all[i]->c, &copies[i]));
        /* saved[i] is left for fmi2FreeInstance to free. */
    }
    memcpy(second, first, sizeof(double) * HALF);
    run(&road, &ctrl, &plant, setpoint, HALF, STEPS, second);

    double peak = 0.0;
    for (int k = 0; k < STEPS; k++) {
        if (memcmp(&first[k], &second[k], sizeof(double)) != 0) {
            fprintf(stderr, "step %d: %.17g after restore, %.17g before\n", k, second[k], first[k]);
            failures++;
        }
        if (fabs(first[k]) > peak) peak = fabs(first[k]);
    }
    for (int i = 0; i < 3; i++) {
        CHECK(all[i]->terminate(all[i]->c));
        all[i]->free_instance(all[i]->c);
        close_library(all[i]->lib);
    }
    if (print_trace) {
        /* The second half is the restored run's, equal to the first run's (checked above). */
        for (int k = 0; k < STEPS; k++) {
            printf("%d", k);
            for (int i = 0; i < COLUMNS; i++) print_bits(trace[k][i]);
            putchar('\n');
        }
    }
    printf("peak_body_displacement %.17g\n", peak);
    return failures ? 1 : 0;
}
