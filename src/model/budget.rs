//! Memory budget: the bytes a parameter set makes one model hold, estimated before
//! anything is allocated, and the limit validation enforces.
//!
//! The history buffers grow with `angular_nodes` (nodes per revolution), `n_blades` and
//! `regen_order` (s, lateral passes kept): the axial profile holds one height per node,
//! the RGD delay line two blade spacings of nodes, and the lateral history
//! `s + 1.5` blade spacings of nodes with a centre and, per blade, a pull-back, the tips
//! of every lateral node, and per bin of the sampled wall about `N (s / N + 3) + N + 4`
//! deposit slots rounded up to a power of two ([`super::lateral::LateralHistory::bytes_for`]).
//!
//! The limit, [`MEMORY_LIMIT`] = 1 GiB per model, is about 150 times what the paper's
//! configuration needs (about 7 MB: 4 blades, s = 12, 7200 nodes) and 10 times the
//! largest documented case, yet small enough that an importer can hold the model, a
//! saved FMU state of it (a full copy) and its own data on an ordinary machine: a
//! co-simulation unit must not be able to take its host's memory.

use super::params::{ModelKind, ParamError, Params};

/// Largest memory one model may need, bytes (1 GiB).
pub const MEMORY_LIMIT: u64 = 1 << 30;

/// Estimated bytes held by the history buffers (and their derived index) of a model with
/// parameters `p`. Uses only `n_blades`, `blade_angles_deg`, `regen_order`,
/// `angular_nodes`, `model` and `lateral_cutting`, computed in u128 so that no value overflows.
pub fn history_bytes(p: &Params) -> u128 {
    let n = p.n_blades.max(1) as u128;
    let per_rev = p.angular_nodes as u128;
    let per_blade = (per_rev / n).max(1);
    let s = p.regen_order as u128;
    // Largest leading gap and largest lateral window end, nodes ([`super::blades`]).
    let layout = super::blades::BladeLayout::of(p);
    let (max_gap, lag_max) = if layout.is_equal() {
        (per_blade, s * per_blade + per_blade / 2)
    } else {
        let lag_max = layout.lag_bounds(p.regen_order).1;
        (layout.max_gap_nodes() as u128, lag_max.max(0) as u128)
    };
    match p.model {
        ModelKind::Rgd => (max_gap + per_blade + 8) * 8,
        ModelKind::Dbtd => {
            let profile = per_rev * 8;
            if !p.lateral_cutting {
                return profile;
            }
            let lateral = super::lateral::LateralHistory::bytes_for(per_rev, n, lag_max, per_blade);
            profile + lateral
        }
    }
}

/// Refuses parameters whose histories would need more than [`MEMORY_LIMIT`].
pub fn check(p: &Params) -> Result<(), ParamError> {
    let bytes = history_bytes(p);
    if bytes > MEMORY_LIMIT as u128 {
        return Err(ParamError::MemoryBudget {
            bytes: bytes.min(u64::MAX as u128) as u64,
            limit: MEMORY_LIMIT,
            n_blades: p.n_blades,
            regen_order: p.regen_order,
            angular_nodes: p.angular_nodes,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;

    #[test]
    fn the_estimate_covers_what_a_model_holds() {
        for (n, s, nodes) in [(4, 12, 7200), (1, 1, 720), (16, 40, 11520), (3, 200, 3600)] {
            for (model, lateral) in [
                (ModelKind::Dbtd, true),
                (ModelKind::Dbtd, false),
                (ModelKind::Rgd, false),
            ] {
                let p = Params {
                    n_blades: n,
                    regen_order: s,
                    angular_nodes: nodes,
                    model,
                    lateral_cutting: lateral,
                    ..Params::default()
                };
                let held = Model::new(p).unwrap().bit_rock().memory_bytes() as u128;
                let est = history_bytes(&p);
                assert!(
                    est >= held && est <= 3 * held + 1024,
                    "{n} {s} {nodes} {model:?} {lateral}: estimate {est}, held {held}"
                );
            }
        }
    }

    #[test]
    fn the_issue_case_is_refused_with_its_parameters_named() {
        let p = Params {
            n_blades: 1,
            regen_order: 1000,
            angular_nodes: 1_000_000,
            ..Params::default()
        };
        let e = check(&p).unwrap_err();
        let text = e.to_string();
        for part in [
            "n_blades = 1",
            "regen_order = 1000",
            "angular_nodes = 1000000",
            "GiB",
        ] {
            assert!(text.contains(part), "{text}");
        }
        assert!(check(&Params::default()).is_ok());
    }
}
