//! The model's own work in one set+doStep+get, for callgrind to count: the loops of
//! `benches/c/call_cost.c` run natively on the library, each iteration through a never-inlined
//! function (the plant: set the voltage, one exact 1 ms step, read the body displacement; a
//! controller: set the measurement, advance the sampled loop 1 ms, read the voltage; the ISO 8608
//! road, class C at 20 m/s as the studies drive it: its height at the next 1 ms step, through
//! a `RoadCursor` as the FMU and the native loop read it, or as the direct sum of its 200
//! harmonics).
//! `benches/call_cost_split.sh` counts them and subtracts them from the FMUs' counts: what is
//! left is the FMI layer. Run directly (`cargo bench --bench model_cost -- plant 1000`) it only
//! prints a checksum.

use std::hint::black_box;
use std::process::ExitCode;

use vcm_adrc::adrc::{Adrc, AdrcParams};
use vcm_adrc::control::{Pid, PidParams};
use vcm_adrc::plant::{Plant, PlantInputs, PlantParams};
use vcm_adrc::road::{Iso8608, RandomRoad, RoadCursor, RoadProfile};
use vcm_adrc::sampling::SampledLoop;

const H: f64 = 1e-3;

#[inline(never)]
fn plant_iteration(plant: &mut Plant, inputs: &mut PlantInputs, voltage: f64) -> f64 {
    inputs.voltage = voltage;
    plant.step(inputs, H).expect("a finite step");
    plant.state().body_displacement
}

#[inline(never)]
fn pid_iteration(sampled: &mut SampledLoop<Pid>, t: f64, measured: f64) -> f64 {
    sampled.measurement = measured;
    sampled.advance(t, H).expect("a step");
    sampled.voltage()
}

#[inline(never)]
fn adrc_iteration(sampled: &mut SampledLoop<Adrc>, t: f64, measured: f64) -> f64 {
    sampled.measurement = measured;
    sampled.advance(t, H).expect("a step");
    sampled.voltage()
}

#[inline(never)]
fn road_iteration(cursor: &mut RoadCursor, t: f64) -> f64 {
    cursor.height(t)
}

#[inline(never)]
fn road_direct_iteration(road: &RandomRoad, t: f64) -> f64 {
    road.height(t)
}

/// The controllers' loop input, as call_cost.c's: a measurement rising to the 0.02 m reference.
fn measured(k: u32) -> f64 {
    0.02 * (1.0 - (-0.01 * f64::from(k)).exp())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let (Some(what), Some(n)) = (args.first(), args.get(1).and_then(|n| n.parse::<u32>().ok())) else {
        eprintln!("usage: model_cost plant|pid|adrc|road|road_direct ITERATIONS");
        return ExitCode::from(2);
    };
    let mut sum = 0.0;
    match what.as_str() {
        "plant" => {
            let mut plant = Plant::new(PlantParams::default()).expect("the paper's parameters");
            let mut inputs = PlantInputs { voltage: 0.0, road_height: 0.0 };
            for k in 0..n {
                sum += plant_iteration(&mut plant, &mut inputs, (0.01 * f64::from(k)).sin());
            }
        }
        "pid" => {
            let mut sampled = SampledLoop::<Pid>::new(H, 63.4);
            sampled.setpoint = 0.02;
            sampled
                .start(0.0, |limit, h| {
                    let gains = PidParams::try_from_continuous(
                        PidParams::PAPER_KP,
                        PidParams::PAPER_INTEGRAL_GAIN,
                        PidParams::PAPER_DERIVATIVE_GAIN,
                        h,
                    )?;
                    Pid::new(PidParams { voltage_limit: limit, ..gains })
                })
                .expect("the paper's gains");
            for k in 0..n {
                sum += pid_iteration(&mut sampled, f64::from(k) * H, measured(k));
            }
        }
        "adrc" => {
            let mut sampled = SampledLoop::<Adrc>::new(H, 24.0);
            sampled.setpoint = 0.02;
            sampled
                .start(0.0, |limit, h| {
                    Adrc::new(AdrcParams { voltage_limit: limit, ..AdrcParams::default().with_automatic_eso_gains(h) })
                })
                .expect("Table 3");
            for k in 0..n {
                sum += adrc_iteration(&mut sampled, f64::from(k) * H, measured(k));
            }
        }
        "road" | "road_direct" => {
            // The studies' random road (robustness.toml's iso_c): class C, 20 m/s, 200 harmonics.
            let road = RandomRoad::new(&Iso8608::default()).expect("the default road");
            let mut cursor = RoadCursor::new(RoadProfile::Random(road.clone()));
            for k in 0..n {
                let t = f64::from(k) * H;
                sum += match what.as_str() {
                    "road" => road_iteration(&mut cursor, t),
                    _ => road_direct_iteration(&road, t),
                };
            }
        }
        other => {
            eprintln!("model_cost: unknown loop {other}");
            return ExitCode::from(2);
        }
    }
    println!("{}", black_box(sum));
    ExitCode::SUCCESS
}
