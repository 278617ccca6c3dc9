//! The `VcmQuarterCar` FMU: [`vcm_adrc::plant::Plant`], advanced exactly over any
//! communication step with its inputs held (zero-order hold). With the bench's limits on (any of
//! `current_limit`, `thrust_limit`, `motor_stroke` > 0) it is [`vcm_adrc::limits::LimitedPlant`]:
//! each switch (a stop reached or left, the driver's current limit, a slide stuck or broken
//! away, the bridge's current held at zero or flowing again) is located inside the step in
//! Co-Simulation, and is a state event of its eight event indicators in Model Exchange.
#![forbid(unsafe_code)]

use fmi_export::{Causality::*, DefaultExperiment, Model, ModelError, StateFields, Var};
use vcm_adrc::limits::{Bridge, Contact, Drive, Friction, LimitedPlant, Limits, Mode};
use vcm_adrc::plant::{
    BackEmfSign, Mat5, Mat5x2, ParamError, Plant, PlantInputs, PlantParams, PlantState, STATE_NAMES, rate_of,
    system_matrices,
};
use vcm_adrc::sensor::{Sensor, SensorParams};

/// The FMU's variables and the plant.
#[derive(Debug)]
pub struct VcmQuarterCar {
    inputs: PlantInputs,
    params: PlantParams,
    paper_back_emf_sign: bool,
    /// `A` and `B` of the current parameters, computed again whenever one is set (parameters
    /// are set only before initialisation), so that a rate read costs one row product, before
    /// initialisation as after; the plant's own are the same numbers.
    a: Mat5,
    b: Mat5x2,
    plant: Option<Plant>,
    /// The bench's displacement measurement (`measured_displacement`); ideal by default.
    sensor_params: SensorParams,
    /// `daq_bits` as the importer set it, so that it reads back (a negative one included, which
    /// initialisation refuses); `sensor_params.daq_bits` holds it as the sensor's `u32`.
    daq_bits: i32,
    /// Once initialised: the validated measurement, the start time and the time now (the
    /// noise is a function of the time).
    sensor: Option<Sensor>,
    start_time: f64,
    time: f64,
    /// The bench's limits; all off by default.
    limits: Limits,
    /// Once initialised with a limit on: the plant that advances (and `plant` holds its state,
    /// which every output reads).
    limited: Option<LimitedPlant>,
}

impl VcmQuarterCar {
    /// The state (at rest before initialisation).
    fn state(&self) -> PlantState {
        self.plant.as_ref().map_or_else(PlantState::default, |plant| *plant.state())
    }

    /// The parameters as the plant is built with them: `params` with the back-EMF sign chosen.
    fn model_params(&self) -> PlantParams {
        let back_emf_sign = if self.paper_back_emf_sign { BackEmfSign::Paper } else { BackEmfSign::EnergyConsistent };
        PlantParams { back_emf_sign, ..self.params }
    }

    /// Sets a parameter (the setters of the variable table) and computes `A` and `B` again.
    fn set_parameter(&mut self, set: impl FnOnce(&mut Self)) {
        set(self);
        (self.a, self.b) = system_matrices(&self.model_params());
    }

