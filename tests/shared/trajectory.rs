//! The trajectory hash the recorded-trajectory tests compare (shared by `tests/hot_path.rs`
//! and `tests/blades.rs`; `benches/steps.rs` prints the same hash).

use dbtd::model::Model;

/// FNV-1a offset basis: the hash of a trajectory not yet stepped.
pub const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a over the bits of every kinematic variable after each of `steps` steps, continuing
/// from `hash`.
pub fn hash_steps(m: &mut Model, steps: u64, mut hash: u64) -> u64 {
    for _ in 0..steps {
        m.step().unwrap();
        let k = m.state().kin;
        for v in [k.x, k.y, k.z, k.theta, k.vx, k.vy, k.vz, k.omega] {
            hash = (hash ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3);
        }
    }
    hash
}
