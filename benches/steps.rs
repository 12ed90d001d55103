//! Steps one case and prints a hash of its trajectory: the target of instruction counts
//! (`valgrind --tool=callgrind`) and of bitwise comparisons between builds.
//!
//! `cargo bench --bench steps -- [dbtd|rgd] [r/min] [seconds] [s] [centred]`
//! (defaults: dbtd 120 3 12). The hash (FNV-1a over the bits of every state variable
//! after every step) is the same for two builds exactly when their trajectories are.

use dbtd::model::{Model, ModelKind, Params, RPM};

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let model = match args.first().map(String::as_str) {
        Some("rgd") => ModelKind::Rgd,
        _ => ModelKind::Dbtd,
    };
    let num = |i: usize, d: f64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (rpm, seconds, s) = (num(1, 120.0), num(2, 3.0), num(3, 12.0) as u32);
    let mut p = Params {
        model,
        omega0: rpm * RPM,
        regen_order: s,
        ..Params::default()
    };
    if args.iter().any(|a| a == "centred") {
        (p.x0, p.y0) = (0.0, 0.0);
    }
    let mut m = Model::new(p).unwrap();
    let steps = (seconds / p.dt).round() as u64;
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for _ in 0..steps {
        m.step().unwrap();
        let k = m.state().kin;
        for v in [k.x, k.y, k.z, k.theta, k.vx, k.vy, k.vz, k.omega] {
            hash = (hash ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3);
        }
    }
    println!("{model:?} {rpm} r/min {seconds} s s={s}: {steps} steps, trajectory hash {hash:016x}");
}