    /// `A` and `B` of the plant (of the current parameters before initialisation).
    fn matrices(&self) -> ([[f64; 5]; 5], [[f64; 2]; 5]) {
        let (a, b) = (&self.a, &self.b);
        (std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)])), std::array::from_fn(|i| [b[(i, 0)], b[(i, 1)]]))
    }

    /// Component `i` of [`Self::rate`] (1 x'', 3 xw'', 4 ia'), computed on demand when it is
    /// read: one row of `A s + B u`, not the whole product (bit-identical to its row). Inlined
    /// into the one-value get, which then calls nothing and saves no registers.
    #[inline(always)]
    fn rate_of(&self, i: usize) -> f64 {
        if let Some(limited) = &self.limited {
            return limited.rate(&self.inputs).to_array()[i];
        }
        let at_rest = PlantState::default();
        let state = self.plant.as_ref().map_or(&at_rest, Plant::state);
        rate_of(&self.a, &self.b, state, &self.inputs, i)
    }

    // The rates' getters, as functions rather than closures: LLVM inlines a closure's shim into
    // the one-value get only when it is small, and an inlined function always.
    #[inline(always)]
    fn body_acceleration(&self) -> f64 {
        self.rate_of(1)
    }

    #[inline(always)]
    fn wheel_acceleration(&self) -> f64 {
        self.rate_of(3)
    }

    #[inline(always)]
    fn coil_current_rate(&self) -> f64 {
        self.rate_of(4)
    }

    /// The body displacement as the sensor reads it (before initialisation: the displacement).
    fn measured_displacement(&self) -> f64 {
        let x = self.state().body_displacement;
        self.sensor.map_or(x, |sensor| sensor.read(x, self.time, self.start_time))
    }

    /// `s' = A s + B u`, the one source of the accelerations, the coil's rate and the Model
    /// Exchange derivatives.
    fn rate(&self) -> PlantState {
        match (&self.limited, &self.plant) {
            (Some(limited), _) => limited.rate(&self.inputs),
            (None, Some(plant)) => plant.rate(&self.inputs),
            (None, None) => PlantState::from_array(std::array::from_fn(|i| self.rate_of(i))),
        }
    }

    /// The mode the limits are in (free without limits, and before initialisation).
    fn mode(&self) -> Mode {
        self.limited.as_ref().map_or(Mode::FREE, LimitedPlant::mode)
    }

    /// The force of the end-stops on the body (0 without them, or off the stops).
    fn stop_force(&self) -> f64 {
        self.limited.as_ref().map_or(0.0, LimitedPlant::stop_force)
    }

    /// The friction force on the body (0 without friction).
    fn friction_force(&self) -> f64 {
        self.limited.as_ref().map_or(0.0, |l| l.friction_force(&self.inputs))
    }

    /// The voltage the driver applies: the command, or what holds the current at its limit.
    fn driver_voltage(&self) -> f64 {
        self.limited.as_ref().map_or(self.inputs.voltage, |l| l.applied_voltage(&self.inputs))
    }

    /// Event indicator `k` of [`LimitedPlant::indicators`] (1 without limits: no events).
    fn indicator(&self, k: usize) -> f64 {
        self.limited.as_ref().map_or(1.0, |l| l.indicators(&self.inputs)[k])
    }

    /// The driver's back-EMF sign: ve = sign * kb * (x' - xw').
    fn back_emf_sign(&self) -> f64 {
        if self.paper_back_emf_sign { -1.0 } else { 1.0 }
    }

    /// d(unknown)/d[x, x', xw, xw', ia, va, xr] for an output or state derivative, from A, B and
    /// the output equations (C, D) of the current mode; `None` for any other variable.
    fn jacobian_row(&self, unknown: &str) -> Option<[f64; 7]> {
        let (a, b) = match &self.limited {
            Some(limited) => {
                let (a, b, _) = limited.system(limited.mode());
                let a: [[f64; 5]; 5] = std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)]));
                (a, std::array::from_fn(|i| [b[(i, 0)], b[(i, 1)]]))
            }
            None => self.matrices(),
        };
        let mode = self.mode();
        // The bridge clamps and rounds the command: d(its voltage)/d(voltage); 1 before
        // initialisation, where the rates are the linear plant's whatever the options.
        let gain = self.limited.as_ref().map_or(1.0, |l| l.voltage_gain(&self.inputs));
        let row_of = |i: usize| {
            let mut r = [0.0; 7];
            r[..5].copy_from_slice(&a[i]);
            r[5..].copy_from_slice(&b[i]);
            r[5] *= gain;
            r
        };
        let unit = |j: usize| {
            let mut r = [0.0; 7];
            r[j] = 1.0;
            r
        };
        Some(match unknown {
            "body_displacement" => unit(0),
            "body_velocity" => unit(1),
            "body_acceleration" => row_of(1),
            "wheel_displacement" => unit(2),
            "wheel_velocity" => unit(3),
            "wheel_acceleration" => row_of(3),
            "suspension_deflection" => [-1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            "tire_deflection" => [0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0],
            "coil_current" => unit(4),
            "coil_current_rate" => row_of(4),
            "actuator_force" => [0.0, 0.0, 0.0, 0.0, self.params.force_constant, 0.0, 0.0],
            // A quantised or noisy reading has no derivative; the ideal one is x.
            "measured_displacement" if self.sensor_params.is_ideal() => unit(0),
            "stop_force" => match mode.contact {
                Contact::Free => [0.0; 7],
                Contact::Extension | Contact::Compression => {
                    let (kc, cc) = (self.limits.stop_stiffness, self.limits.stop_damping);
                    [-kc, -cc, kc, cc, 0.0, 0.0, 0.0]
                }
            },
            "friction_force" => {
                let cf = self.limits.friction_viscous;
                let mut row = [0.0, -cf, 0.0, cf, 0.0, 0.0, 0.0];
                if let (Some(limited), Friction::Stuck) = (&self.limited, mode.friction) {
                    // mb (Kt (xr - xw) / (mb + mw) - the body's acceleration without friction).
                    let (a, b, _) = limited.system(Mode { friction: Friction::None, ..mode });
                    let (mb, mw) = (self.params.body_mass, self.params.wheel_mass);
                    let common = self.params.tire_stiffness / (mb + mw);
                    let body = [a[(1, 0)], a[(1, 1)], a[(1, 2)], a[(1, 3)], a[(1, 4)], b[(1, 0)], b[(1, 1)]];
                    let held = [0.0, 0.0, -common, 0.0, 0.0, 0.0, common];
                    for j in 0..7 {
                        row[j] += mb * (held[j] - body[j]);
                    }
                }
                row
            }
            "driver_voltage" => match mode.drive {
                // The bridge's diodes hold the current at 0: the coil's voltage is the back-EMF.
                Drive::Free if mode.bridge == Bridge::Zero => {
                    let kb = self.back_emf_sign() * self.params.back_emf_constant;
                    [0.0, kb, 0.0, -kb, 0.0, 0.0, 0.0]
                }
                Drive::Free => [0.0, 0.0, 0.0, 0.0, 0.0, gain, 0.0],
                // ve + Ra*ia, the current held at the limit.
                Drive::PositiveLimit | Drive::NegativeLimit => {
                    let kb = self.back_emf_sign() * self.params.back_emf_constant;
                    [0.0, kb, 0.0, -kb, self.params.coil_resistance, 0.0, 0.0]
                }
            },
            _ => return None,
        })
    }
}

