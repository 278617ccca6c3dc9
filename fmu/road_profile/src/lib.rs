//! The `RoadProfile` FMU: the road height xr(t) of [`vcm_adrc::road::RoadProfile`] at the
//! current communication point.
#![forbid(unsafe_code)]

use fmi_export::{Causality::*, DefaultExperiment, Model, ModelError, StateFields, Var};
use vcm_adrc::road::{RoadCursor, RoadParams, RoadProfile as Road};

/// The FMU's variables and the realised road.
#[derive(Debug)]
pub struct RoadProfile {
    /// The parameters as the importer set them (their integers as `i64`, set as `i32`).
    params: RoadParams,
    time: f64,
    /// The realised road, from fmi2ExitInitializationMode on, read at each new time as the
    /// master steps (so that the random road advances its harmonics instead of summing them).
    road: Option<RoadCursor>,
}

type V = Var<RoadProfile>;

/// A `real` or `integer` parameter that reads and writes the field at `$field` of `params` (such
/// as `bump.height`); an integer is set as an `i32`, so it reads back as one.
macro_rules! parameter {
    (real $name:literal, $($field:ident).+) => {
        V::real($name, Parameter, |s| s.params.$($field).+).set_real(|s, v| s.params.$($field).+ = v)
    };
    (integer $name:literal, $field:ident) => {
        V::integer($name, Parameter, |s| s.params.$field as i32).set_integer(|s, v| s.params.$field = v.into())
    };
}

static VARIABLES: [V; 11] = [
    V::real("road_height", Output, |s| s.road_height())
        .unit("m")
        .describe("road height xr at the current communication point"),
    parameter!(integer "profile", profile)
        .min(0.0)
        .max(3.0)
        .describe("0 flat, 1 half-sine bump, 2 bench cam, 3 ISO 8608 random road"),
    parameter!(real "bump_height", bump.height).unit("m").describe("bump amplitude"),
    parameter!(real "bump_frequency", bump.frequency)
        .unit("rad/s")
        .describe("bump angular frequency: xr = bump_height*sin(bump_frequency*(t - bump_start)) for half a period"),
    parameter!(real "bump_start", bump.start).unit("s").describe("time the bump starts"),
    parameter!(real "cam_lift", cam.lift)
        .unit("m")
        .describe("peak-to-peak lift of the (assumed eccentric) cam: xr = cam_lift/2*(1 - cos(2*pi*cam_speed/60*t))"),
    parameter!(real "cam_speed", cam.speed_rpm).describe("cam speed [rpm]"),
    parameter!(integer "road_class", road_class)
        .min(0.0)
        .max(7.0)
        .describe("ISO 8608 class: 0 = A (very good) ... 7 = H (very poor)"),
    parameter!(real "vehicle_speed", vehicle_speed).unit("m/s").describe("vehicle speed over the random road"),
    parameter!(integer "seed", seed).min(0.0).describe("seed of the random road's phases (same seed, same road)"),
    parameter!(integer "harmonics", harmonics)
        .min(1.0)
        .max(100000.0)
        .describe("number of harmonics summed for the random road"),
];

impl RoadProfile {
    /// xr at the current time. In Initialization Mode the road is realised from the parameters
    /// as they stand, so the initial value is right; invalid ones read 0 until
    /// fmi2ExitInitializationMode reports them.
    fn road_height(&self) -> f64 {
        match &self.road {
            // The random road's height the last step computed, or (after a restore, before a
            // step) the direct sum; the other roads' directly.
            Some(road) => road.peek(self.time),
            None => self.realise().map_or(0.0, |road| road.height(self.time)),
        }
    }

    /// Moves to `time`, and the road's cursor with it (a getter cannot move it).
    #[inline]
    fn move_to(&mut self, time: f64) {
        self.time = time;
        if let Some(road) = &mut self.road {
            road.move_to(time);
        }
    }

