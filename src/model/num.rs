//! A double as messages print it: as `{}` does (the shortest decimal that reads back the
//! same) between 1e-5 and 1e16 in magnitude, and in exponent form beyond, where `{}`
//! would spell out hundreds of digits (`1e300` is a 1 and 300 zeros).

use std::fmt;

/// `x` for a message ([`fmt::Display`] as the module says; a precision, as in `{:.3}`,
/// applies to either form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let plain = !x.is_finite() || x == 0.0 || (1e-5..1e16).contains(&x.abs());
        match (plain, f.precision()) {
            (true, None) => write!(f, "{x}"),
            (true, Some(p)) => write!(f, "{x:.p$}"),
            (false, None) => write!(f, "{x:e}"),
            (false, Some(p)) => write!(f, "{x:.p$e}"),
        }
    }
}

/// A number as people read it: at most 5 significant digits, no trailing zeros, no
/// exponent between 1e-4 and 1e9 (for figures a message derives, where [`Num`]'s every
/// digit would only distract).
pub fn short(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-4..1e9).contains(&a) {
        let s = format!("{v:.4e}");
        let (m, e) = s.split_once('e').expect("exponent form");
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let digits = (4 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::{Num, short};

    #[test]
    fn short_numbers() {
        assert_eq!(short(119.99646089356543), "120");
        assert_eq!(short(12.566370614359172), "12.566");
        assert_eq!(short(120.0), "120");
        assert_eq!(short(0.6000000000000001), "0.6");
        assert_eq!(short(50000.0), "50000");
        assert_eq!(short(2e-4), "0.0002");
        assert_eq!(short(1e9), "1e9");
        assert_eq!(short(-5.0), "-5");
    }

    #[test]
    fn plain_in_the_middle_exponent_beyond() {
        let s = |x: f64| Num(x).to_string();
        assert_eq!(s(0.0002), "0.0002");
        assert_eq!(s(-12.5), "-12.5");
        assert_eq!(s(0.0), "0");
        assert_eq!(s(1e15), "1000000000000000");
        assert_eq!(s(1e16), "1e16");
        assert_eq!(s(-1.2171128609113042e280), "-1.2171128609113042e280");
        assert_eq!(s(f64::MAX), "1.7976931348623157e308");
        assert_eq!(s(5e-324), "5e-324");
        assert_eq!(s(1e-6), "1e-6");
        assert_eq!(s(f64::NAN), "NaN");
        assert_eq!(s(f64::NEG_INFINITY), "-inf");
        assert_eq!(format!("{:.3}", Num(1.23456)), "1.235");
        assert_eq!(format!("{:.3}", Num(1e300)), "1.000e300");
        // Every form reads back as the same double.
        for x in [1e16, -1.2171128609113042e280, 5e-324, 0.1, 123.456] {
            assert_eq!(s(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }
}