/// The knowns of [`VcmQuarterCar::jacobian_row`], in its column order.
const KNOWNS: [&str; 7] = [
    "body_displacement",
    "body_velocity",
    "wheel_displacement",
    "wheel_velocity",
    "coil_current",
    "voltage",
    "road_height",
];

/// Everything the mechanics couple: every state.
const ALL_STATES: &[&str] =
    &["body_displacement", "body_velocity", "wheel_displacement", "wheel_velocity", "coil_current"];

type V = Var<VcmQuarterCar>;

/// An input of the plant, named as its field of `PlantInputs`.
macro_rules! input {
    ($field:ident) => {
        V::real(stringify!($field), Input, |s| s.inputs.$field).set_real(|s, v| s.inputs.$field = v)
    };
}

/// A real parameter that reads and writes the field at `$field` (such as `limits.stroke`).
macro_rules! parameter {
    ($name:literal, $($field:ident).+) => {
        V::real($name, Parameter, |s| s.$($field).+).set_real(|s, v| s.$($field).+ = v)
    };
}

/// A real parameter of the plant, named as its field of `PlantParams`: setting it computes `A`
/// and `B` again.
macro_rules! plant_parameter {
    ($field:ident) => {
        V::real(stringify!($field), Parameter, |s| s.params.$field)
            .set_real(|s, v| s.set_parameter(|s| s.params.$field = v))
    };
}

/// A state of the plant as an output, named as its field of `PlantState`: it depends on itself.
macro_rules! state_output {
    ($field:ident) => {
        V::real(stringify!($field), Output, |s| s.state().$field).depends_on(&[stringify!($field)])
    };
}

