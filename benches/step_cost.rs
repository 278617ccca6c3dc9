//! What one sample costs: the plant's exact step (cached and fresh discretisation) against the
//! fine-RK4 reference it is tested with, each controller's sample, and a whole closed-loop run.
//! `cargo bench --bench step_cost`; compare ratios within one run, the machines are noisy.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use vcm_adrc::adrc::{Adrc, AdrcParams};
use vcm_adrc::control::{Controller, Pid, PidParams};
use vcm_adrc::ladrc::{Ladrc, LadrcParams};
use vcm_adrc::plant::{Plant, PlantInputs, PlantParams, PlantState, derivatives};
use vcm_adrc::simulate::{ControllerKind, Scenario, simulate};

const H: f64 = 1e-3;

fn plant(c: &mut Criterion) {
    let inputs = PlantInputs { voltage: 5.0, road_height: 0.01 };
    let mut group = c.benchmark_group("plant 1 ms step");
    group.bench_function("exact, cached discretisation", |b| {
        let mut plant = Plant::new(PlantParams::default()).unwrap();
        b.iter(|| plant.step(black_box(&inputs), black_box(H)).unwrap());
    });
    group.bench_function("exact, new step size every call (matrix exponential)", |b| {
        let mut plant = Plant::new(PlantParams::default()).unwrap();
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            // A different step each call defeats the cache.
            plant.step(black_box(&inputs), H * (1.0 + f64::from(k % 1000) * 1e-9)).unwrap()
        });
    });
    group.bench_function("RK4 with 500 sub-steps (the test reference)", |b| {
        let p = PlantParams::default();
        let mut s = PlantState::default();
        b.iter(|| {
            let dt = H / 500.0;
            for _ in 0..500 {
                let f = |s: &PlantState| derivatives(&p, s, &inputs).to_array();
                let add = |s: &PlantState, k: [f64; 5], a: f64| {
                    let x = s.to_array();
                    PlantState::from_array(core::array::from_fn(|i| x[i] + a * k[i]))
                };
                let k1 = f(&s);
                let k2 = f(&add(&s, k1, dt / 2.0));
                let k3 = f(&add(&s, k2, dt / 2.0));
                let k4 = f(&add(&s, k3, dt));
                let x = s.to_array();
                s = PlantState::from_array(core::array::from_fn(|i| {
                    x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                }));
            }
            black_box(&s);
        });
    });
    group.finish();
}

fn controllers(c: &mut Criterion) {
    let mut group = c.benchmark_group("controller sample");
    let mut adrc = Adrc::new(AdrcParams::default()).unwrap();
    group.bench_function("Han's ADRC", |b| b.iter(|| adrc.step(black_box(0.02), black_box(0.01), H)));
    let mut pid = Pid::new(PidParams::default()).unwrap();
    group.bench_function("PID", |b| b.iter(|| pid.step(black_box(0.02), black_box(0.01), H)));
    let mut ladrc = Ladrc::new(LadrcParams::default()).unwrap();
    group.bench_function("linear ADRC", |b| b.iter(|| ladrc.step(black_box(0.02), black_box(0.01), H)));
    group.finish();
}

fn closed_loop(c: &mut Criterion) {
    c.bench_function("closed loop, ADRC on the bump, 1 s (1001 samples)", |b| {
        b.iter(|| {
            let mut adrc = ControllerKind::Adrc.build(H, None).unwrap();
            simulate(&PlantParams::default(), adrc.as_mut(), &Scenario::bump(), H).unwrap()
        });
    });
}

criterion_group!(benches, plant, controllers, closed_loop);
criterion_main!(benches);