    fn realise(&self) -> Result<Road, ModelError> {
        Road::from_params(&self.params).map_err(|e| e.to_string().into())
    }
}

impl Model for RoadProfile {
    const MODEL_NAME: &'static str = "RoadProfile";
    const DESCRIPTION: &'static str = "Road height under the tyre: flat, the 20 mm / 10 rad/s half-sine bump, the bench cam (assumed eccentric) or an ISO 8608 random road";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(1.0).with_step(0.001);

    const VARIABLES: &'static [Var<Self>] = &VARIABLES;

    fn new() -> Self {
        Self { params: RoadParams::default(), time: 0.0, road: None }
    }

    fn enter_initialization(&mut self, start_time: f64) {
        self.time = start_time;
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        self.road = Some(RoadCursor::new(self.realise()?));
        self.move_to(start_time);
        Ok(())
    }

    #[inline] // into the layer's fmi2DoStep: it is on every communication point's path
    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        self.move_to(current_time + step);
        Ok(())
    }

    /// The time the road is read at. The realised road (the random road's harmonics included)
    /// is a function of the parameters and is rebuilt from them on restore, with a fresh
    /// cursor: its cache only makes reads cheaper, the heights are those of the definition
    /// to rounding (`tests/random_road.rs`), so it is not saved.
    fn state_fields(&mut self, fields: &mut StateFields<'_>) {
        fields.real("time", &mut self.time);
    }

    const MODEL_EXCHANGE: bool = true;

    fn set_time(&mut self, time: f64) {
        self.move_to(time);
    }

    /// Model Exchange: the half-sine bump's start and end, where its slope jumps, are time
    /// events, so that solvers step onto them instead of across. Other profiles are smooth.
    fn update_discrete_states(&mut self, time: f64) -> Result<Option<f64>, ModelError> {
        if self.params.profile != 1 {
            return Ok(None);
        }
        let bump = self.params.bump;
        let (start, end) = (bump.start, bump.start + std::f64::consts::PI / bump.frequency);
        // An event within a hair of `time` is the one being handled now.
        let after = |t: f64| t > time + 1e-12 * time.abs().max(1.0);
        Ok([start, end].into_iter().find(|&t| after(t)))
    }
}

fmi_export::export_fmu!(RoadProfile);

#[cfg(test)]
mod tests {
    use super::*;
    use vcm_adrc::road::{Iso8608, RandomRoad};

    /// Model Exchange through the slave's own calls: a solver sets the time, forward in small
    /// steps, back to retry, to the same time again, and reads the road each time; a fixed-step
    /// solver's times go through the cursor's rotations. Against the direct sum within 1e-12 m.
    #[test]
    fn model_exchange_times_in_any_order_read_the_definition() {
        let mut s = RoadProfile::new();
        s.params.profile = 3;
        s.enter_initialization(0.0);
        s.exit_initialization(0.0).unwrap();
        let road = RandomRoad::new(&Iso8608::default()).unwrap();
        let sum = |t: f64| road.harmonics().map(|(a, w, phi)| a * (w * t + phi).sin()).sum::<f64>();
        let direct = |t: f64| sum(t) - sum(0.0);
        let mut times = Vec::new();
        let mut t = 0.0;
        for k in 0..3000 {
            let h = 1e-5 + 1e-3 * ((k * 7919) % 1000) as f64 / 1000.0;
            times.extend([t + h, t + h / 2.0, t + h, t + 0.3 * h]);
            t += h;
        }
        times.extend((0..2000).map(|k| k as f64 * 1e-3));
        let mut rotated = 0;
        for &t in &times {
            s.set_time(t);
            let (x, exact) = (s.road_height(), direct(t));
            assert!((x - exact).abs() <= 1e-12, "at {t} s: {x} against {exact}");
            rotated += usize::from(x != exact);
        }
        assert!(rotated > 1000, "only {rotated} heights went through the cursor's rotations");
    }
}