static VARIABLES: [V; 55] = [
    input!(voltage).unit("V").describe("coil voltage va, held over the communication step"),
    input!(road_height).unit("m").describe("road height under the tyre xr, held over the communication step"),
    state_output!(body_displacement).unit("m").describe("body displacement x from static equilibrium"),
    state_output!(body_velocity).unit("m/s").describe("body velocity x'"),
    V::real("body_acceleration", Output, VcmQuarterCar::body_acceleration)
        .unit("m/s2")
        .depends_on(ALL_STATES)
        .describe("body acceleration x''"),
    state_output!(wheel_displacement).unit("m").describe("wheel displacement xw from static equilibrium"),
    state_output!(wheel_velocity).unit("m/s").describe("wheel velocity xw'"),
    V::real("suspension_deflection", Output, |s| s.state().wheel_displacement - s.state().body_displacement)
        .unit("m")
        .depends_on(&["body_displacement", "wheel_displacement"])
        .describe("suspension deflection xw - x"),
    V::real("tire_deflection", Output, |s| s.inputs.road_height - s.state().wheel_displacement)
        .unit("m")
        .depends_on(&["road_height", "wheel_displacement"])
        .describe("tyre deflection xr - xw (direct feedthrough of road_height)"),
    state_output!(coil_current).unit("A").describe("coil current ia"),
    V::real("actuator_force", Output, |s| s.params.force_constant * s.state().coil_current)
        .unit("N")
        .depends_on(&["coil_current"])
        .describe("motor force kF*ia on the body, upward positive (its reaction acts on the wheel)"),
    plant_parameter!(body_mass).unit("kg").describe("sprung mass mb"),
    plant_parameter!(wheel_mass).unit("kg").describe("unsprung mass mw"),
    plant_parameter!(spring_stiffness).unit("N/m").describe("suspension spring stiffness Ks"),
    plant_parameter!(damping).unit("N.s/m").describe("suspension damping Cs"),
    plant_parameter!(tire_stiffness).unit("N/m").describe("tyre stiffness Kt"),
    plant_parameter!(coil_inductance).unit("H").describe("coil inductance La"),
    plant_parameter!(coil_resistance).unit("Ohm").describe("coil resistance Ra"),
    plant_parameter!(force_constant).unit("N/A").describe("motor force constant kF"),
    plant_parameter!(back_emf_constant).unit("V.s/m").describe("back-EMF constant kb"),
    V::boolean("paper_back_emf_sign", Parameter, |s| s.paper_back_emf_sign)
        .set_boolean(|s, v| s.set_parameter(|s| s.paper_back_emf_sign = v))
        .describe("use the paper's ve = kb*(xw' - x'), which creates energy, instead of ve = kb*(x' - xw')"),
    V::real("wheel_acceleration", Output, VcmQuarterCar::wheel_acceleration)
        .unit("m/s2")
        .depends_on(&[
            "body_displacement",
            "body_velocity",
            "wheel_displacement",
            "wheel_velocity",
            "coil_current",
            "road_height",
        ])
        .describe("wheel acceleration xw''"),
    V::real("coil_current_rate", Local, VcmQuarterCar::coil_current_rate)
        .unit("A/s")
        .depends_on(&["body_velocity", "wheel_velocity", "coil_current", "voltage"])
        .describe("rate of the coil current ia' (a state derivative in Model Exchange)"),
    // The bench's measurement (vcm_adrc::sensor), after the variables above so that their
    // value references stay. Every part off by default: measured_displacement is then
    // body_displacement, bit for bit.
    V::real("measured_displacement", Output, VcmQuarterCar::measured_displacement)
        .unit("m")
        .depends_on(&["body_displacement"])
        .describe("body displacement as the bench's sensor reads it: noise, range, resolution, DAQ (wire it to a controller's measured_displacement)"),
    parameter!("sensor_resolution", sensor_params.resolution)
        .unit("m")
        .describe("sensor resolution: the reading is rounded to a multiple of it; 0: ideal (the bench's laser: 20e-6)"),
    parameter!("sensor_range", sensor_params.range)
        .unit("m")
        .describe("sensor range: the reading is clipped to +-range; 0: unlimited (the bench's laser: 0.05)"),
    parameter!("sensor_noise", sensor_params.noise_std)
        .unit("m")
        .describe("standard deviation of the sensor's white noise; 0: none"),
    parameter!("sensor_noise_interval", sensor_params.noise_interval)
        .unit("s")
        .describe("one noise value holds over each such interval from the start time (the measurement's sampling)"),
    V::integer("sensor_seed", Parameter, |s| s.sensor_params.noise_seed as i32)
        .set_integer(|s, v| s.sensor_params.noise_seed = u64::from(v as u32))
        .describe("seed of the sensor noise (the same seed, the same noise on every platform)"),
    V::integer("daq_bits", Parameter, |s| s.daq_bits)
        .set_integer(|s, v| (s.daq_bits, s.sensor_params.daq_bits) = (v, u32::try_from(v).unwrap_or(u32::MAX)))
        .describe("resolution of the DAQ's converter in bits; 0: no DAQ (the bench's: 16)"),
    parameter!("daq_span", sensor_params.daq_span)
        .unit("V")
        .describe("the DAQ converts -daq_span to +daq_span (the bench's: 10)"),
    parameter!("sensor_gain", sensor_params.gain)
        .unit("V/m")
        .describe("the sensor's output voltage per metre, into the DAQ (the bench's: 10 V per 50 mm)"),
    // The bench's limits (vcm_adrc::limits), appended as the sensor was; all off by default,
    // and then the plant is the linear one, bit for bit.
    parameter!("current_limit", limits.current_limit)
        .unit("A")
        .describe("the driver's current limit: it clamps its voltage so that |ia| stays at or below it; 0: none (the bench's: 10.6)"),
    parameter!("thrust_limit", limits.thrust_limit)
        .unit("N")
        .describe("the motor's thrust limit, enforced as a current limit of thrust_limit/force_constant; 0: none (the bench's: 87)"),
    parameter!("motor_stroke", limits.stroke)
        .unit("m")
        .describe("total motor stroke: end-stops at a suspension deflection of +-motor_stroke/2; 0: none (the bench's: 0.0563)"),
    parameter!("stop_stiffness", limits.stop_stiffness)
        .unit("N/m")
        .describe("stiffness Kc of the end-stops' contact (a spring beside the suspension past the stop)"),
    parameter!("stop_damping", limits.stop_damping)
        .unit("N.s/m")
        .describe("damping Cc of the end-stops' contact (a damper beside the spring; the two together only push: contact ends where their force reaches 0)"),
    V::real("stop_force", Output, VcmQuarterCar::stop_force)
        .unit("N")
        .depends_on(&["body_displacement", "body_velocity", "wheel_displacement", "wheel_velocity"])
        .describe("force of the end-stops on the body, upward positive (its reaction acts on the wheel): >= 0 on the compression stop (xw - x > motor_stroke/2), <= 0 on the extension stop; 0 off the stops"),
    V::real("driver_voltage", Output, VcmQuarterCar::driver_voltage)
        .unit("V")
        .depends_on(&["voltage", "body_velocity", "wheel_velocity", "coil_current"])
        .describe("voltage the driver applies to the coil: the command, or less while it holds the current at its limit"),
    V::real("extension_stop_indicator", Local, |s| s.indicator(0))
        .unit("m")
        .describe("event indicator of the extension stop (xw - x < -motor_stroke/2): -min(p, p + (Cc/Kc) p') with its penetration p = -motor_stroke/2 - (xw - x), < 0 in contact, which ends where the stop's force reaches 0 (1 without stops)"),
    V::real("compression_stop_indicator", Local, |s| s.indicator(1))
        .unit("m")
        .describe("event indicator of the compression stop (xw - x > motor_stroke/2): -min(p, p + (Cc/Kc) p') with its penetration p = (xw - x) - motor_stroke/2, < 0 in contact, which ends where the stop's force reaches 0 (1 without stops)"),
    V::real("positive_current_limit_indicator", Local, |s| s.indicator(2))
        .describe("event indicator: off the positive current limit I - ia [A]; at it ve + Ra*I - va [V], < 0 while the command pushes the current further (1 without a limit)"),
    V::real("negative_current_limit_indicator", Local, |s| s.indicator(3))
        .describe("event indicator: off the negative current limit ia + I [A]; at it va + Ra*I - ve [V], < 0 while the command pushes the current further (1 without a limit)"),
    // Friction between body and wheel (vcm_adrc::limits), appended; off by default.
    parameter!("friction_coulomb", limits.friction_coulomb)
        .unit("N")
        .describe("Coulomb friction Fc between body and wheel while they slide (the motor's guide, the suspension's bearings): -Fc sign(x' - xw') on the body; 0: none"),
    parameter!("friction_static", limits.friction_static)
        .unit("N")
        .describe("static friction Fs: body and wheel stick (x' = xw', a mode) while the force that holds them is at most Fs, and break away when it reaches Fs; 0: friction_coulomb; else at least friction_coulomb"),
    parameter!("friction_viscous", limits.friction_viscous)
        .unit("N.s/m")
        .describe("viscous friction Cf between body and wheel, -Cf (x' - xw') on the body beside the suspension's damping; 0: none"),
    V::real("friction_force", Output, VcmQuarterCar::friction_force)
        .unit("N")
        .depends_on(&["body_displacement", "body_velocity", "wheel_displacement", "wheel_velocity", "coil_current", "road_height"])
        .describe("friction force on the body, upward positive (its reaction acts on the wheel): viscous and Coulomb while sliding, the force that holds them while stuck; 0 without friction"),
    V::real("forward_slide_indicator", Local, |s| s.indicator(4))
        .describe("event indicator: sliding, -(x' - xw') [m/s], < 0 while the body slides up the wheel; stuck, Fs + f [N] with f the holding force, < 0 past breakaway upward (1 without dry friction)"),
    V::real("backward_slide_indicator", Local, |s| s.indicator(5))
        .describe("event indicator: sliding, x' - xw' [m/s], < 0 while the body slides down the wheel; stuck, Fs - f [N], < 0 past breakaway downward (1 without dry friction)"),
    // The H-bridge that drives the coil (vcm_adrc::limits), appended; off by default.
    parameter!("bridge_supply", limits.bridge_supply)
        .unit("V")
        .describe("supply Vs of the H-bridge that drives the coil: the voltage applied is the PWM's average, the command clamped to +-Vs, rounded to pwm_steps and less the dead time's loss; 0: no bridge, the command is applied (the bench's: 24)"),
    parameter!("pwm_frequency", limits.pwm_frequency).unit("Hz").describe("the bridge's PWM frequency f"),
    V::integer("pwm_steps", Parameter, |s| s.limits.pwm_steps as i32)
        .set_integer(|s, v| s.limits.pwm_steps = v as u32)
        .min(0.0)
        .max(1e9)
        .describe("counts per PWM period N: the duty is a multiple of 1/N; 0: continuous"),
    parameter!("dead_time", limits.dead_time)
        .unit("s")
        .describe("dead time td per switching of a bridge leg: the diodes then conduct against the current, a loss of 2 Vs td f; the current stays at 0 while the command less the back-EMF is within it; less than half the PWM period; 0: none"),
    V::real("positive_current_indicator", Local, |s| s.indicator(6))
        .describe("event indicator: flowing, -ia [A], < 0 while the current is positive; held at 0 by the dead time, 2 Vs td f - (v - ve) [V] with v the bridge's voltage, < 0 where it drives a positive current (1 without a dead time)"),
    V::real("negative_current_indicator", Local, |s| s.indicator(7))
        .describe("event indicator: flowing, ia [A], < 0 while the current is negative; held at 0, 2 Vs td f + (v - ve) [V] (1 without a dead time)"),
];

