use dbtd::model::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut p = Params::default();
    for kv in args.iter().skip(2) { let (k,v) = kv.split_once('=').unwrap(); p.set(k, v.parse().unwrap()).unwrap(); }
    let n: u64 = args[1].parse().unwrap();
    let mut m = Model::new(p).unwrap();
    let t = std::time::Instant::now();
    for _ in 0..n { m.step().unwrap(); }
    let el = t.elapsed().as_secs_f64();
    println!("{} steps {:.3} s  {:.1} ns/step  x={:.3e} mem={}", n, el, el*1e9/n as f64, m.state().kin.x, m.memory_bytes());
}
