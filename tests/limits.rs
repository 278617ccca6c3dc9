//! The bench's limits (`vcm_adrc::limits`) against what does not share their code: the linear
//! plant, fine-step RK4 of the same piecewise equations written out with `max`/`min`, energy
//! conservation through a contact, static equilibrium on a stop.

use vcm_adrc::limits::{Contact, Drive, LimitedPlant, Limits, Mode};
use vcm_adrc::plant::{Plant, PlantInputs, PlantParams, PlantState, stored_energy};

/// The piecewise right-hand side written independently: the stop force from the deflection's
/// overlap with the stops, the driver clamping `ia' = 0` at its limit while the command pushes on.
fn rhs(p: &PlantParams, l: &Limits, s: &[f64; 5], u: &PlantInputs, clamped: bool) -> [f64; 5] {
    let (x, v, xw, vw, ia) = (s[0], s[1], s[2], s[3], s[4]);
    let d = xw - x;
    let half = 0.5 * l.stroke;
    let stop = if l.stroke > 0.0 && d > half {
        l.stop_stiffness * (d - half) + l.stop_damping * (vw - v)
    } else if l.stroke > 0.0 && d < -half {
        l.stop_stiffness * (d + half) + l.stop_damping * (vw - v)
    } else {
        0.0
    };
    let force = p.force_constant * ia;
    let suspension = p.spring_stiffness * d + p.damping * (vw - v) + stop;
    let emf = p.back_emf_constant * (v - vw);
    let dia = if clamped { 0.0 } else { (u.voltage - emf - p.coil_resistance * ia) / p.coil_inductance };
    [
        v,
        (force + suspension) / p.body_mass,
        vw,
        (p.tire_stiffness * (u.road_height - xw) - suspension - force) / p.wheel_mass,
        dia,
    ]
}

/// RK4 with step `dt` over `t`, the current clamped at `limit` as the driver does (first order
/// where the clamp starts: the current's rate jumps there).
fn fine_clamped(p: &PlantParams, l: &Limits, limit: f64, s0: [f64; 5], u: &PlantInputs, t: f64, dt: f64) -> [f64; 5] {
    let n = (t / dt).round() as usize;
    let mut s = s0;
    for _ in 0..n {
        let clamped = s[4].abs() >= limit
            && (u.voltage - p.back_emf_constant * (s[1] - s[3]) - p.coil_resistance * s[4]) * s[4].signum() > 0.0;
        let f = |s: &[f64; 5]| rhs(p, l, s, u, clamped);
        let add = |s: &[f64; 5], k: &[f64; 5], h: f64| std::array::from_fn::<f64, 5, _>(|i| s[i] + h * k[i]);
        let k1 = f(&s);
        let k2 = f(&add(&s, &k1, dt / 2.0));
        let k3 = f(&add(&s, &k2, dt / 2.0));
        let k4 = f(&add(&s, &k3, dt));
        let next: [f64; 5] = std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        s = if clamped || next[4].abs() > limit {
            [next[0], next[1], next[2], next[3], next[4].clamp(-limit, limit)]
        } else {
            next
        };
    }
    s
}