impl Model for VcmQuarterCar {
    const MODEL_NAME: &'static str = "VcmQuarterCar";
    const DESCRIPTION: &'static str = "Quarter car with a voice-coil motor between body and wheel (Pan, Luo, Wu, Actuators 2022, 11, 351, Table 1), advanced exactly by a matrix exponential";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(1.0).with_step(0.001);

    const VARIABLES: &'static [Var<Self>] = &VARIABLES;

    fn new() -> Self {
        let params = PlantParams::default();
        let (a, b) = system_matrices(&params);
        Self {
            inputs: PlantInputs::default(),
            params,
            paper_back_emf_sign: false,
            a,
            b,
            plant: None,
            sensor_params: SensorParams::IDEAL,
            daq_bits: SensorParams::IDEAL.daq_bits as i32,
            sensor: None,
            start_time: 0.0,
            time: 0.0,
            limits: Limits::NONE,
            limited: None,
        }
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        self.params = self.model_params();
        if self.daq_bits < 0 {
            let value = f64::from(self.daq_bits);
            return Err(ParamError { name: "daq_bits", value, expected: "0 (no DAQ) to 32 bits" }.to_string().into());
        }
        let sensor = self.sensor_params.validate().map_err(|e| e.to_string())?;
        self.plant = Some(Plant::new(self.params).map_err(|e| e.to_string())?);
        let limits_on = self.limits.any();
        // Validated even when off, so that a negative limit is an error, not a silent "none".
        let limited = LimitedPlant::new(self.params, self.limits).map_err(|e| e.to_string())?;
        self.limited = limits_on.then_some(limited);
        (self.sensor, self.start_time, self.time) = (Some(sensor), start_time, start_time);
        Ok(())
    }

