//! Physical invariants of the plant model: equilibrium, steady state, energy balance.

mod common;

use common::rk4_step;
use vcm_adrc::plant::{BackEmfSign, Plant, PlantInputs, PlantParams, PlantState, dissipated_power, stored_energy};
use vcm_adrc::road::{HalfSineBump, RoadProfile};

#[test]
fn zero_inputs_keep_the_plant_at_static_equilibrium() {
    let mut plant = Plant::new(PlantParams::default()).unwrap();
    for _ in 0..1000 {
        plant.step(&PlantInputs::default(), 1e-3).unwrap();
    }
    assert_eq!(plant.state(), &PlantState::default());
}

#[test]
fn constant_voltage_settles_at_the_analytic_steady_state() {
    // ia = va/Ra, xw = 0 (the tyre carries no net force), x = kF*ia/Ks.
    for sign in [BackEmfSign::EnergyConsistent, BackEmfSign::Paper] {
        let p = PlantParams { back_emf_sign: sign, ..PlantParams::default() };
        let va = 10.0;
        let mut plant = Plant::new(p).unwrap();
        for _ in 0..600 {
            plant.step(&PlantInputs { voltage: va, road_height: 0.0 }, 0.05).unwrap();
        }
        let s = plant.state();
        let current = va / p.coil_resistance;
        assert!((s.coil_current - current).abs() < 1e-12, "{sign:?}: {s:?} vs ia = {current}");
        assert!((s.body_displacement - p.force_constant * current / p.spring_stiffness).abs() < 1e-12);
        assert!(s.wheel_displacement.abs() < 1e-12);
    }
}

/// Integrates the energy flows over the bump with fine RK4 and returns
/// (electrical input, road work, dissipated, stored change) [J].
fn energy_flows(sign: BackEmfSign, voltage: fn(f64) -> f64) -> (f64, f64, f64, f64) {
    let p = PlantParams { back_emf_sign: sign, ..PlantParams::default() };
    let bump = HalfSineBump::default();
    let road = RoadProfile::HalfSineBump(bump);
    let road_rate = |t: f64| {
        let phase = bump.frequency * (t - bump.start);
        if (0.0..std::f64::consts::PI).contains(&phase) { bump.height * bump.frequency * phase.cos() } else { 0.0 }
    };
    let inputs = |t: f64| PlantInputs { voltage: voltage(t), road_height: road.height(t) };
    let power = |t: f64, s: [f64; 5]| {
        let state = PlantState::from_array(s);
        let electrical = voltage(t) * state.coil_current;
        let road_work = p.tire_stiffness * (road.height(t) - state.wheel_displacement) * road_rate(t);
        [electrical, road_work, dissipated_power(&p, &state)]
    };
    // RK4 on the state and Simpson's rule on the powers, in segments that end on the bump's
    // kinks (where xr' jumps), so both stay fourth order.
    let bump_end = bump.start + std::f64::consts::PI / bump.frequency;
    let mut s = [0.0; 5];
    let mut totals = [0.0; 3];
    let mut t = 0.0;
    for segment_end in [bump.start, bump_end, 0.6] {
        let n = ((segment_end - t) / 1e-6).ceil() as usize;
        let dt = (segment_end - t) / n as f64;
        let t0 = t;
        // Evaluate the power just inside the segment, on the side of the kink that belongs to it.
        let inside = |k: f64| t0 + (k * dt).clamp(1e-12, segment_end - t0 - 1e-12);
        let mut previous = power(inside(0.0), s);
        for k in 0..n {
            let t = t0 + k as f64 * dt;
            let next_state = rk4_step(&p, s, t, dt, &inputs);
            let mid = power(t + dt / 2.0, rk4_step(&p, s, t, dt / 2.0, &inputs));
            let next = power(inside(k as f64 + 1.0), next_state);
            for i in 0..3 {
                totals[i] += dt / 6.0 * (previous[i] + 4.0 * mid[i] + next[i]);
            }
            s = next_state;
            previous = next;
        }
        t = segment_end;
    }
    let stored = stored_energy(&p, &PlantState::from_array(s), road.height(t));
    (totals[0], totals[1], totals[2], stored)
}

#[test]
fn energy_balances_over_the_bump_with_the_consistent_back_emf() {
    // Input (electrical + road work) = dissipated + stored, starting from rest with zero energy.
    let drive = |t: f64| 8.0 * (25.0 * t).sin();
    let (electrical, road, dissipated, stored) = energy_flows(BackEmfSign::EnergyConsistent, drive);
    let scale = electrical.abs() + road.abs() + dissipated + stored;
    let imbalance = electrical + road - dissipated - stored;
    assert!(electrical.abs() > 1e-3 && road.abs() > 1e-3, "both sources must do work");
    assert!(imbalance.abs() < 1e-9 * scale, "imbalance {imbalance:e} J of {scale:e} J");
}

#[test]
fn the_papers_back_emf_sign_creates_energy() {
    // Shorted coil (0 V): all the energy comes from the road, and with the paper's sign the
    // motor coupling adds some (about 2*kF*kb/Ra*(x' - xw')^2 of power).
    let (electrical, road, dissipated, stored) = energy_flows(BackEmfSign::Paper, |_| 0.0);
    assert_eq!(electrical, 0.0);
    let created = dissipated + stored - road;
    assert!(created > 0.05 * road.abs(), "created {created:e} J, road work {road:e} J");
    let (_, road, dissipated, stored) = energy_flows(BackEmfSign::EnergyConsistent, |_| 0.0);
    assert!((dissipated + stored - road).abs() < 1e-9 * (road.abs() + dissipated + stored));
}
