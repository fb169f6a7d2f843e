//! Foreign text in messages. An error may quote what a file says, so that the
//! user can find it, but a file from elsewhere decides how long that text is:
//! [`excerpt`] keeps a quotation to a line, with a note of its full length,
//! and shows invisible and control characters (a byte order mark, a NUL, a
//! terminal escape) as escapes; [`bounded`] keeps a whole message readable,
//! a long path in it shortened so that the reason after it shows; and
//! [`number`] spells a number as briefly as it reads back.

use std::borrow::Cow;
use std::fmt::Write;

/// The most characters of foreign text one quotation shows.
pub const MAX_QUOTED_CHARS: usize = 120;

/// The most bytes of a whole message [`bounded`] keeps.
pub const MAX_MESSAGE_BYTES: usize = 16 * 1024;

/// The most bytes of one word (a run without blanks: a path, mostly) that
/// [`bounded`] keeps whole; a longer one keeps its first and last
/// [`WORD_END_BYTES`].
pub const MAX_WORD_BYTES: usize = 400;

/// The bytes [`bounded`] keeps at each end of a long word.
pub const WORD_END_BYTES: usize = 120;

/// `x` as a message spells it: the shortest digits that read back as `x`,
/// without an exponent between 1e-5 and 1e16 (`20`, `0.5`), with one
/// beyond (`1e300`, `2.5e-300`), so that no number takes hundreds of digits.
pub fn number(x: f64) -> String {
    let magnitude = x.abs();
    if magnitude == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&magnitude) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Characters shown as escapes: control characters, and the format
/// characters that print as nothing or reorder the text around them.
fn is_invisible(c: char) -> bool {
    c.is_control()
        || matches!(c,
            '\u{ad}' | '\u{200b}'..='\u{200f}' | '\u{2028}'..='\u{202e}'
            | '\u{2060}'..='\u{2064}' | '\u{feff}')
}

/// `text` as a message may quote it: whole when it has at most
/// [`MAX_QUOTED_CHARS`] characters, else its first ones, an ellipsis and its
/// length; invisible characters written as `\u{feff}`.
pub fn excerpt(text: &str) -> Cow<'_, str> {
    let short = text.chars().nth(MAX_QUOTED_CHARS).is_none();
    if short && !text.chars().any(is_invisible) {
        return Cow::Borrowed(text);
    }
    let mut quoted = String::new();
    for c in text.chars().take(MAX_QUOTED_CHARS) {
        if is_invisible(c) {
            let _ = write!(quoted, "\\u{{{:x}}}", u32::from(c));
        } else {
            quoted.push(c);
        }
    }
    if !short {
        let _ = write!(quoted, "… ({} bytes in all)", text.len());
    }
    Cow::Owned(quoted)
}

/// `message` with each word longer than [`MAX_WORD_BYTES`] (a path of
/// thousands of characters) cut to its ends around a note of its length;
/// then whole when it has at most [`MAX_MESSAGE_BYTES`] bytes, else its
/// beginning and its end around a note of how much is left out: the
/// beginning says what failed, the end usually the rule.
pub fn bounded(message: &str) -> Cow<'_, str> {
    match short_words(message) {
        Cow::Borrowed(message) => at_most_a_message(message),
        Cow::Owned(message) => Cow::Owned(at_most_a_message(&message).into_owned()),
    }
}

/// `message` whole when it has at most [`MAX_MESSAGE_BYTES`] bytes, else its
/// beginning and its end around a note of how much is left out (what
/// [`bounded`] does after it cuts long words).
pub fn at_most_a_message(message: &str) -> Cow<'_, str> {
    if message.len() <= MAX_MESSAGE_BYTES {
        return Cow::Borrowed(message);
    }
    let half = MAX_MESSAGE_BYTES / 2;
    let head_end = floor_char_boundary(message, half);
    let tail_start = floor_char_boundary(message, message.len() - half);
    Cow::Owned(format!(
        "{} […{} of {} bytes left out…] {}",
        &message[..head_end],
        tail_start - head_end,
        message.len(),
        &message[tail_start..]
    ))
}