    #[inline] // into the layer's fmi2DoStep: it is on every communication point's path
    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        let inputs = self.inputs;
        let plant = self.plant.as_mut().ok_or("the plant was not initialised")?;
        match &mut self.limited {
            None => plant.step(&inputs, step).map_err(|e| e.to_string())?,
            Some(limited) => {
                limited.step(&inputs, step).map_err(|e| e.to_string())?;
                plant.set_state(*limited.state());
            }
        }
        self.time = current_time + step;
        Ok(())
    }

    /// Once initialised: the five plant states, and with sensor noise the time (the noise is a
    /// function of it). The discretisations cached per step size are rebuilt on the first step
    /// after a restore.
    fn state_fields(&mut self, fields: &mut StateFields<'_>) {
        let Some(plant) = &mut self.plant else { return };
        let mut state = plant.state().to_array();
        fields.reals("plant", &STATE_NAMES, &mut state);
        plant.set_state(PlantState::from_array(state));
        if let Some(limited) = &mut self.limited {
            let mut code = limited.mode_code();
            fields.choice("limits.mode", &mut code, limited.mode_count());
            limited.set_state_in_mode(PlantState::from_array(state));
            let mode = limited.mode_of(code).unwrap_or(Mode::FREE);
            limited.set_mode(mode);
        }
        if self.sensor_params.noise_std > 0.0 {
            fields.real("sensor.time", &mut self.time);
        }
    }

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    const MODEL_EXCHANGE: bool = true;

    const CONTINUOUS_STATES: &'static [(&'static str, &'static str)] = &[
        ("body_displacement", "body_velocity"),
        ("body_velocity", "body_acceleration"),
        ("wheel_displacement", "wheel_velocity"),
        ("wheel_velocity", "wheel_acceleration"),
        ("coil_current", "coil_current_rate"),
    ];

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.state().to_array());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        if let (Some(plant), Ok(x)) = (&mut self.plant, <[f64; 5]>::try_from(x)) {
            plant.set_state(PlantState::from_array(x));
            // The mode stays: it changes in Event Mode only (settle_modes).
            if let Some(limited) = &mut self.limited {
                limited.set_state_in_mode(PlantState::from_array(x));
            }
        }
    }

    const EVENT_INDICATORS: &'static [&'static str] = &[
        "extension_stop_indicator",
        "compression_stop_indicator",
        "positive_current_limit_indicator",
        "negative_current_limit_indicator",
        "forward_slide_indicator",
        "backward_slide_indicator",
        "positive_current_indicator",
        "negative_current_indicator",
    ];

    fn settle_modes(&mut self) -> Result<bool, ModelError> {
        let (Some(limited), Some(plant)) = (&mut self.limited, &mut self.plant) else { return Ok(false) };
        let moved = limited.settle(&self.inputs).map_err(|e| e.to_string())?;
        plant.set_state(*limited.state());
        Ok(moved)
    }

    fn derivatives(&self, dx: &mut [f64]) {
        dx.copy_from_slice(&self.rate().to_array());
    }

    /// Typical magnitudes: 10 mm, 0.1 m/s, 10 mm, 0.1 m/s, 1 A (the bump and step responses).
    fn nominals(&self, x: &mut [f64]) {
        x.copy_from_slice(&[0.01, 0.1, 0.01, 0.1, 1.0]);
    }

    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;

    fn partial_derivative(&self, unknown: u32, known: u32) -> Option<f64> {
        let name = |vr: u32| VARIABLES.get(vr as usize).map(|v| v.name());
        let row = self.jacobian_row(name(unknown)?)?;
        let column = KNOWNS.iter().position(|&k| Some(k) == name(known))?;
        Some(row[column])
    }
}

fmi_export::export_fmu!(VcmQuarterCar);
