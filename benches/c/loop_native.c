/* The closed-loop call sequence of tools/cosim.py's Gauss-Seidel master, in C, on FMU instances
 * a Python host (fmpy) already created: benches/fmpy_split.py compiles this file into a shared
 * library, loads it with ctypes and calls fmpy_split_loop once for all the steps it times, with
 * the instances' fmi2Component handles and the FMU's own function pointers (the ones fmpy's
 * wrappers end in). What it costs is the time spent inside the FMUs for those steps, plus a
 * few C instructions per call and one ctypes call per run.
 *
 *   gcc -O2 -shared -fPIC -I <fmpy>/c-code benches/c/loop_native.c -o loop_native.so
 *
 * Per step k (t = k h), the 11 calls of cosim.run_closed_loop, in its order:
 *   road.getReal(road_height); plant.setReal(road_height); plant.getReal(9 outputs);
 *   ctrl.getReal(voltage); ctrl.setReal(reference); ctrl.setReal(measured_displacement);
 *   ctrl.doStep; ctrl.getReal(voltage); plant.setReal(voltage); plant.doStep; road.doStep.
 * Returns 0, or 1 + the index of the first step whose call did not return fmi2OK.
 */
#include "loop_native.h"

long fmpy_split_loop(const Fmu *road, const Fmu *ctrl, const Fmu *plant, const Refs *r, long k0, long steps,
                     double h, double setpoint, double *outputs) {
    for (long k = k0; k < k0 + steps; k++) {
        double t = (double)k * h, xr, previous, command;
        int s = road->get_real(road->c, &r->road_height, 1, &xr);
        s |= plant->set_real(plant->c, &r->plant_road, 1, &xr);
        s |= plant->get_real(plant->c, r->plant_outputs, 9, outputs);
        s |= ctrl->get_real(ctrl->c, &r->ctrl_voltage, 1, &previous);
        s |= ctrl->set_real(ctrl->c, &r->ctrl_reference, 1, &setpoint);
        s |= ctrl->set_real(ctrl->c, &r->ctrl_measured, 1, &outputs[0]);
        s |= ctrl->do_step(ctrl->c, t, h, fmi2True);
        s |= ctrl->get_real(ctrl->c, &r->ctrl_voltage, 1, &command);
        s |= plant->set_real(plant->c, &r->plant_voltage, 1, &command);
        s |= plant->do_step(plant->c, t, h, fmi2True);
        s |= road->do_step(road->c, t, h, fmi2True);
        (void)previous;
        if (s != fmi2OK) return 1 + (k - k0);
    }
    return 0;
}
