//! Cost of the drill string per element, and the coupled string + bit-rock interaction's
//! real-time factor against the core's single element.
//!
//! `cargo bench --bench drill_string`
//!
//! Targets (printed beside the figures): the string costs at most
//! [`ELEMENT_TARGET_NS`] per element and sub-step from 10 elements on (so that up to about
//! 100 elements it costs less than the bit-rock interaction's few microseconds a step), and
//! the coupled 20-element string runs at least half as fast as the core's single element.

use dbtd::model::drill_string::{BitLoads, DrillString, Section, StringConfig};
use dbtd::model::{BitRock, Model, Params, RPM};
use std::time::Instant;

/// Most nanoseconds per element and sub-step.
const ELEMENT_TARGET_NS: f64 = 30.0;

fn realistic(n: u32, p: &Params) -> StringConfig {
    StringConfig::from_sections(
        p,
        vec![Section::drill_pipe(4000.0), Section::collars(200.0)],
        n,
    )
}

fn main() {
    let p = Params {
        omega0: 40.0 * RPM,
        ..Params::default()
    };
    println!("string alone, bit loads held (4000 m pipe + 200 m collars, dt = 0.2 ms):");
    println!(
        "{:>6} {:>9} {:>14} {:>16}  (target <= {ELEMENT_TARGET_NS} ns from n = 10)",
        "n", "substeps", "ns/step", "ns/element-step"
    );
    let loads = BitLoads {
        fz: 4e4,
        tb: 1200.0,
        ..BitLoads::default()
    };
    for n in [1, 10, 20, 50, 100, 200, 1000] {
        let mut s = DrillString::new(realistic(n, &p)).expect("string");
        let steps = (2_000_000 / n as usize).clamp(2_000, 200_000);
        let t0 = Instant::now();
        for _ in 0..steps {
            s.step(&loads).expect("step");
        }
        let ns = t0.elapsed().as_nanos() as f64 / steps as f64;
        let per = ns / (n as f64 * s.substeps() as f64);
        let verdict = match (n >= 10, per <= ELEMENT_TARGET_NS) {
            (false, _) => "",
            (true, true) => "  meets target",
            (true, false) => "  MISSES target",
        };
        println!("{n:6} {:9} {ns:14.0} {per:16.2}{verdict}", s.substeps());
    }
    println!("\ncoupled with the bit-rock law in Rust (10 s at 40 r/min), real-time factor:");
    let secs = 10.0;
    let mut m = Model::new(p).expect("model");
    let t0 = Instant::now();
    m.advance(secs).expect("run");
    let core = secs / t0.elapsed().as_secs_f64();
    println!("  core Model (one element):     {core:8.0}x");
    for n in [1, 20, 200] {
        let mut s = DrillString::new(if n == 1 {
            StringConfig::from_params(&p, 1)
        } else {
            realistic(n, &p)
        })
        .expect("string");
        let mut bit = BitRock::new(p, s.bit().theta, s.bit().z);
        let mut contact = bit.evaluate(&s.bit());
        let steps = (secs / p.dt).round() as usize;
        let t0 = Instant::now();
        for _ in 0..steps {
            let (f, t) = s.bit_drive();
            let k0 = s.bit();
            let l = contact.resolve(k0.omega, k0.vz, f, t);
            s.step(&l.into()).expect("step");
            let k1 = s.bit();
            contact = bit.commit(&k0, &k1, &contact).expect("commit");
        }
        let rtf = secs / t0.elapsed().as_secs_f64();
        let target = if n == 20 {
            format!(
                "  (target >= {:.0}x, half the core's: {})",
                0.5 * core,
                if rtf >= 0.5 * core { "met" } else { "MISSED" }
            )
        } else {
            String::new()
        };
        println!("  string n = {n:3} + BitRock:      {rtf:8.0}x{target}");
    }
}