/// RK4 with the contact switches located inside its steps (bisection on the fraction of a step
/// before the crossing), so fourth order across them; the stop force by the mode, as the model
/// defines contact. Returns the state and the switch times.
fn fine_located(p: &PlantParams, l: &Limits, s0: [f64; 5], u: &PlantInputs, t: f64, dt: f64) -> ([f64; 5], Vec<f64>) {
    let half = 0.5 * l.stroke;
    // mode: 0 free, 1 extension, -1 compression; a guard > 0 while the mode holds.
    let guard = |m: i32, s: &[f64; 5]| {
        let d = s[2] - s[0];
        match m {
            0 => (half - d).min(d + half),
            1 => d - half,
            _ => -half - d,
        }
    };
    let next_mode = |m: i32, s: &[f64; 5]| {
        if m != 0 {
            0
        } else if s[2] - s[0] > 0.0 {
            1
        } else {
            -1
        }
    };
    let rk4 = |m: i32, s: &[f64; 5], h: f64| {
        // The plant without stops, plus the stop force of the mode.
        let f = |q: &[f64; 5]| {
            let mut r = rhs(p, &Limits { stroke: 0.0, ..*l }, q, u, false);
            if m != 0 {
                let at = half * m as f64;
                let force = l.stop_stiffness * (q[2] - q[0] - at) + l.stop_damping * (q[3] - q[1]);
                r[1] += force / p.body_mass;
                r[3] -= force / p.wheel_mass;
            }
            r
        };
        let add = |s: &[f64; 5], k: &[f64; 5], h: f64| std::array::from_fn::<f64, 5, _>(|i| s[i] + h * k[i]);
        let k1 = f(s);
        let k2 = f(&add(s, &k1, h / 2.0));
        let k3 = f(&add(s, &k2, h / 2.0));
        let k4 = f(&add(s, &k3, h));
        std::array::from_fn::<f64, 5, _>(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let (mut s, mut m, mut switches) = (s0, 0, Vec::new());
    for k in 0..(t / dt).round() as usize {
        let next = rk4(m, &s, dt);
        if guard(m, &next) > 0.0 {
            s = next;
            continue;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if guard(m, &rk4(m, &s, mid * dt)) > 0.0 { lo = mid } else { hi = mid }
        }
        let at = rk4(m, &s, hi * dt);
        switches.push((k as f64 + hi) * dt);
        m = next_mode(m, &at);
        s = rk4(m, &at, (1.0 - hi) * dt);
    }
    (s, switches)
}

fn run(plant: &mut LimitedPlant, u: &PlantInputs, steps: usize, h: f64) -> Vec<(f64, Mode)> {
    let mut switches = Vec::new();
    for k in 0..steps {
        let found = plant.step(u, h).unwrap();
        switches.extend(found.first().map(|s| (k as f64 * h + s.after, s.to)));
    }
    switches
}

#[test]
fn without_limits_it_is_the_linear_plant() {
    let p = PlantParams::default();
    let mut limited = LimitedPlant::new(p, Limits::NONE).unwrap();
    let mut linear = Plant::new(p).unwrap();
    let u = PlantInputs { voltage: 12.0, road_height: 0.01 };
    for _ in 0..500 {
        assert!(limited.step(&u, 1e-3).unwrap().is_empty());
        linear.step(&u, 1e-3).unwrap();
    }
    let (a, b) = (limited.state().to_array(), linear.state().to_array());
    // The same equations stepped another way (16 products of a sixteenth step's exponential per
    // step): equal to rounding.
    for i in 0..5 {
        assert!((a[i] - b[i]).abs() <= 1e-10 * b[i].abs().max(1e-6), "{i}: {a:?} vs {b:?}");
    }
}

#[test]
fn a_contact_is_located_where_fine_integration_finds_it() {
    // A 40 V command drives the body down and the wheel up into the extension stop.
    let p = PlantParams::default();
    let l = Limits { stroke: 56.3e-3, ..Limits::NONE };
    let u = PlantInputs { voltage: -40.0, road_height: 0.0 };
    let mut plant = LimitedPlant::new(p, l).unwrap();
    let switches = run(&mut plant, &u, 300, 1e-3);
    let contact = switches.iter().find(|(_, m)| m.contact == Contact::Extension).expect("it reaches the stop").0;
    let (end, fine_switches) = fine_located(&p, &l, [0.0; 5], &u, 0.3, 1e-5);
    // Every switch (contact, release, ...) at the time fine integration finds it.
    let ours: Vec<f64> = switches.iter().map(|s| s.0).collect();
    assert_eq!(ours.len(), fine_switches.len(), "{ours:?} vs {fine_switches:?}");
    for (a, b) in ours.iter().zip(&fine_switches) {
        assert!((a - b).abs() < 1e-10, "switch at {a} s, fine integration {b} s");
    }
    assert_eq!(ours[0], contact);
    let got = plant.state().to_array();
    for i in 0..5 {
        let scale = end[i].abs().max(if i == 4 { 1.0 } else { 1e-3 });
        assert!((got[i] - end[i]).abs() <= 1e-9 * scale, "{i}: {got:?} vs {end:?}");
    }
    assert!(ours.len() >= 2, "a contact and its release: {ours:?}");
}

#[test]
fn energy_is_conserved_through_an_elastic_contact() {
    // No damping anywhere, the coil decoupled: the stops' spring stores and returns energy.
    let p = PlantParams { damping: 0.0, force_constant: 0.0, back_emf_constant: 0.0, ..PlantParams::default() };
    let l = Limits { stroke: 20e-3, stop_damping: 0.0, ..Limits::NONE };
    let mut plant = LimitedPlant::new(p, l).unwrap();
    plant.set_state(PlantState { wheel_velocity: 3.0, ..PlantState::default() });
    let energy = |plant: &LimitedPlant| {
        let s = plant.state();
        let d = s.wheel_displacement - s.body_displacement;
        let overlap = (d.abs() - 0.5 * l.stroke).max(0.0);
        stored_energy(&p, s, 0.0) + 0.5 * l.stop_stiffness * overlap * overlap
    };
    let e0 = energy(&plant);
    let switches = run(&mut plant, &PlantInputs::default(), 200, 1e-3);
    assert!(switches.iter().filter(|(_, m)| m.contact != Contact::Free).count() >= 2, "{switches:?}");
    assert!((energy(&plant) - e0).abs() <= 1e-9 * e0, "{} vs {e0}", energy(&plant));
    // With the stops' damper the contacts dissipate.
    let l = Limits { stop_damping: 150.0, ..l };
    let mut damped = LimitedPlant::new(p, l).unwrap();
    damped.set_state(PlantState { wheel_velocity: 3.0, ..PlantState::default() });
    run(&mut damped, &PlantInputs::default(), 200, 1e-3);
    assert!(energy(&damped) < 0.9 * e0);
}

#[test]
fn the_driver_holds_the_current_at_its_limit() {
    // 63.4 V into the coil would drive about 10 A through it at first; a 5 A limit clamps it.
    let p = PlantParams::default();
    let l = Limits { current_limit: 5.0, ..Limits::NONE };
    let u = PlantInputs { voltage: 63.4, road_height: 0.0 };
    let mut plant = LimitedPlant::new(p, l).unwrap();
    let mut peak: f64 = 0.0;
    let mut switches = Vec::new();
    for k in 0..200 {
        let found = plant.step(&u, 1e-3).unwrap();
        switches.extend(found.first().map(|s| (k as f64 * 1e-3 + s.after, s.to)));
        peak = peak.max(plant.state().coil_current.abs());
    }
    assert!(peak <= 5.0 * (1.0 + 1e-12), "{peak}");
    assert_eq!(switches.first().map(|s| s.1.drive), Some(Drive::PositiveLimit));
    let end = fine_clamped(&p, &l, 5.0, [0.0; 5], &u, 0.2, 1e-7);
    let got = plant.state().to_array();
    for i in 0..4 {
        assert!((got[i] - end[i]).abs() <= 1e-6 * end[i].abs().max(1e-3), "{i}: {got:?} vs {end:?}");
    }
    // The thrust limit is a current limit of thrust/kF: 87 N is 10.61 A.
    let thrust = LimitedPlant::new(p, Limits { thrust_limit: 87.0, ..Limits::NONE }).unwrap();
    assert_eq!(thrust.current_limit(), 87.0 / 8.2);
    assert_eq!(LimitedPlant::new(p, Limits::TABLE_1).unwrap().current_limit(), 10.6);
}

#[test]
fn a_body_pressed_onto_a_stop_rests_there_without_chattering() {
    let p = PlantParams::default();
    let l = Limits { stroke: 56.3e-3, ..Limits::NONE };
    let u = PlantInputs { voltage: -20.0, road_height: 0.0 };
    let mut plant = LimitedPlant::new(p, l).unwrap();
    let mut late = 0;
    for k in 0..3000 {
        let found = plant.step(&u, 1e-3).unwrap();
        if k >= 2000 {
            late += found.len();
        }
    }
    assert_eq!(plant.mode().contact, Contact::Extension);
    assert_eq!(late, 0, "it chatters on the stop");
    // Static equilibrium on the stop: the body's forces cancel, kF ia + Ks d + Kc (d - S/2) = 0
    // with ia = va/Ra, and the wheel rests at xw = 0. The two masses still rock on the tyre (a
    // mode with little damping), so the mean of the last second is compared.
    let ia = -20.0 / p.coil_resistance;
    let d = (-p.force_constant * ia + l.stop_stiffness * 0.5 * l.stroke) / (p.spring_stiffness + l.stop_stiffness);
    let mut mean = 0.0;
    for _ in 0..1000 {
        plant.step(&u, 1e-3).unwrap();
        mean += plant.state().body_displacement / 1000.0;
    }
    assert!((mean + d).abs() < 2e-6, "mean x {mean} m, static {}", -d);
    assert_eq!(plant.mode().contact, Contact::Extension);
}

#[test]
fn bad_limits_are_named() {
    let p = PlantParams::default();
    for (limits, name) in [
        (Limits { current_limit: -1.0, ..Limits::NONE }, "current_limit"),
        (Limits { thrust_limit: f64::NAN, ..Limits::NONE }, "thrust_limit"),
        (Limits { stroke: -0.01, ..Limits::NONE }, "motor_stroke"),
        (Limits { stroke: 0.05, stop_stiffness: 0.0, ..Limits::NONE }, "stop_stiffness"),
    ] {
        assert_eq!(LimitedPlant::new(p, limits).unwrap_err().name, name);
    }
}
