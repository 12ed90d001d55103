//! Parameter validation: every refusal names the parameter and the value.

use dbtd::model::{PARAMETERS, ParamError, ParamKind, Params};

#[test]
fn defaults_are_valid_and_match_appendix_b() {
    let p = Params::default();
    p.validate().unwrap();
    assert_eq!(
        (p.m, p.j, p.k_a, p.k_b, p.k_t),
        (4.2e4, 184.0, 6.2e5, 2.6e5, 690.0)
    );
    assert_eq!(
        (p.c_a, p.c_b, p.c_t, p.r, p.b),
        (4.9e3, 3.2e3, 8.74, 0.108, 0.1)
    );
    assert_eq!(
        (p.eps, p.sigma, p.zeta, p.mu, p.gamma, p.kappa),
        (30e6, 30e6, 0.6, 0.6, 1.0, 14.0)
    );
    assert_eq!((p.l_am, p.l_lm, p.d_ac, p.d_lc), (1.2e-3, 2e-3, 8e-3, 2e-3));
    assert_eq!((p.n_blades, p.regen_order, p.dt, p.w0), (4, 12, 2e-4, 50e3));
}

#[test]
fn every_parameter_refuses_non_finite_values() {
    for info in PARAMETERS {
        let mut p = Params::default();
        let err = p.set(info.name, f64::NAN).unwrap_err();
        assert!(
            matches!(err, ParamError::NotFinite { name, value } if name == info.name && value.is_nan())
        );
        assert!(err.to_string().contains(info.name));
        // Writing the field directly is caught by validate().
        if info.kind == ParamKind::Real {
            (info.set)(&mut p, f64::INFINITY);
            let err = p.validate().unwrap_err();
            assert!(
                matches!(err, ParamError::NotFinite { name, .. } if name == info.name),
                "{err}"
            );
        }
    }
}

#[test]
fn non_positive_masses_stiffnesses_and_geometry_are_refused() {
    for name in [
        "m", "j", "k_a", "k_b", "k_t", "r", "b", "eps", "sigma", "kappa", "l_am", "l_lm", "d_ac",
        "d_lc", "k_p", "dt",
    ] {
        for value in [0.0, -1.0] {
            let mut p = Params::default();
            p.set(name, value).unwrap();
            let err = p.validate().unwrap_err();
            assert_eq!(err, ParamError::NotPositive { name, value }, "{name}");
            assert!(err.to_string().contains(name) && err.to_string().contains(&value.to_string()));
        }
    }
    for name in [
        "c_a",
        "c_b",
        "c_t",
        "zeta",
        "mu",
        "gamma",
        "c_contact",
        "v0",
        "w0",
    ] {
        let mut p = Params::default();
        p.set(name, -0.5).unwrap();
        assert_eq!(
            p.validate().unwrap_err(),
            ParamError::Negative { name, value: -0.5 }
        );
    }
}

#[test]
fn counts_and_switches_are_checked() {
    for (n, ok) in [(0, false), (1, true), (4, true), (16, true), (17, false)] {
        let nodes = if ok { 720 * n } else { 7200 };
        let p = Params {
            n_blades: n,
            angular_nodes: nodes,
            ..Params::default()
        };
        let r = p.validate();
        assert_eq!(r.is_ok(), ok, "n_blades = {n}: {r:?}");
        if !ok {
            assert!(matches!(
                r.unwrap_err(),
                ParamError::OutOfRange {
                    name: "n_blades",
                    ..
                }
            ));
        }
    }
    let p = Params {
        regen_order: 0,
        ..Params::default()
    };
    assert!(
        matches!(p.validate().unwrap_err(), ParamError::OutOfRange { name: "regen_order", value, .. } if value == 0.0)
    );
    let p = Params {
        n_blades: 7,
        ..Params::default()
    };
    assert!(matches!(
        p.validate().unwrap_err(),
        ParamError::NotMultipleOfBlades {
            name: "angular_nodes",
            n_blades: 7,
            ..
        }
    ));
    let p = Params {
        x0: 5e-3,
        ..Params::default()
    };
    assert!(matches!(
        p.validate().unwrap_err(),
        ParamError::OutOfRange { name: "x0", .. }
    ));
    let p = Params {
        dt: 0.5,
        ..Params::default()
    };
    assert!(matches!(
        p.validate().unwrap_err(),
        ParamError::OutOfRange { name: "dt", .. }
    ));
    let mut p = Params::default();
    assert!(matches!(
        p.set("n_blades", 2.5).unwrap_err(),
        ParamError::NotInteger {
            name: "n_blades",
            ..
        }
    ));
    assert!(matches!(
        p.set("lateral_cutting", 2.0).unwrap_err(),
        ParamError::NotInteger { .. }
    ));
    assert!(matches!(
        p.set("model", 3.0).unwrap_err(),
        ParamError::OutOfRange { name: "model", .. }
    ));
    assert_eq!(
        p.set("no_such", 1.0).unwrap_err(),
        ParamError::UnknownName("no_such".into())
    );
    assert!(p.get("no_such").is_err());
    p.set("model", 1.0).unwrap();
    assert_eq!(p.get("model").unwrap(), 1.0);
}

#[test]
fn parameter_names_are_unique_and_round_trip() {
    let mut seen = std::collections::HashSet::new();
    for info in PARAMETERS {
        assert!(seen.insert(info.name), "duplicate {}", info.name);
        let mut p = Params::default();
        let v = (info.get)(&p);
        p.set(info.name, v).unwrap();
        assert_eq!(p.get(info.name).unwrap(), v);
        assert!(!info.unit.is_empty() && !info.description.is_empty());
    }
}