/// `message` with its long words cut (see [`bounded`]).
fn short_words(message: &str) -> Cow<'_, str> {
    let long = |word: &&str| word.len() > MAX_WORD_BYTES;
    if !message.split_whitespace().any(|w| long(&w)) {
        return Cow::Borrowed(message);
    }
    let mut out = String::with_capacity(MAX_MESSAGE_BYTES);
    let mut rest = message;
    while let Some(start) = rest.find(|c: char| !c.is_whitespace()) {
        out.push_str(&rest[..start]);
        rest = &rest[start..];
        let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
        let word = &rest[..end];
        if word.len() > MAX_WORD_BYTES {
            let head = floor_char_boundary(word, WORD_END_BYTES);
            let tail = floor_char_boundary(word, word.len() - WORD_END_BYTES);
            let _ = write!(
                out,
                "{}…[{} of {} bytes]…{}",
                &word[..head],
                tail - head,
                word.len(),
                &word[tail..]
            );
        } else {
            out.push_str(word);
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    Cow::Owned(out)
}

/// The largest char boundary of `s` at or before `i`.
fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_text_is_quoted_whole() {
        assert!(matches!(excerpt("ctrl.u[3]"), Cow::Borrowed("ctrl.u[3]")));
        let exactly = "ü".repeat(MAX_QUOTED_CHARS);
        assert_eq!(excerpt(&exactly), exactly);
    }

    #[test]
    fn long_text_is_cut_with_its_length() {
        let long = "x".repeat(50 << 20);
        let quoted = excerpt(&long);
        assert_eq!(
            quoted,
            format!("{}… (52428800 bytes in all)", "x".repeat(MAX_QUOTED_CHARS))
        );
        // Characters, not bytes: a multi-byte character is never split.
        let wide = "é".repeat(500);
        assert!(excerpt(&wide).starts_with(&"é".repeat(MAX_QUOTED_CHARS)));
        assert!(excerpt(&wide).ends_with("(1000 bytes in all)"));
    }

    #[test]
    fn invisible_characters_are_escaped() {
        assert_eq!(excerpt("\u{feff}time"), "\\u{feff}time");
        assert_eq!(excerpt("a\0b\x1b[2J"), "a\\u{0}b\\u{1b}[2J");
        assert_eq!(excerpt("tab\there"), "tab\\u{9}here");
    }

    #[test]
    fn long_messages_keep_their_beginning_and_end() {
        let message = format!("head {} tail: the rule", "é ".repeat(MAX_MESSAGE_BYTES));
        let kept = bounded(&message);
        assert!(kept.len() < MAX_MESSAGE_BYTES + 100, "{}", kept.len());
        assert!(kept.starts_with("head "));
        assert!(kept.ends_with("tail: the rule"));
        assert!(
            kept.contains(&format!("of {} bytes left out", message.len())),
            "{kept}"
        );
        assert!(matches!(bounded("short"), Cow::Borrowed("short")));
    }

    #[test]
    fn a_long_path_keeps_its_ends_and_the_reason_after_it() {
        let path = format!("/tmp/{}/r.csv", "d".repeat(10_000));
        let message = format!("writing {path}: No space left on device (os error 28)");
        let kept = bounded(&message);
        assert!(kept.len() < 400, "{}", kept.len());
        assert!(kept.starts_with("writing /tmp/ddd"), "{kept}");
        assert!(
            kept.ends_with("ddd/r.csv: No space left on device (os error 28)"),
            "{kept}"
        );
        assert!(kept.contains("[9772 of 10012 bytes]"), "{kept}");
        // Blanks between words are kept as they were.
        assert_eq!(bounded("a  b\n c"), "a  b\n c");
    }

    #[test]
    fn numbers_read_back_and_never_take_hundreds_of_digits() {
        for (x, spelled) in [
            (20.0, "20"),
            (0.5, "0.5"),
            (-1.088, "-1.088"),
            (1e300, "1e300"),
            (-2.5e-300, "-2.5e-300"),
            (1e16, "1e16"),
            (9.5e15, "9500000000000000"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(number(x), spelled);
            if x.is_finite() {
                assert_eq!(number(x).parse::<f64>().unwrap(), x);
            }
        }
    }
}
