use dbtd::model::*;
fn main() {
    let mut p = Params::default(); p.c_contact = 1e6;
    let mut m = Model::new(p).unwrap();
    println!("{:?}", m.bit_rock().lateral().unwrap().index_stats());
    for chunk in 0..5 {
        let t = std::time::Instant::now();
        for _ in 0..10000 { m.step().unwrap(); }
        println!("chunk {chunk} {:.1} ns/step {:?} w={}", t.elapsed().as_secs_f64()*1e5, m.bit_rock().lateral().unwrap().index_stats(), m.state().kin.omega);
    }
}
