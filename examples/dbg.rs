use dbtd::model::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut p = Params::default();
    for kv in args.iter().skip(2) { let (k,v) = kv.split_once('=').unwrap(); p.set(k, v.parse().unwrap()).unwrap(); }
    let every: u64 = args[1].parse().unwrap();
    let mut m = Model::new(p).unwrap();
    for i in 0..2_000_000u64 {
        if let Err(e) = m.step() { println!("{e}"); break; }
        if i % every == 0 {
            let o = m.outputs();
            println!("t={:.3} x={:.3e} y={:.3e} vx={:.3e} w={:.3} vz={:.3e} fx={:.3e} fy={:.3e} da={:.3e},{:.3e} dl={:.3e},{:.3e},{:.3e},{:.3e} ev={}", o.time, o.kin.x, o.kin.y, o.kin.vx, o.kin.omega, o.kin.vz, o.fx, o.fy, o.d_a[0], o.d_a[1], o.d_l[0], o.d_l[1], o.d_l[2], o.d_l[3], o.contact_events);
        }
    }
}
