use dbtd::model::*;
use dbtd::run::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rpm: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(40.0);
    let model = args.get(2).map(|s| s.as_str()).unwrap_or("dbtd");
    let dur: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(60.0);
    let mut p = Params::default();
    p.omega0 = rpm * RPM;
    if model == "rgd" { p.model = ModelKind::Rgd; }
    if model == "nolat" { p.lateral_cutting = false; }
    for kv in args.iter().skip(4) { let (k,v) = kv.split_once('=').unwrap(); p.set(k, v.parse().unwrap()).unwrap(); }
    let run = simulate(p, RunConfig::new(dur), None, |_| {}).unwrap();
    println!("{}", serde_json::to_string_pretty(&run.summary).unwrap());
}
