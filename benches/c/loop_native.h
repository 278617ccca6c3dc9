/* The closed-loop call sequence of tools/cosim.py's master (benches/c/loop_native.c), used by
 * benches/fmpy_split.py (through ctypes) and benches/c/scaling.c. */
#ifndef LOOP_NATIVE_H
#define LOOP_NATIVE_H

#include "fmi2Functions.h"

typedef struct {
    fmi2Component c;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2DoStepTYPE *do_step;
} Fmu;

typedef struct {
    fmi2ValueReference road_height;      /* RoadProfile's output */
    fmi2ValueReference plant_road;       /* the plant's road_height input */
    fmi2ValueReference plant_voltage;    /* the plant's voltage input */
    fmi2ValueReference plant_outputs[9]; /* cosim.PLANT_OUTPUTS, body_displacement first */
    fmi2ValueReference ctrl_reference, ctrl_measured, ctrl_voltage;
} Refs;

long fmpy_split_loop(const Fmu *road, const Fmu *ctrl, const Fmu *plant, const Refs *r, long k0, long steps,
                     double h, double setpoint, double *outputs);

#endif
