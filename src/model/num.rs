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

#[cfg(test)]
mod tests {
    use super::Num;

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
