//! The index-range shorthand of connector names: a name may carry one range
//! `[a..b]` (decimal, a <= b), standing for the b - a + 1 names with `[a]`,
//! `[a+1]`, ..., `[b]` in its place, e.g. `ctrl.u[0..32]` for `ctrl.u[0]` ...
//! `ctrl.u[32]`. Names without a range stand for themselves.

/// The most names one range may stand for, so that a typo such as
/// `[0..3000000000]` is an error rather than an exhausted memory.
pub const MAX_RANGE_LEN: u64 = 100_000;

/// The most connectors the components of one system may declare, and the
/// most connections it may have, once index ranges are expanded: ten full
/// ranges, far beyond the systems in use, and a bound on what a small file
/// can make the reader build.
pub const MAX_EXPANDED: u64 = 1_000_000;

/// A name whose index range breaks a rule.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RangeError {
    pub name: String,
    /// What is wrong with it, e.g. "a name may carry only one index range".
    pub rule: String,
}

impl std::fmt::Display for RangeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}`: {}", crate::text::excerpt(&self.name), self.rule)
    }
}

impl std::error::Error for RangeError {}

/// A range found in a name: the bytes `[a..b]` span `start..end`.
#[derive(Debug, PartialEq)]
struct Range {
    start: usize,
    end: usize,
    first: u64,
    last: u64,
}

/// The range of `name`, if it has one. A bracket pair whose content holds
/// `..` is meant as a range and must be a valid one; FMI names never hold
/// `..` inside brackets otherwise.
fn find_range(name: &str) -> Result<Option<Range>, RangeError> {
    let fail = |rule: String| RangeError {
        name: name.to_owned(),
        rule,
    };
    let mut found: Option<Range> = None;
    let mut from = 0;
    while let Some(open) = name[from..].find('[').map(|i| from + i) {
        let Some(close) = name[open..].find(']').map(|i| open + i) else {
            break;
        };
        from = close + 1;
        let inside = &name[open + 1..close];
        let Some((a, b)) = inside.split_once("..") else {
            continue;
        };
        let inside = crate::text::excerpt(inside);
        let bound = |s: &str| -> Result<u64, RangeError> {
            if s.is_empty() || !s.bytes().all(|c| c.is_ascii_digit()) {
                return Err(fail(format!(
                    "`[{inside}]` is not an index range `[a..b]` of two decimal indices"
                )));
            }
            s.parse()
                .map_err(|_| fail(format!("index `{}` is too large", crate::text::excerpt(s))))
        };
        let (first, last) = (bound(a)?, bound(b)?);
        if first > last {
            return Err(fail(format!(
                "the range `[{inside}]` is empty (its first index exceeds its last)"
            )));
        }
        if last - first >= MAX_RANGE_LEN {
            return Err(fail(format!(
                "the range `[{inside}]` stands for more than {MAX_RANGE_LEN} names"
            )));
        }
        if found.is_some() {
            return Err(fail(
                "a name may carry only one index range `[a..b]`".into(),
            ));
        }
        found = Some(Range {
            start: open,
            end: close + 1,
            first,
            last,
        });
    }
    Ok(found)
}

/// How many names `name` stands for, found without making them.
pub fn count(name: &str) -> Result<u64, RangeError> {
    Ok(find_range(name)?.map_or(1, |range| range.last - range.first + 1))
}

/// The names `name` stands for, in increasing index order.
pub fn expand(name: &str) -> Result<Vec<String>, RangeError> {
    Ok(match find_range(name)? {
        None => vec![name.to_owned()],
        Some(range) => {
            let (prefix, suffix) = (&name[..range.start], &name[range.end..]);
            (range.first..=range.last)
                .map(|i| format!("{prefix}[{i}]{suffix}"))
                .collect()
        }
    })
}

/// Whether `name` carries an index range (an error if it carries a malformed one).
pub fn has_range(name: &str) -> Result<bool, RangeError> {
    Ok(find_range(name)?.is_some())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_names_stand_for_themselves() {
        for name in [
            "u",
            "ctrl.u[3]",
            "a[1,2]",
            "der(x)",
            "x..y",
            "open[",
            "a[b]c",
        ] {
            assert_eq!(expand(name).unwrap(), [name], "{name}");
            assert!(!has_range(name).unwrap());
        }
    }

    #[test]
    fn a_range_stands_for_one_name_per_index() {
        assert_eq!(
            expand("ctrl.u[0..3]").unwrap(),
            ["ctrl.u[0]", "ctrl.u[1]", "ctrl.u[2]", "ctrl.u[3]"]
        );
        assert_eq!(expand("a[2..2].b").unwrap(), ["a[2].b"]);
        for name in ["ctrl.u[0..3]", "a[2..2].b", "u", "u[7]"] {
            assert_eq!(count(name).unwrap(), expand(name).unwrap().len() as u64);
        }
        assert_eq!(expand("m[1][5..6]").unwrap(), ["m[1][5]", "m[1][6]"]);
        assert!(has_range("in.x[0..32]").unwrap());
        // 33 names, as a packet of these FMUs has: each index once, in order.
        let names = expand("in.x[0..32]").unwrap();
        let expected: Vec<String> = (0..33).map(|i| format!("in.x[{i}]")).collect();
        assert_eq!(names, expected);
    }

    #[test]
    fn malformed_ranges_are_errors() {
        let cases = [
            ("u[3..1]", "is empty"),
            ("u[0..a]", "not an index range"),
            ("u[..3]", "not an index range"),
            ("u[-1..3]", "not an index range"),
            ("u[0..1][2..3]", "only one index range"),
            ("u[0..99999999999999999999]", "too large"),
            ("u[0..100000]", "more than 100000"),
        ];
        for (name, message) in cases {
            let error = expand(name).unwrap_err();
            assert!(error.rule.contains(message), "{name}: {error}");
            assert_eq!(error.name, name);
            assert!(
                error.to_string().starts_with(&format!("`{name}`: ")),
                "{error}"
            );
        }
        assert_eq!(expand("u[0..99999]").unwrap().len(), 100_000);
    }
}
