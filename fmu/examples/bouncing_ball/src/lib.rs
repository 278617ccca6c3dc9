//! `BouncingBall`, the Modelica Reference FMUs' ball dropped from 1 m (v0.0.41: the same names,
//! value references, start values and default experiment, `time` first at value reference 0):
//! `h' = v`, `v' = g` in flight; where it reaches the ground falling (`h <= 0`, `v < 0`) it
//! bounces, `v := -e v`, and below `v_min` it stops (`v = g = 0`). Model Exchange: `h` is the
//! event indicator and the bounce is the event. Co-Simulation flies exactly, a parabola from
//! impact to impact with each impact time solved in closed form, where the Reference FMU takes
//! forward-Euler steps of 1 ms and bounces at the first step below the ground.
#![forbid(unsafe_code)]

use fmi_export::{
    Causality::*, DefaultExperiment, Initial::Exact, Model, ModelError, StateFields, Var, Variability::*,
};

/// Below this speed after a bounce the ball stays on the ground \[m/s\].
const V_MIN: f64 = 0.1;

/// The model's variables.
#[derive(Debug)]
pub struct BouncingBall {
    time: f64,
    h: f64,
    v: f64,
    g: f64,
    e: f64,
}

type V = Var<BouncingBall>;

/// A state, `h` or `v`: an output that starts where the importer sets it and a bounce re-initialises.
macro_rules! state {
    ($field:ident) => {
        V::real(stringify!($field), Output, |s| s.$field).initial(Exact).set_real(|s, x| s.$field = x).reinit()
    };
}

static VARIABLES: [V; 8] = [
    V::real("time", Independent, |s| s.time).describe("Simulation time"),
    state!(h).unit("m").describe("Position of the ball"),
    V::real("der(h)", Local, |s| s.v).depends_on(&["v"]).unit("m/s").describe("Derivative of h"),
    state!(v).unit("m/s").describe("Velocity of the ball"),
    V::real("der(v)", Local, |s| s.g).unit("m/s2").describe("Derivative of v"),
    V::real("g", Parameter, |s| s.g).set_real(|s, x| s.g = x).unit("m/s2").describe("Gravity acting on the ball"),
    V::real("e", Parameter, |s| s.e)
        .set_real(|s, x| s.e = x)
        .variability(Tunable)
        .min(0.5)
        .max(1.0)
        .describe("Coefficient of restitution"),
    V::real("v_min", Local, |_| V_MIN)
        .variability(Constant)
        .unit("m/s")
        .describe("Velocity below which the ball stops bouncing"),
];

impl BouncingBall {
    /// At the ground and falling: the ball bounces, or stops for good. True if it did.
    fn bounce(&mut self) -> bool {
        if !(self.h <= 0.0 && self.v < 0.0) {
            return false;
        }
        self.h = f64::MIN_POSITIVE; // just above the ground, so the indicator is positive again
        self.v = -self.v * self.e;
        if self.v < V_MIN {
            (self.v, self.g) = (0.0, 0.0);
        }
        true
    }

    /// The time until the ball, in flight from `h >= 0`, is at the ground (falling); `None` if
    /// it never is (at rest). The smaller positive root of `h + v t + g t^2 / 2 = 0`, in the
    /// form without cancellation for each sign of `v`.
    fn time_to_ground(&self) -> Option<f64> {
        let (h, v, g) = (self.h, self.v, self.g);
        if g >= 0.0 {
            return (v < 0.0).then(|| -h / v);
        }
        let root = (v * v - 2.0 * g * h).sqrt();
        Some(if v > 0.0 { (v + root) / -g } else { 2.0 * h / (root - v) })
    }

    fn fly(&mut self, t: f64) {
        self.h += self.v * t + 0.5 * self.g * t * t;
        self.v += self.g * t;
    }
}

impl Model for BouncingBall {
    const MODEL_NAME: &'static str = "BouncingBall";
    const DESCRIPTION: &'static str =
        "This model calculates the trajectory, over time, of a ball dropped from a height of 1 m";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(3.0).with_step(0.01);
    const VARIABLES: &'static [Var<Self>] = &VARIABLES;

    fn new() -> Self {
        Self { time: 0.0, h: 1.0, v: 0.0, g: -9.81, e: 0.7 }
    }

    fn enter_initialization(&mut self, start_time: f64) {
        self.time = start_time;
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        self.bounce();
        Ok(())
    }

    /// Impact to impact inside the step, each exactly.
    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        let mut left = step;
        while let Some(t) = self.time_to_ground().filter(|&t| t <= left) {
            self.fly(t);
            self.h = 0.0;
            self.bounce();
            left -= t;
        }
        self.fly(left);
        self.time = current_time + step;
        Ok(())
    }

    /// `h`, `v`, `g` and `e` are saved as settable variables; `time` is not.
    fn state_fields(&mut self, fields: &mut StateFields<'_>) {
        fields.real("time", &mut self.time);
    }

    const MODEL_EXCHANGE: bool = true;
    const CONTINUOUS_STATES: &'static [(&'static str, &'static str)] = &[("h", "der(h)"), ("v", "der(v)")];
    const EVENT_INDICATORS: &'static [&'static str] = &["h"];

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    fn settle_modes(&mut self) -> Result<bool, ModelError> {
        Ok(self.bounce())
    }
}

fmi_export::export_fmu!(BouncingBall);

#[cfg(test)]
mod tests {
    use super::*;

    /// The first impact of a ball dropped from 1 m: sqrt(2 h / |g|).
    #[test]
    fn the_first_impact_is_at_the_free_fall_time() {
        let ball = BouncingBall::new();
        let t = ball.time_to_ground().unwrap();
        assert!((t - (2.0 / 9.81_f64).sqrt()).abs() < 1e-15, "{t}");
    }

    /// Co-Simulation: between impacts the energy h |g| + v^2/2 stays; each bounce keeps e^2 of
    /// the kinetic energy.
    #[test]
    fn flight_keeps_the_energy_and_a_bounce_takes_its_share() {
        let mut ball = BouncingBall::new();
        let energy = |b: &BouncingBall| -b.g * b.h + 0.5 * b.v * b.v;
        let e0 = energy(&ball);
        ball.do_step(0.0, 0.3).unwrap();
        assert!((energy(&ball) - e0).abs() < 1e-14);
        ball.do_step(0.3, 0.3).unwrap(); // across the first impact at 0.4515 s
        assert!((energy(&ball) - e0 * 0.49).abs() < 1e-12, "{} vs {}", energy(&ball), e0 * 0.49);
    }
}
