//! Controller behaviour: the ESO in open loop, and the paper's relative claims in closed loop.

use vcm_adrc::adrc::{AdrcParams, ExtendedStateObserver};
use vcm_adrc::control::Controller;
use vcm_adrc::ladrc::{Ladrc, LadrcParams};
use vcm_adrc::metrics::Metrics;
use vcm_adrc::plant::PlantParams;
use vcm_adrc::simulate::{ControllerKind, Scenario, simulate};

const H: f64 = 0.001;

fn metrics(kind: ControllerKind, scenario: &Scenario) -> Metrics {
    let mut controller = kind.build(H, scenario.voltage_limit).unwrap();
    Metrics::of(&simulate(&PlantParams::default(), controller.as_mut(), scenario, H).unwrap())
}

/// A double integrator y'' = f(t) + b*u with a known disturbance f, the command u(t_k) held over
/// each sample and the disturbance integrated finely; returns samples (t, y, f(t), u(t)).
fn disturbed_double_integrator(
    b: f64,
    f: fn(f64) -> f64,
    u: fn(f64) -> f64,
    seconds: f64,
) -> Vec<(f64, f64, f64, f64)> {
    let (mut y, mut v) = (0.0, 0.0);
    let fine = 100;
    let dt = H / fine as f64;
    (0..(seconds / H) as usize)
        .map(|k| {
            let t = k as f64 * H;
            let sample = (t, y, f(t), u(t));
            for j in 0..fine {
                let a = f(t + (j as f64 + 0.5) * dt) + b * sample.3;
                y += v * dt + 0.5 * a * dt * dt;
                v += a * dt;
            }
            sample
        })
        .collect()
}

#[test]
fn nonlinear_eso_tracks_a_known_disturbance_in_open_loop() {
    let p = AdrcParams::default();
    let disturbance = |t: f64| 1.0 + 0.5 * (2.0 * t).sin();
    let samples = disturbed_double_integrator(p.b, disturbance, |t| 2.0 * (7.0 * t).sin(), 3.0);
    let mut eso = ExtendedStateObserver::default();
    let mut u_prev = 0.0;
    let mut worst: f64 = 0.0;
    for &(t, y, f, u) in &samples {
        eso.update(y, u_prev, &p, H);
        u_prev = u;
        if t > 0.5 {
            worst = worst.max((eso.z3 - f).abs());
        }
    }
    // The disturbance swings by 1 m/s2; the estimate stays within a few percent of it.
    assert!(worst < 0.05, "worst z3 error {worst} m/s2");
}

#[test]
fn linear_eso_tracks_a_known_disturbance_in_open_loop() {
    // Closed loop on a disturbed double integrator that matches the observer's model: the
    // estimate z3 must follow the disturbance while the controller cancels it.
    let p = LadrcParams { b0: 0.4, ..LadrcParams::default() };
    let mut ladrc = Ladrc::new(p).unwrap();
    let mut y = 0.0;
    let mut v = 0.0;
    let mut worst: f64 = 0.0;
    for k in 0..3000 {
        let t = k as f64 * H;
        let u = ladrc.step(0.0, y, H);
        let f = 1.0 + 0.5 * (2.0 * t).sin();
        if t > 0.5 {
            worst = worst.max((ladrc.estimates()[2] - f).abs());
        }
        let a = f + p.b0 * u;
        y += v * H + 0.5 * a * H * H;
        v += a * H;
    }
    assert!(worst < 0.05, "worst z3 error {worst} m/s2");
}

#[test]
fn step_response_reproduces_the_papers_relative_claims() {
    let step = Scenario::step();
    let adrc = metrics(ControllerKind::Adrc, &step);
    let pid = metrics(ControllerKind::Pid, &step);
    // Overshoot cut by >= 80 %, settling by >= 50 %.
    assert!(adrc.overshoot <= 0.2 * pid.overshoot, "{} vs {}", adrc.overshoot, pid.overshoot);
    let (ts_adrc, ts_pid) = (adrc.settling_time_2.unwrap(), pid.settling_time_2.unwrap());
    assert!(ts_adrc <= 0.5 * ts_pid, "{ts_adrc} vs {ts_pid}");
    // The TD's transient makes ADRC slower at first.
    assert!(adrc.rise_time_50.unwrap() > pid.rise_time_50.unwrap());
    // PID's own figures are roughly the paper's (~5 mm, ~0.5 s).
    assert!((0.003..0.007).contains(&pid.overshoot), "PID overshoot {}", pid.overshoot);
    assert!((0.25..0.6).contains(&ts_pid), "PID settling {ts_pid}");
}

