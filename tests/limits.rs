//! The bench's limits (`vcm_adrc::limits`) against what does not share their code: the linear
//! plant, fine-step RK4 of the same piecewise equations written out with `max`/`min`, energy
//! conservation through an elastic contact, the closed-form restitution of a damped one, the
//! work of the stop force, a stop that never pulls, static equilibrium on a stop.

use vcm_adrc::limits::{Bridge, Contact, Drive, Friction, LimitedPlant, Limits, Mode, Switches};
use vcm_adrc::plant::{Plant, PlantInputs, PlantParams, PlantState, stored_energy};

/// The piecewise right-hand side written independently: the stop force from the deflection's
/// overlap with the stops, a spring and a damper whose sum is clamped so that it never pulls,
/// the driver clamping `ia' = 0` at its limit while the command pushes on.
fn rhs(p: &PlantParams, l: &Limits, s: &[f64; 5], u: &PlantInputs, clamped: bool) -> [f64; 5] {
    let (x, v, xw, vw, ia) = (s[0], s[1], s[2], s[3], s[4]);
    let d = xw - x;
    let half = 0.5 * l.stroke;
    let stop = if l.stroke > 0.0 && d > half {
        (l.stop_stiffness * (d - half) + l.stop_damping * (vw - v)).max(0.0)
    } else if l.stroke > 0.0 && d < -half {
        (l.stop_stiffness * (d + half) + l.stop_damping * (vw - v)).min(0.0)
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
    // mode: 0 free, 1 compression (d > S/2), -1 extension; a guard > 0 while the mode holds.
    // On stop m the penetration and the pushing force, both > 0 in contact (units differ: only
    // signs matter to the bisection).
    let on = |m: f64, s: &[f64; 5]| {
        let (d, dd) = (s[2] - s[0], s[3] - s[1]);
        let force = m * (l.stop_stiffness * (d - m * half) + l.stop_damping * dd);
        (m * d - half).min(force)
    };
    let guard = |m: i32, s: &[f64; 5]| match m {
        0 => (-on(1.0, s)).min(-on(-1.0, s)),
        _ => on(m as f64, s),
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

/// The default plant with the limits `l`, its inputs (a constant `voltage` on a flat road) and
/// its parameters.
fn driven(l: Limits, voltage: f64) -> (PlantParams, PlantInputs, LimitedPlant) {
    let p = PlantParams::default();
    (p, PlantInputs { voltage, road_height: 0.0 }, LimitedPlant::new(p, l).unwrap())
}

fn run(plant: &mut LimitedPlant, u: &PlantInputs, steps: usize, h: f64) -> Vec<(f64, Mode)> {
    let mut switches = Vec::new();
    for k in 0..steps {
        let found = plant.step(u, h).unwrap();
        switches.extend(found.first().map(|s| (k as f64 * h + s.after, s.to)));
    }
    switches
}

/// Steps `limited` and `linear` by 1 ms for each pair of `inputs` (the limited plant's, the
/// linear plant's), the limited plant switching mode at none of them, and checks that they end
/// in the same state: the same equations stepped another way (16 products of a sixteenth
/// step's exponential per step), so equal to rounding. `what` opens the failure message.
fn assert_steps_as_the_linear_plant(
    mut limited: LimitedPlant,
    mut linear: Plant,
    inputs: impl IntoIterator<Item = (PlantInputs, PlantInputs)>,
    what: &str,
) {
    for (u_limited, u_linear) in inputs {
        assert!(limited.step(&u_limited, 1e-3).unwrap().is_empty(), "{what}switched mode");
        linear.step(&u_linear, 1e-3).unwrap();
    }
    let (a, b) = (limited.state().to_array(), linear.state().to_array());
    for i in 0..5 {
        assert!((a[i] - b[i]).abs() <= 1e-10 * b[i].abs().max(1e-6), "{what}{i}: {a:?} vs {b:?}");
    }
}

#[test]
fn without_limits_it_is_the_linear_plant() {
    let p = PlantParams::default();
    let u = PlantInputs { voltage: 12.0, road_height: 0.01 };
    let (limited, linear) = (LimitedPlant::new(p, Limits::NONE).unwrap(), Plant::new(p).unwrap());
    assert_steps_as_the_linear_plant(limited, linear, (0..500).map(|_| (u, u)), "");
}

#[test]
fn a_contact_is_located_where_fine_integration_finds_it() {
    // A 40 V command drives the body down and the wheel up into the compression stop.
    let l = Limits { stroke: 56.3e-3, ..Limits::NONE };
    let (p, u, mut plant) = driven(l, -40.0);
    let switches = run(&mut plant, &u, 300, 1e-3);
    let contact = switches.iter().find(|(_, m)| m.contact == Contact::Compression).expect("it reaches the stop").0;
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
    // The stop's spring holds energy while in contact only: a release leaves what it held.
    let energy = |plant: &LimitedPlant| {
        let s = plant.state();
        let d = s.wheel_displacement - s.body_displacement;
        let overlap = if plant.mode().contact == Contact::Free { 0.0 } else { d.abs() - 0.5 * l.stroke };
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
    let l = Limits { current_limit: 5.0, ..Limits::NONE };
    let (p, u, mut plant) = driven(l, 63.4);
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
    let l = Limits { stroke: 56.3e-3, ..Limits::NONE };
    let (p, u, mut plant) = driven(l, -20.0);
    let mut late = 0;
    for k in 0..3000 {
        let found = plant.step(&u, 1e-3).unwrap();
        if k >= 2000 {
            late += found.len();
        }
    }
    assert_eq!(plant.mode().contact, Contact::Compression);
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
    assert_eq!(plant.mode().contact, Contact::Compression);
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

/// The two masses alone (no suspension, no coil, a tyre of 1e-9 N/m): their relative motion
/// is the reduced mass on the stop's Kelvin-Voigt element.
fn free_masses() -> PlantParams {
    PlantParams {
        spring_stiffness: 0.0,
        damping: 0.0,
        tire_stiffness: 1e-9,
        force_constant: 0.0,
        back_emf_constant: 0.0,
        ..PlantParams::default()
    }
}

#[test]
fn the_restitution_of_a_contact_is_the_clamped_kelvin_voigt_closed_form() {
    // The reduced mass mu on a spring Kc and damper Cc, hitting at v0: p = v0/w e^{-bt} sin(wt)
    // while in contact, b = Cc/(2 mu), w = sqrt(Kc/mu - b^2). The force Kc p + Cc p' reaches 0
    // at w t* = pi - atan2(2 b w, w^2 - b^2), before p does; the relative velocity is then
    // -e v0 with e = e^{-b t*} |cos(w t*) - (b/w) sin(w t*)|.
    let p = free_masses();
    let l = Limits { stroke: 20e-3, ..Limits::NONE };
    let mu = p.body_mass * p.wheel_mass / (p.body_mass + p.wheel_mass);
    let b = l.stop_damping / (2.0 * mu);
    let w = (l.stop_stiffness / mu - b * b).sqrt();
    let t_release = (std::f64::consts::PI - (2.0 * b * w).atan2(w * w - b * b)) / w;
    let e = (-b * t_release).exp() * ((w * t_release).cos() - b / w * (w * t_release).sin()).abs();
    let penetration = (-b * t_release).exp() * (w * t_release).sin() / w;
    assert!(penetration > 0.0, "released before the penetration is back at 0");
    let v0 = 1.0;
    for contact in [Contact::Compression, Contact::Extension] {
        let toward = if contact == Contact::Compression { 1.0 } else { -1.0 };
        let mut plant = LimitedPlant::new(p, l).unwrap();
        // 0.1 mm off the stop, closing at v0.
        let d0 = toward * (0.5 * l.stroke - 1e-4);
        plant.set_state(PlantState { wheel_displacement: d0, wheel_velocity: toward * v0, ..PlantState::default() });
        let switches = run(&mut plant, &PlantInputs::default(), 200, 1e-4);
        let modes: Vec<Contact> = switches.iter().map(|(_, m)| m.contact).collect();
        assert_eq!(modes, [contact, Contact::Free], "one contact, one release");
        let contact_time = switches[1].0 - switches[0].0;
        assert!((contact_time - t_release).abs() < 1e-9, "{contact_time} s in contact, closed form {t_release} s");
        let s = plant.state();
        let rebound = -toward * (s.wheel_velocity - s.body_velocity);
        assert!((rebound - e * v0).abs() < 1e-9, "restitution {rebound}, closed form {e}");
        // The unclamped element's e^{-b pi/w} (its damper pulling until p = 0) is another number.
        assert!(e - (-b * std::f64::consts::PI / w).exp() > 0.03);
    }
}

/// Steps `plant` by `h` and adds the work of `power` over the step to `work` by the trapezoidal
/// rule; a step with a switch in it is redone in 1000 sub-steps, each handed to `sub_step` with
/// the mode it started in and its switches. Returns the step's switches.
fn step_adding_work(
    plant: &mut LimitedPlant,
    u: &PlantInputs,
    h: f64,
    work: &mut f64,
    power: impl Fn(&LimitedPlant) -> f64,
    mut sub_step: impl FnMut(Mode, &Switches, &LimitedPlant),
) -> Switches {
    let before = plant.clone();
    let found = plant.step(u, h).unwrap();
    if found.is_empty() {
        *work += 0.5 * h * (power(&before) + power(plant));
        return found;
    }
    *plant = before;
    for _ in 0..1000 {
        let before = power(plant);
        let mode = plant.mode();
        let found = plant.step(u, h / 1000.0).unwrap();
        // Each side of a switch in its own mode: the end of a sub-step with a switch in it is
        // already in the new one, so the jump costs at most half a sub-step.
        *work += 0.5 * h / 1000.0 * (before + power(plant));
        sub_step(mode, &found, plant);
    }
    found
}

#[test]
fn the_stop_force_does_the_work_the_masses_lose() {
    // Two masses bouncing between damped stops, nothing else dissipating: the mechanical energy
    // changes by the work of the stop force, -F d' (F on the body, -F on the wheel), integrated
    // by the trapezoidal rule at 10 us and at 10 ns across each switch (the force jumps there:
    // the damper's Cc d' on contact).
    let p = free_masses();
    let l = Limits { stroke: 20e-3, ..Limits::NONE };
    let u = PlantInputs::default();
    let mut plant = LimitedPlant::new(p, l).unwrap();
    plant.set_state(PlantState { wheel_velocity: 3.0, ..PlantState::default() });
    let power = |plant: &LimitedPlant| {
        let s = plant.state();
        -plant.stop_force() * (s.wheel_velocity - s.body_velocity)
    };
    let energy = |plant: &LimitedPlant| stored_energy(&p, plant.state(), 0.0);
    let (e0, mut work, mut contacts, mut at_release) = (energy(&plant), 0.0, 0, Vec::new());
    let h = 1e-5;
    for _ in 0..10_000 {
        step_adding_work(&mut plant, &u, h, &mut work, power, |mode, found, plant| {
            if !found.is_empty() {
                if mode.contact == Contact::Free {
                    contacts += 1;
                } else {
                    at_release.push(energy(plant));
                }
            }
        });
    }
    assert!(contacts >= 3, "{contacts} contacts");
    let lost = e0 - energy(&plant);
    assert!(lost > 0.5 * e0, "the stops dissipate: {lost} J of {e0} J");
    assert!((lost + work).abs() <= 1e-5 * e0, "lost {lost} J, stop force's work {work} J");
    // Every contact takes energy, none returns it.
    assert!(at_release.windows(2).all(|w| w[1] < w[0]), "{at_release:?}");
}

#[test]
fn a_stop_never_pulls() {
    // 5 V at 2 Hz and Table 1's stroke, a 45 mm bump at 0.5 s and a 45 mm pothole at 1 s (each
    // 0.1 s long): the body leaves the stops fast, where a spring and damper left in contact
    // down to the stop's edge would pull (Kc p + Cc p' < 0 with p > 0).
    let p = PlantParams::default();
    let l = Limits { stroke: 56.3e-3, ..Limits::NONE };
    let mut plant = LimitedPlant::new(p, l).unwrap();
    let (mut hits, mut released_inside) = ([0; 2], 0);
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let road = match t {
            _ if (0.5..0.6).contains(&t) => 0.045,
            _ if (1.0..1.1).contains(&t) => -0.045,
            _ => 0.0,
        };
        let u = PlantInputs { voltage: 5.0 * (2.0 * std::f64::consts::PI * 2.0 * t).sin(), road_height: road };
        plant.step(&u, 1e-3).unwrap();
        let (s, f) = (plant.state(), plant.stop_force());
        let d = s.wheel_displacement - s.body_displacement;
        match plant.mode().contact {
            Contact::Compression => {
                assert!(f > 0.0 && d > 0.5 * l.stroke, "t {t}: {f} N on the compression stop at d = {d}");
                hits[0] += 1;
            }
            Contact::Extension => {
                assert!(f < 0.0 && d < -0.5 * l.stroke, "t {t}: {f} N on the extension stop at d = {d}");
                hits[1] += 1;
            }
            Contact::Free => {
                assert_eq!(f, 0.0);
                released_inside += usize::from(d.abs() > 0.5 * l.stroke);
            }
        }
    }
    assert!(hits[0] > 0 && hits[1] > 0, "both stops reached: {hits:?}");
    assert!(released_inside > 0, "no release before the edge: the case does not test the clamp");
}

#[test]
fn static_friction_holds_a_body_at_rest_until_the_breakaway_force() {
    // Stuck, every force but the tyre's acts between body and wheel: with the road at 0 and
    // the motor's force below Fs nothing moves, exactly. Stuck, there is no back-EMF, so the
    // current is ia(t) = (va/Ra)(1 - e^{-t Ra/La}), and the slide starts where kF ia = Fs.
    let p = PlantParams::default();
    let fs = 20.0;
    let l = Limits { friction_coulomb: 15.0, friction_static: fs, ..Limits::NONE };
    let mut plant = LimitedPlant::new(p, l).unwrap();
    assert_eq!(plant.mode().friction, Friction::Stuck);
    let weak = PlantInputs { voltage: 0.9 * fs / p.force_constant * p.coil_resistance, road_height: 0.0 };
    assert!(run(&mut plant, &weak, 500, 1e-3).is_empty(), "no switch below the breakaway force");
    let s = *plant.state();
    assert_eq!([s.body_displacement, s.body_velocity, s.wheel_displacement, s.wheel_velocity], [0.0; 4]);
    assert!(s.coil_current > 0.0);
    // The friction force is what holds the motor's.
    assert!((plant.friction_force(&weak) + p.force_constant * s.coil_current).abs() < 1e-12);
    let mut plant = LimitedPlant::new(p, l).unwrap();
    let strong = PlantInputs { voltage: 24.0, road_height: 0.0 };
    let switches = run(&mut plant, &strong, 100, 1e-3);
    let ia = fs / p.force_constant;
    let breakaway = -p.coil_inductance / p.coil_resistance * (1.0 - ia * p.coil_resistance / 24.0).ln();
    assert_eq!(switches.first().map(|s| s.1.friction), Some(Friction::Forward), "the body slides up: {switches:?}");
    assert!((switches[0].0 - breakaway).abs() < 1e-12, "breakaway at {} s, closed form {breakaway} s", switches[0].0);
}

#[test]
fn friction_does_the_work_the_masses_lose_and_they_end_stuck() {
    // The body bouncing on its spring over the wheel, no damper, the coil decoupled: Coulomb
    // and viscous friction take the energy, the work of the friction force f vr (f on the body,
    // -f on the wheel), until the two stick where the spring no longer overcomes Fs.
    let p = PlantParams { damping: 0.0, force_constant: 0.0, back_emf_constant: 0.0, ..PlantParams::default() };
    let l = Limits { friction_coulomb: 2.0, friction_static: 2.5, friction_viscous: 1.0, ..Limits::NONE };
    let u = PlantInputs::default();
    let mut plant = LimitedPlant::new(p, l).unwrap();
    plant.set_state(PlantState { body_velocity: 0.2, ..PlantState::default() });
    let power = |plant: &LimitedPlant| {
        let s = plant.state();
        plant.friction_force(&u) * (s.body_velocity - s.wheel_velocity)
    };
    let energy = |plant: &LimitedPlant| stored_energy(&p, plant.state(), 0.0);
    let (e0, mut work, mut slides) = (energy(&plant), 0.0, 0);
    let h = 1e-5;
    for _ in 0..300_000 {
        let found = step_adding_work(&mut plant, &u, h, &mut work, power, |_, _, _| ());
        slides += found.first().filter(|s| s.to.friction != Friction::Stuck).count();
    }
    let lost = e0 - energy(&plant);
    assert!(slides >= 2, "{slides} slides the other way");
    assert_eq!(plant.mode().friction, Friction::Stuck, "they end stuck");
    let s = plant.state();
    assert_eq!(s.body_velocity, s.wheel_velocity, "stuck is one velocity, not a small difference");
    assert!(lost > 0.1 * e0, "{lost} J of {e0} J");
    assert!((lost + work).abs() <= 1e-5 * e0, "lost {lost} J, friction's work {work} J");
}

#[test]
fn viscous_friction_alone_is_a_damper_beside_the_suspensions() {
    // No dry friction, so no sticking: the linear plant with Cs + Cf, to the rounding of two
    // ways of stepping the same equations.
    let p = PlantParams::default();
    let with_friction = LimitedPlant::new(p, Limits { friction_viscous: 25.0, ..Limits::NONE }).unwrap();
    let damper = Plant::new(PlantParams { damping: p.damping + 25.0, ..p }).unwrap();
    assert_eq!((with_friction.mode_count(), with_friction.mode().friction), (9, Friction::None));
    let inputs = (0..300).map(|k| {
        let u = PlantInputs { voltage: if k % 40 < 20 { 24.0 } else { -24.0 }, road_height: 0.01 };
        (u, u)
    });
    assert_steps_as_the_linear_plant(with_friction, damper, inputs, "");
}

#[test]
fn the_bridge_applies_its_rounded_average_and_holds_the_current_at_zero_within_its_dead_band() {
    let p = PlantParams::default();
    // Without dead time: the command clamped to the supply and rounded to 1/100 of it, as the
    // linear plant driven by that voltage.
    let rounded = Limits { bridge_supply: 24.0, pwm_steps: 100, ..Limits::NONE };
    for (command, applied) in [(10.0, 0.42 * 24.0), (-40.0, -24.0), (24.0, 24.0)] {
        let (bridge, linear) = (LimitedPlant::new(p, rounded).unwrap(), Plant::new(p).unwrap());
        let inputs =
            (PlantInputs { voltage: command, road_height: 0.0 }, PlantInputs { voltage: applied, road_height: 0.0 });
        assert_steps_as_the_linear_plant(bridge, linear, (0..200).map(|_| inputs), &format!("{command} V, "));
    }
    // 2 us of dead time at 20 kHz from 24 V: the loss is dV = 2 Vs td f = 1.92 V.
    let l = Limits { bridge_supply: 24.0, pwm_frequency: 20e3, dead_time: 2e-6, ..Limits::NONE };
    let band = l.dead_band();
    assert!((band - 1.92).abs() < 1e-12);
    // Within the band nothing flows, exactly, and nothing moves.
    let mut plant = LimitedPlant::new(p, l).unwrap();
    assert_eq!(plant.mode().bridge, Bridge::Zero);
    let weak = PlantInputs { voltage: 0.9 * band, road_height: 0.0 };
    assert!(run(&mut plant, &weak, 300, 1e-3).is_empty());
    assert_eq!(plant.state().to_array(), [0.0; 5]);
    assert_eq!(plant.applied_voltage(&weak), 0.0, "the coil's voltage is the back-EMF");
    // Past it the current flows at once, and settles (the body at rest again) at (v - dV)/Ra.
    let u = PlantInputs { voltage: 3.0, road_height: 0.0 };
    let switches = run(&mut plant, &u, 3000, 1e-3);
    assert_eq!(switches.first().map(|s| (s.0, s.1.bridge)), Some((0.0, Bridge::Positive)), "{switches:?}");
    let expected = (3.0 - band) / p.coil_resistance;
    // (The body still drifts at a few nm/s after 3 s: its back-EMF is 1e-7 of the voltage.)
    assert!((plant.state().coil_current - expected).abs() < 1e-6 * expected, "{:?}", plant.state());
    assert!((plant.applied_voltage(&u) - (3.0 - band)).abs() < 1e-12);
}

#[test]
fn a_dead_timed_bridge_only_takes_energy_and_its_current_rests_at_zero_between_crossings() {
    // A 5 V, 10 Hz sine into the coil: at each zero crossing of the current the bridge holds it
    // at 0 until the command, less the back-EMF, leaves the band; the coil never receives more
    // than the ideal bridge would give it: (v_coil - v_bridge) ia <= 0.
    let p = PlantParams::default();
    let l = Limits { bridge_supply: 24.0, pwm_frequency: 20e3, dead_time: 2e-6, ..Limits::NONE };
    let mut plant = LimitedPlant::new(p, l).unwrap();
    let (mut held, mut flowing, mut crossings) = (0, 0, 0);
    for k in 0..1000 {
        let u = PlantInputs {
            voltage: 5.0 * (2.0 * std::f64::consts::PI * 10.0 * k as f64 * 1e-3).sin(),
            road_height: 0.0,
        };
        let found = plant.step(&u, 1e-3).unwrap();
        crossings += found.first().filter(|s| s.to.bridge == Bridge::Zero).count();
        let ia = plant.state().coil_current;
        let loss = (plant.applied_voltage(&u) - l.bridge_voltage(u.voltage)) * ia;
        assert!(loss <= 0.0, "the bridge gives the coil energy at {k}: {loss}");
        match plant.mode().bridge {
            Bridge::Zero => {
                assert_eq!(ia, 0.0);
                held += 1;
            }
            _ => flowing += 1,
        }
    }
    assert!(crossings >= 19, "a rest at zero every half period: {crossings}");
    // The command is inside +-dV for (2/pi) asin(dV/5 V) = 25 % of the time; the back-EMF
    // moves the band's edges a little.
    let inside = 2.0 / std::f64::consts::PI * (l.dead_band() / 5.0).asin();
    let fraction = held as f64 / (held + flowing) as f64;
    assert!((fraction - inside).abs() < 0.05, "held {fraction} of the time, the command inside the band {inside}");
}

#[test]
fn every_mode_code_round_trips_and_no_other_is_accepted() {
    // The FMU state saves the mode as its code: with neither option, dry friction, a dead-timed
    // bridge and both, every code below the count names a mode that gives the code back.
    let p = PlantParams::default();
    let base = Limits { stroke: 56.3e-3, current_limit: 3.0, ..Limits::NONE };
    let friction = Limits { friction_coulomb: 5.0, ..base };
    let bridge = Limits { bridge_supply: 24.0, dead_time: 1e-6, ..base };
    let both = Limits { friction_coulomb: 5.0, ..bridge };
    for (limits, count) in [(base, 9), (friction, 27), (bridge, 27), (both, 81)] {
        let mut plant = LimitedPlant::new(p, limits).unwrap();
        assert_eq!(plant.mode_count(), count);
        // Code to mode and back is the identity, so no two codes name one mode.
        for code in 0..count {
            let mode = plant.mode_of(code).unwrap();
            plant.set_mode(mode);
            assert_eq!(plant.mode_code(), code, "{mode:?}");
        }
        assert_eq!((plant.mode_of(-1), plant.mode_of(count)), (None, None));
    }
}
