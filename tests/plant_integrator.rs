//! The exact discretisation against an independent fine RK4, and its step-size independence.
//!
//! Claim (src/plant.rs): with the inputs held over each communication step H (what a
//! co-simulation master does), body and wheel displacement are within 1e-9 m of the exact
//! solution for any H from 0.1 ms to 10 ms, on the step and bump scenarios.

mod common;

use common::rk4_held;
use vcm_adrc::plant::{Plant, PlantInputs, PlantParams};
use vcm_adrc::simulate::{ControllerKind, Scenario, Trace, simulate};

const STEPS: [f64; 6] = [1e-4, 2.5e-4, 1e-3, 2e-3, 5e-3, 1e-2];

/// A realistic input history: the ADRC's closed-loop voltage (1 ms samples) and the road.
fn scenario_inputs(scenario: &Scenario) -> (Trace, impl Fn(f64) -> PlantInputs + '_) {
    let mut adrc = ControllerKind::Adrc.build(1e-3, None).unwrap();
    let trace = simulate(&PlantParams::default(), adrc.as_mut(), scenario, 1e-3).unwrap();
    let voltages: Vec<f64> = trace.iter().map(|s| s.voltage).collect();
    let inputs = move |t: f64| PlantInputs {
        voltage: voltages[((t / 1e-3).floor() as usize).min(voltages.len() - 1)],
        road_height: scenario.road.height(t),
    };
    (trace, inputs)
}

#[test]
fn reference_rk4_converges_at_fourth_order() {
    // The reference is only trustworthy if it is in its asymptotic regime: halving dt must cut
    // the error by 2^4.
    let p = PlantParams::default();
    let u = PlantInputs { voltage: 20.0, road_height: 0.01 };
    let s0 = [0.0; 5];
    let exact = {
        let mut plant = Plant::new(p).unwrap();
        plant.step(&u, 0.01).unwrap();
        plant.state().to_array()
    };
    let error = |n: usize| {
        let s = rk4_held(&p, s0, 0.01, n, u);
        (s[0] - exact[0]).abs().max((s[2] - exact[2]).abs())
    };
    let (coarse, fine) = (error(25), error(50));
    let order = (coarse / fine).log2();
    assert!((3.7..4.3).contains(&order), "observed order {order} (errors {coarse:e}, {fine:e})");
}

#[test]
fn exact_steps_match_fine_rk4_on_step_and_bump_for_every_communication_step() {
    let p = PlantParams::default();
    for scenario in [Scenario::step(), Scenario::bump()] {
        let (_, inputs) = scenario_inputs(&scenario);
        for h in STEPS {
            let mut plant = Plant::new(p).unwrap();
            let mut reference = [0.0; 5];
            // RK4 sub-steps of at most 2 us: its own error is below 1e-13 m here.
            let sub_steps = (h / 2e-6).ceil() as usize;
            let n = (0.5 / h).round() as usize;
            let mut worst: f64 = 0.0;
            for k in 0..n {
                let u = inputs(k as f64 * h);
                plant.step(&u, h).unwrap();
                reference = rk4_held(&p, reference, h, sub_steps, u);
                let s = plant.state();
                worst = worst
                    .max((s.body_displacement - reference[0]).abs())
                    .max((s.wheel_displacement - reference[2]).abs());
            }
            assert!(worst < 1e-9, "{} with H = {h}: worst displacement error {worst:e} m", scenario.name);
        }
    }
}

#[test]
fn one_long_step_equals_many_short_ones_with_the_same_held_input() {
    let p = PlantParams::default();
    let u = PlantInputs { voltage: 12.0, road_height: 0.005 };
    for h in STEPS {
        for pieces in [2, 10, 100] {
            let mut long = Plant::new(p).unwrap();
            let mut short = Plant::new(p).unwrap();
            long.step(&u, h).unwrap();
            for _ in 0..pieces {
                short.step(&u, h / pieces as f64).unwrap();
            }
            let (a, b) = (long.state().to_array(), short.state().to_array());
            for i in [0, 2] {
                assert!((a[i] - b[i]).abs() < 1e-12, "H = {h}, {pieces} pieces: {a:?} vs {b:?}");
            }
        }
    }
}

#[test]
fn tiny_steps_of_accumulated_time_are_accepted_and_consistent() {
    // Masters such as OMSimulator end a run with a step of about 1e-13 s.
    let p = PlantParams::default();
    let u = PlantInputs { voltage: 5.0, road_height: 0.0 };
    let mut plant = Plant::new(p).unwrap();
    plant.step(&u, 1e-3).unwrap();
    let before = plant.state().to_array();
    plant.step(&u, 1e-13).unwrap();
    let after = plant.state().to_array();
    for i in 0..5 {
        assert!((after[i] - before[i]).abs() < 1e-9 * before[i].abs().max(1e-3));
    }
}