#[test]
fn bump_response_reproduces_the_papers_relative_claims() {
    let bump = Scenario::bump();
    let adrc = metrics(ControllerKind::Adrc, &bump);
    let pid = metrics(ControllerKind::Pid, &bump);
    let passive = metrics(ControllerKind::Passive, &bump);
    assert!(adrc.peak_body_displacement <= 0.17 * pid.peak_body_displacement);
    let ratio = adrc.peak_suspension_deflection / pid.peak_suspension_deflection;
    assert!((1.10..=1.25).contains(&ratio), "deflection ratio {ratio}");
    // Both controllers beat the passive suspension on body motion.
    assert!(pid.peak_body_displacement < passive.peak_body_displacement);
}

#[test]
fn linear_adrc_settles_without_overshoot_and_rejects_the_bump() {
    let step = metrics(ControllerKind::Ladrc, &Scenario::step());
    assert!(step.overshoot < 0.001 && step.settling_time_2.unwrap() < 0.5);
    let bump = metrics(ControllerKind::Ladrc, &Scenario::bump());
    let passive = metrics(ControllerKind::Passive, &Scenario::bump());
    assert!(bump.peak_body_displacement < 0.2 * passive.peak_body_displacement);
}

#[test]
fn runs_that_cannot_be_recorded_are_rejected_not_attempted() {
    let mut pid = ControllerKind::Pid.build(H, None).unwrap();
    for (h, duration) in [(0.0, 1.0), (f64::NAN, 1.0), (1e-3, f64::INFINITY), (1e-3, 1e300)] {
        let scenario = Scenario { duration, ..Scenario::step() };
        assert!(simulate(&PlantParams::default(), pid.as_mut(), &scenario, h).is_err());
    }
}

#[test]
fn the_bench_scenario_respects_its_24_volt_supply() {
    for kind in ControllerKind::ALL {
        let m = metrics(kind, &Scenario::cam());
        assert!(m.peak_voltage <= 24.0, "{kind:?}: {} V", m.peak_voltage);
    }
    let adrc = metrics(ControllerKind::Adrc, &Scenario::cam());
    let pid = metrics(ControllerKind::Pid, &Scenario::cam());
    assert!(adrc.peak_body_displacement < pid.peak_body_displacement);
}

/// The controller reading the body displacement through the bench's sensor: with the ideal
/// sensor the loop is `simulate`'s bit for bit; the 20 um sensor leaves ADRC's advantage over
/// PID on the cam but costs voltage.
#[test]
fn the_sensor_sits_between_plant_and_controller() {
    use vcm_adrc::sensor::SensorParams;
    use vcm_adrc::simulate::simulate_measured;
    let scenario = Scenario::cam();
    let run = |kind: ControllerKind, sensor: &SensorParams| {
        let mut controller = kind.build(H, scenario.voltage_limit).unwrap();
        simulate_measured(&PlantParams::default(), sensor, controller.as_mut(), &scenario, H).unwrap()
    };
    let ideal = run(ControllerKind::Adrc, &SensorParams::IDEAL);
    let plain = {
        let mut controller = ControllerKind::Adrc.build(H, scenario.voltage_limit).unwrap();
        simulate(&PlantParams::default(), controller.as_mut(), &scenario, H).unwrap()
    };
    assert_eq!(format!("{ideal:?}"), format!("{plain:?}"), "the ideal sensor is no sensor");
    let laser = SensorParams { resolution: 20e-6, ..SensorParams::IDEAL };
    let (adrc, pid) = (Metrics::of(&run(ControllerKind::Adrc, &laser)), Metrics::of(&run(ControllerKind::Pid, &laser)));
    let adrc_ideal = Metrics::of(&ideal);
    assert!(adrc.peak_body_displacement < 0.1 * pid.peak_body_displacement, "{adrc:?} vs {pid:?}");
    assert!(adrc.peak_voltage > adrc_ideal.peak_voltage, "quantisation costs voltage");
    assert!(adrc.peak_voltage <= 24.0 && pid.peak_voltage <= 24.0);
}
