//! The XML Schema value types SSP 1.0 uses for attributes: `xs:double`,
//! `xs:int`, `xs:boolean`, and the SSD/SSV `version` pattern. Each parser
//! accepts exactly the type's lexical space, after the whitespace collapse
//! these types prescribe (leading and trailing blanks do not count).

fn collapse(s: &str) -> &str {
    s.trim_matches(|c| matches!(c, ' ' | '\t' | '\r' | '\n'))
}

/// `xs:double`: `(+|-)? (digits (. digits?)? | . digits) ((e|E) (+|-)? digits)?`,
/// or `INF`, `+INF`, `-INF`, `NaN`.
pub fn parse_double(s: &str) -> Option<f64> {
    match collapse(s) {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        // Rust's parser reads every decimal form above exactly; it also takes
        // `inf`, `nan` and `infinity`, which the lexical check excludes.
        s if is_decimal_floating_point(s) => s.parse().ok(),
        _ => None,
    }
}

fn is_decimal_floating_point(s: &str) -> bool {
    let b = s.as_bytes();
    let mut i = 0;
    let digits_from = |mut i: usize| {
        while b.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        i
    };
    if matches!(b.first(), Some(b'+' | b'-')) {
        i += 1;
    }
    let integer_end = digits_from(i);
    let mut mantissa_digits = integer_end - i;
    i = integer_end;
    if b.get(i) == Some(&b'.') {
        let fraction_end = digits_from(i + 1);
        mantissa_digits += fraction_end - (i + 1);
        i = fraction_end;
    }
    if mantissa_digits == 0 {
        return false;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let exponent_end = digits_from(i);
        if exponent_end == i {
            return false;
        }
        i = exponent_end;
    }
    i == b.len()
}

/// Writes `x` so that [`parse_double`] reads back exactly `x`.
pub fn format_double(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "INF" } else { "-INF" }.into()
    } else {
        // Debug prints the shortest digits that read back to the same
        // double, with an exponent for very large or small magnitudes
        // (`1e-7`), always in xs:double's lexical space.
        format!("{x:?}")
    }
}

/// `xs:int`: `(+|-)? digits` within the 32-bit range (FMI 2.0's fmi2Integer).
pub fn parse_int(s: &str) -> Option<i32> {
    let s = collapse(s);
    let digits = s.strip_prefix(['+', '-']).unwrap_or(s);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse().ok()
}

/// `xs:boolean`: `true`, `false`, `1` or `0`.
pub fn parse_bool(s: &str) -> Option<bool> {
    match collapse(s) {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// The `version` pattern of the SSP 1.0 schemas, `1[.][0-9]+(-.*)?`: 1.0
/// and its pre-releases such as `1.0-beta2`.
pub fn is_ssp1_version(v: &str) -> bool {
    let Some(rest) = v.strip_prefix("1.") else {
        return false;
    };
    let minor_len = rest.bytes().take_while(u8::is_ascii_digit).count();
    minor_len > 0 && (rest.len() == minor_len || rest[minor_len..].starts_with('-'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubles_follow_the_xs_double_lexical_space() {
        let good: [(&str, f64); 11] = [
            ("1", 1.0),
            (" -1.5e3 ", -1500.0),
            (".5", 0.5),
            ("5.", 5.0),
            ("+0.25E-2", 0.0025),
            ("1e+2", 100.0),
            ("007", 7.0),
            ("INF", f64::INFINITY),
            ("+INF", f64::INFINITY),
            ("-INF", f64::NEG_INFINITY),
            ("-0", -0.0),
        ];
        for (text, value) in good {
            let parsed = parse_double(text).unwrap_or_else(|| panic!("{text:?} rejected"));
            assert_eq!(parsed.to_bits(), value.to_bits(), "{text:?}");
        }
        assert!(parse_double("NaN").unwrap().is_nan());
        for bad in [
            "", ".", "e5", "1e", "1e+", "inf", "nan", "Infinity", "0x10", "1,5", "1.2.3", "- 1",
            "1 2", "--1", "+",
        ] {
            assert_eq!(parse_double(bad), None, "{bad:?} accepted");
        }
    }

    #[test]
    fn formatted_doubles_read_back_exactly() {
        let values = [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            -2.5e-300,
            1.7976931348623157e308,
            5e-324,
            123456789.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for x in values {
            let text = format_double(x);
            assert!(
                is_decimal_floating_point(&text) || text.ends_with("INF"),
                "{text}"
            );
            assert_eq!(
                parse_double(&text).unwrap().to_bits(),
                x.to_bits(),
                "{text}"
            );
        }
        assert!(parse_double(&format_double(f64::NAN)).unwrap().is_nan());
    }

    #[test]
    fn ints_are_32_bit() {
        assert_eq!(parse_int(" +42 "), Some(42));
        assert_eq!(parse_int("-2147483648"), Some(i32::MIN));
        assert_eq!(parse_int("2147483647"), Some(i32::MAX));
        for bad in ["2147483648", "", "+", "1.0", "1e3", "0x1", "- 1", "++1"] {
            assert_eq!(parse_int(bad), None, "{bad:?} accepted");
        }
    }

    #[test]
    fn booleans_take_the_four_lexical_forms() {
        assert_eq!(parse_bool("true"), Some(true));
        assert_eq!(parse_bool(" 1"), Some(true));
        assert_eq!(parse_bool("false"), Some(false));
        assert_eq!(parse_bool("0 "), Some(false));
        for bad in ["True", "yes", "", "2"] {
            assert_eq!(parse_bool(bad), None, "{bad:?} accepted");
        }
    }

    #[test]
    fn versions_follow_the_ssp1_pattern() {
        for good in ["1.0", "1.0-beta2", "1.12"] {
            assert!(is_ssp1_version(good), "{good}");
        }
        for bad in ["2.0", "1", "1.", "1.0.1", "1.x", " 1.0", "Draft20180219"] {
            assert!(!is_ssp1_version(bad), "{bad}");
        }
    }
}
