//! The one XML reader of the harness: a small element tree read with
//! quick-xml's namespace-aware reader, for both the model descriptions and
//! the SSP files. Every element and attribute remembers its line, so every
//! error can name it.
//!
//! Lines are counted as the reader goes (no table of line starts is kept),
//! the tree is at most [`MAX_DEPTH`] elements deep, at most
//! [`MAX_TREE_BYTES`] large and at most [`TREE_BYTES_PER_TEXT_BYTE`] times
//! the text read so far, and every quotation in an error is shortened, so a
//! small file cannot make the reader use much more memory or time than a
//! small multiple of its text.

use crate::text::excerpt;
use quick_xml::NsReader;
use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use std::collections::HashSet;
use std::sync::Arc;

/// The deepest nesting read: far beyond any model description or SSD.
pub const MAX_DEPTH: usize = 256;

/// The most memory the element tree of one document may take, as
/// [`Element::cost`] and [`Attribute::cost`] estimate it: 2 GiB, several
/// times the tree of the largest model descriptions in use (a few hundred
/// MB of text with a million variables), and a bound on what a document of
/// tiny elements can make of a compressed FMU.
pub const MAX_TREE_BYTES: usize = 2 << 30;

/// The most memory the element tree may take per byte of the text read so
/// far, beyond [`TREE_SLACK_BYTES`]: real documents take 4.6 to 6.3 times
/// their text (the committed model descriptions and the scenarios' SSDs),
/// a model structure of short `<Unknown>` elements about 15 times; a
/// document of tiny elements (`<a/>`, 50 times) is refused early, so memory
/// stays within a small multiple of the text, not of [`MAX_TREE_BYTES`].
pub const TREE_BYTES_PER_TEXT_BYTE: usize = 16;

/// The tree a document may take whatever its text.
pub const TREE_SLACK_BYTES: usize = 4 << 20;

/// What one heap allocation costs beyond its bytes.
const ALLOCATION: usize = 16;

/// A name of the document (a namespace, an element's or an attribute's):
/// each distinct one is stored once and shared by every element that has it.
pub type Name = Arc<str>;

/// One element of the document.
#[derive(Debug)]
pub struct Element {
    /// Namespace URI; empty when the name is in no namespace.
    pub ns: Name,
    /// The local part of the name, e.g. `Component`.
    pub local: Name,
    /// The name as written, e.g. `ssd:Component`: error messages show this.
    pub qname: Name,
    /// The attributes without a prefix, in document order, with their values
    /// normalised as XML prescribes (entities replaced, tabs and line breaks
    /// turned into spaces). Prefixed ones (`xsi:schemaLocation`, tool
    /// extensions) belong to other vocabularies and are not kept, nor are
    /// namespace declarations.
    pub attributes: Vec<Attribute>,
    pub children: Vec<Element>,
    /// Line (from 1) of the element's `<`.
    pub line: usize,
    /// Line of the element's first character data other than whitespace.
    pub text_line: Option<usize>,
}

#[derive(Debug, PartialEq)]
pub struct Attribute {
    pub name: Name,
    pub value: String,
    /// The line its name stands on (a tag may span lines).
    pub line: usize,
}

impl Attribute {
    /// The bytes it takes (its name is shared, see [`Names`]).
    fn cost(&self) -> usize {
        std::mem::size_of::<Attribute>() + self.value.len() + ALLOCATION
    }
}

impl Element {
    /// The bytes the element takes without its attributes and children
    /// (its names are shared, see [`Names`]).
    fn cost(&self) -> usize {
        std::mem::size_of::<Element>()
    }

    /// The value of the unprefixed attribute `name`.
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|a| &*a.name == name)
            .map(|a| a.value.as_str())
    }

    /// The line of attribute `name`, or of the element when it has none.
    pub fn line_of(&self, name: &str) -> usize {
        self.attributes
            .iter()
            .find(|a| &*a.name == name)
            .map_or(self.line, |a| a.line)
    }
}

/// The names of one document, each stored once.
#[derive(Default)]
struct Names {
    known: HashSet<Name>,
    /// What the distinct names take.
    bytes: usize,
}

impl Names {
    /// The shared copy of `name`.
    fn get(&mut self, name: &str) -> Name {
        if let Some(known) = self.known.get(name) {
            return Arc::clone(known);
        }
        let new: Name = Arc::from(name);
        self.bytes += name.len() + 2 * ALLOCATION;
        self.known.insert(Arc::clone(&new));
        new
    }
}

/// A document that is not well-formed XML, or not UTF-8 XML without a DTD.
#[derive(Debug, PartialEq)]
pub struct XmlError {
    pub line: usize,
    /// The element at fault, or the innermost open one.
    pub element: Option<String>,
    pub message: String,
}

/// Line numbers of byte offsets, counted forward as the reader advances.
struct LineCounter<'t> {
    text: &'t [u8],
    offset: usize,
    line: usize,
}

impl<'t> LineCounter<'t> {
    fn new(text: &'t str) -> Self {
        LineCounter {
            text: text.as_bytes(),
            offset: 0,
            line: 1,
        }
    }

    /// The line (from 1) holding byte `offset`: one more than the number of
    /// line feeds before it. Offsets come in increasing order but for an
    /// error's, which may lie behind and is counted from the start.
    fn line(&mut self, offset: u64) -> usize {
        let offset = usize::try_from(offset)
            .unwrap_or(usize::MAX)
            .min(self.text.len());
        if offset < self.offset {
            return 1 + newlines(&self.text[..offset]);
        }
        self.line += newlines(&self.text[self.offset..offset]);
        self.offset = offset;
        self.line
    }
}

fn newlines(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count()
}

/// Where attribute `name=` stands in `source`, the rest of a tag's text
/// after the attributes before it, so a tag spread over lines gives each
/// attribute its own line.
fn attribute_offset(source: &str, name: &str) -> Option<usize> {
    source.match_indices(name).find_map(|(i, _)| {
        let before = source[..i].chars().next_back()?;
        let after = source[i + name.len()..].trim_start();
        (before.is_whitespace() && after.starts_with('=')).then_some(i)
    })
}

/// The text of an XML file's `bytes`, or why they are no UTF-8 text, with
/// the line of the first bad byte: a file in UTF-16 or UTF-32 is named as
/// such (its byte order mark, or a NUL beside each of its first ASCII
/// characters, after a UTF-8 byte order mark or none), not read as UTF-8
/// text full of NULs whose element names come out garbled.
pub fn decode(bytes: &[u8]) -> Result<&str, (usize, String)> {
    let encoding = match bytes {
        [0, 0, 0xfe, 0xff, ..] => Some("UTF-32BE (byte order mark 00 00 FE FF)"),
        [0xff, 0xfe, 0, 0, ..] => Some("UTF-32LE (byte order mark FF FE 00 00)"),
        [0xfe, 0xff, ..] => Some("UTF-16BE (byte order mark FE FF)"),
        [0xff, 0xfe, ..] => Some("UTF-16LE (byte order mark FF FE)"),
        _ => {
            let body = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
            match body {
                [0, b'<', ..] | [0, 0, 0, b'<', ..] => {
                    Some("UTF-16BE or UTF-32BE (a NUL before '<')")
                }
                [b'<', 0, ..] => Some("UTF-16LE or UTF-32LE (a NUL after '<')"),
                _ => None,
            }
        }
    };
    if let Some(encoding) = encoding {
        return Err((1, format!("the document is {encoding}: it must be UTF-8")));
    }
    std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + newlines(&bytes[..e.valid_up_to()]);
        let message = format!(
            "the document is not valid UTF-8 (byte {} of the file)",
            e.valid_up_to() + 1
        );
        (line, message)
    })
}

/// Parses `text` into its root element.
pub fn parse(text: &str) -> Result<Element, XmlError> {
    parse_within(text, MAX_TREE_BYTES)
}

/// [`parse`] with a tree of at most `max_tree_bytes`.
fn parse_within(text: &str, max_tree_bytes: usize) -> Result<Element, XmlError> {
    // A byte order mark is not part of the document; it is one line-less
    // character, so stripping it leaves every line number as it was.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = LineCounter::new(text);
    let mut reader = NsReader::from_str(text);
    let mut version = XmlVersion::Implicit1_0;
    let mut open: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let mut tree_bytes = 0usize;
    let mut names = Names::default();
    let fail = |line, open: &[Element], message: String| {
        Err(XmlError {
            line,
            element: open.last().map(|e| e.qname.to_string()),
            message,
        })
    };
    loop {
        // With text events kept, every byte belongs to some event, so the
        // position before reading one is where it starts.
        let offset = reader.buffer_position();
        let line = lines.line(offset);
        let (namespace, event) = match reader.read_resolved_event() {
            Ok((resolved, event)) => (owned_namespace(resolved), event),
            Err(e) => {
                let at = lines.line(reader.error_position());
                let problem = e.to_string();
                return fail(
                    at,
                    &open,
                    format!("not well-formed XML: {}", excerpt(&problem)),
                );
            }
        };
        let end = reader.buffer_position();
        let (start, is_empty) = match event {
            Event::Start(start) => (start, false),
            Event::Empty(start) => (start, true),
            Event::End(_) => {
                let mut element = open.pop().expect("the reader checks that end tags match");
                // A list grown by doubling holds up to twice its elements.
                element.children.shrink_to_fit();
                match open.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => root = Some(element),
                }
                continue;
            }
            Event::Text(content) => {
                // The line of the first character that is not whitespace.
                if let Some(first) = content.bytes().position(|b| !is_xml_whitespace(b)) {
                    let at = lines.line(offset + first as u64);
                    match open.last_mut() {
                        Some(parent) => {
                            parent.text_line.get_or_insert(at);
                        }
                        None => return fail(at, &open, "text outside the root element".into()),
                    }
                }
                continue;
            }
            Event::CData(_) | Event::GeneralRef(_) => {
                match open.last_mut() {
                    Some(parent) => {
                        parent.text_line.get_or_insert(line);
                    }
                    None => return fail(line, &open, "text outside the root element".into()),
                }
                continue;
            }
            Event::Decl(declaration) => {
                version = match declaration.xml_version() {
                    Ok(v) => v,
                    Err(e) => return fail(line, &open, format!("bad XML declaration: {e}")),
                };
                if let Some(encoding) = declaration.encoding() {
                    let encoding = match encoding {
                        Ok(encoding) => encoding,
                        Err(e) => return fail(line, &open, format!("bad XML declaration: {e}")),
                    };
                    if !encoding.eq_ignore_ascii_case("utf-8") {
                        return fail(
                            line,
                            &open,
                            format!(
                                "encoding `{}` is not supported: the file must be UTF-8",
                                excerpt(&encoding)
                            ),
                        );
                    }
                }
                continue;
            }
            Event::DocType(_) => {
                return fail(
                    line,
                    &open,
                    "document type declarations (DTDs) are not supported".into(),
                );
            }
            Event::Comment(_) | Event::PI(_) => continue,
            Event::Eof => {
                if let Some(unclosed) = open.last() {
                    return Err(XmlError {
                        line: unclosed.line,
                        element: Some(unclosed.qname.to_string()),
                        message: "the element is never closed".into(),
                    });
                }
                break;
            }
        };
        let source = &text[offset as usize..end as usize];
        let names_before = names.bytes;
        let element = element(&start, namespace, version, source, line, &mut names)?;
        tree_bytes += element.cost()
            + element
                .attributes
                .iter()
                .map(Attribute::cost)
                .sum::<usize>()
            + (names.bytes - names_before);
        if tree_bytes > max_tree_bytes {
            return Err(XmlError {
                line,
                element: Some(element.qname.to_string()),
                message: format!(
                    "the document's elements take more than {max_tree_bytes} bytes of memory, \
                     more than a document may take"
                ),
            });
        }
        let read = end as usize;
        if tree_bytes > TREE_BYTES_PER_TEXT_BYTE * read + TREE_SLACK_BYTES {
            return Err(XmlError {
                line,
                element: Some(element.qname.to_string()),
                message: format!(
                    "the elements of the first {read} bytes take {tree_bytes} bytes of memory, \
                     more than {TREE_BYTES_PER_TEXT_BYTE} times their text and \
                     {TREE_SLACK_BYTES} bytes: a document of so many tiny elements is no model \
                     description or system"
                ),
            });
        }
        if open.is_empty() && root.is_some() {
            return Err(XmlError {
                line,
                element: Some(element.qname.to_string()),
                message: "a second root element".into(),
            });
        }
        if open.len() >= MAX_DEPTH {
            return Err(XmlError {
                line,
                element: Some(element.qname.to_string()),
                message: format!("elements are nested more than {MAX_DEPTH} deep"),
            });
        }
        if is_empty {
            match open.last_mut() {
                Some(parent) => parent.children.push(element),
                None => root = Some(element),
            }
        } else {
            open.push(element);
        }
    }
    root.ok_or_else(|| XmlError {
        line: lines.line(reader.buffer_position()),
        element: None,
        message: "no root element".into(),
    })
}

/// The element of a start tag whose text is `source`, on line `line`.
fn element(
    start: &BytesStart,
    namespace: Namespace,
    version: XmlVersion,
    source: &str,
    line: usize,
    names: &mut Names,
) -> Result<Element, XmlError> {
    let qname = start.name().as_ref().to_owned();
    let fail = |line, message: String| {
        Err(XmlError {
            line,
            element: Some(qname.clone()),
            message,
        })
    };
    let ns = match namespace {
        Namespace::Bound(ns) => ns,
        Namespace::Unbound => String::new(),
        Namespace::Unknown(prefix) => {
            let prefix = excerpt(&prefix);
            return fail(line, format!("namespace prefix `{prefix}` is not declared"));
        }
    };
    let mut attributes = Vec::new();
    // Attributes stand in order: each is looked for after the one before,
    // and its line counted on from there.
    let (mut cursor, mut at) = (0, line);
    for attribute in start.attributes() {
        let attribute = match attribute {
            Ok(a) => a,
            Err(e) => return fail(line, format!("bad attribute: {}", excerpt(&e.to_string()))),
        };
        if attribute.key.as_namespace_binding().is_some() || attribute.key.prefix().is_some() {
            continue;
        }
        let name = attribute.key.as_ref().to_owned();
        if let Some(i) = attribute_offset(&source[cursor..], &name) {
            at += newlines(&source.as_bytes()[cursor..cursor + i]);
            cursor += i + name.len();
        }
        let value = match attribute.normalized_value(version) {
            Ok(v) => v.into_owned(),
            Err(e) => {
                let (name, e) = (excerpt(&name), e.to_string());
                return fail(at, format!("attribute `{name}`: {}", excerpt(&e)));
            }
        };
        attributes.push(Attribute {
            name: names.get(&name),
            value,
            line: at,
        });
    }
    Ok(Element {
        ns: names.get(&ns),
        local: names.get(start.local_name().as_ref()),
        qname: names.get(&qname),
        attributes,
        children: Vec::new(),
        line,
        text_line: None,
    })
}

fn is_xml_whitespace(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n')
}

/// [`ResolveResult`] without the borrow of the reader.
enum Namespace {
    Bound(String),
    Unbound,
    Unknown(String),
}

fn owned_namespace(resolved: ResolveResult) -> Namespace {
    match resolved {
        ResolveResult::Bound(ns) => Namespace::Bound(ns.as_ref().to_owned()),
        ResolveResult::Unbound => Namespace::Unbound,
        ResolveResult::Unknown(prefix) => Namespace::Unknown(prefix),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attribute(name: &str, value: &str, line: usize) -> Attribute {
        Attribute {
            name: name.into(),
            value: value.into(),
            line,
        }
    }

    #[test]
    fn elements_know_their_namespace_name_and_line() {
        let text = "<?xml version=\"1.0\"?>\n<a:root xmlns:a=\"urn:a\" xmlns=\"urn:d\">\n\n  <child x=\"1\"\n    y=\"tab\there\" a:z=\"2\"/>\n  <a:other/></a:root>";
        let root = parse(text).unwrap();
        assert_eq!((root.ns.as_ref(), root.local.as_ref()), ("urn:a", "root"));
        assert_eq!((root.qname.as_ref(), root.line), ("a:root", 2));
        let [child, other] = &root.children[..] else {
            panic!("two children expected: {:?}", root.children)
        };
        assert_eq!(
            (child.ns.as_ref(), child.local.as_ref()),
            ("urn:d", "child")
        );
        assert_eq!(child.line, 4);
        // The prefixed attribute is another vocabulary's; the tab is
        // normalised to a space as XML prescribes; `y` is on the next line.
        assert_eq!(
            child.attributes,
            [attribute("x", "1", 4), attribute("y", "tab here", 5)]
        );
        assert_eq!((child.line_of("y"), child.line_of("absent")), (5, 4));
        assert_eq!((other.qname.as_ref(), other.line), ("a:other", 6));
        assert_eq!(root.text_line, None);
    }

    #[test]
    fn text_and_entities_are_located() {
        let root = parse("<r>\n <c v=\"a&amp;b&#10;c\"/>\n x &amp; y</r>").unwrap();
        assert_eq!(root.text_line, Some(3));
        // A character reference survives normalisation: this is how a line
        // feed is written in an attribute.
        assert_eq!(root.children[0].attribute("v"), Some("a&b\nc"));
        // An entity reference alone is text, too.
        assert_eq!(parse("<r>\n\n&amp;</r>").unwrap().text_line, Some(3));
    }

    #[test]
    fn malformed_documents_are_rejected_with_their_line() {
        let deep = format!("<r>\n{}", "<a>".repeat(MAX_DEPTH));
        let cases: [(&str, usize, Option<&str>, &str); 9] = [
            ("<r>\n<a>\n</b></r>", 3, Some("a"), "not well-formed"),
            (
                "<r>\n<p:a/></r>",
                2,
                Some("p:a"),
                "prefix `p` is not declared",
            ),
            (
                "<r>\n<a x=\"1\" x=\"2\"/></r>",
                2,
                Some("a"),
                "bad attribute",
            ),
            ("<!DOCTYPE r>\n<r/>", 1, None, "DTD"),
            ("<r/>\n<r/>", 2, Some("r"), "second root"),
            (
                "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?><r/>",
                1,
                None,
                "must be UTF-8",
            ),
            ("<r/>\nx", 2, None, "outside the root"),
            ("<r>\n<a>\n", 2, Some("a"), "never closed"),
            (&deep, 2, Some("a"), "nested more than 256 deep"),
        ];
        for (text, line, element, message) in cases {
            let error = parse(text).unwrap_err();
            assert_eq!(error.line, line, "{text:?}: {error:?}");
            assert_eq!(error.element.as_deref(), element, "{text:?}: {error:?}");
            assert!(error.message.contains(message), "{text:?}: {error:?}");
        }
    }

    #[test]
    fn the_tree_is_bounded_at_the_element_that_exceeds_it() {
        let many = format!("<r>\n{}</r>", "<a x=\"1\"/>\n".repeat(1000));
        let all = parse(&many).unwrap();
        assert_eq!(all.children.len(), 1000);
        let one = Element {
            ns: "".into(),
            local: "a".into(),
            qname: "a".into(),
            attributes: vec![attribute("x", "1", 2)],
            children: Vec::new(),
            line: 2,
            text_line: None,
        };
        let each = one.cost() + one.attributes[0].cost();
        // The distinct names, each stored once: no namespace, r, a, x.
        let names: usize = ["", "r", "a", "x"]
            .map(|n| n.len() + 2 * ALLOCATION)
            .iter()
            .sum();
        let root = one.cost() + names;
        // Room for the root and 499 elements: the 500th, on line 501, is refused.
        let error = parse_within(&many, root + 499 * each).unwrap_err();
        assert_eq!((error.line, error.element.as_deref()), (501, Some("a")));
        assert!(error.message.contains("take more than"), "{error:?}");
        assert!(parse_within(&many, root + 1000 * each).is_ok());
        // Names are shared: the elements' local names are one allocation.
        let all = parse(&many).unwrap();
        assert!(Arc::ptr_eq(
            &all.children[0].local,
            &all.children[999].local
        ));
    }

    #[test]
    fn a_document_of_tiny_elements_is_refused_at_a_multiple_of_its_text() {
        let tiny = format!("<r>{}</r>", "<a/>".repeat(1 << 20));
        let error = parse(&tiny).unwrap_err();
        assert!(
            error.message.contains("more than 16 times their text"),
            "{error:?}"
        );
        // Refused within the slack and sixteen times the 4-byte elements read.
        let one = Element {
            ns: "".into(),
            local: "a".into(),
            qname: "a".into(),
            attributes: Vec::new(),
            children: Vec::new(),
            line: 1,
            text_line: None,
        };
        let elements = TREE_SLACK_BYTES / (one.cost() - TREE_BYTES_PER_TEXT_BYTE * 4);
        assert!(elements < 1 << 20, "{elements} elements before the refusal");
        // The same number of elements with text that real ones have read.
        let real = format!(
            "<r>{}</r>",
            "<Unknown index=\"33\" dependencies=\"1 2\"/>\n".repeat(1 << 16)
        );
        assert!(parse(&real).is_ok());
    }

    #[test]
    fn a_tag_of_many_attributes_gives_each_its_line() {
        let attributes: String = (0..20_000).map(|i| format!("\n a{i}=\"{i}\"")).collect();
        let root = parse(&format!("<r{attributes}/>")).unwrap();
        assert_eq!(root.attributes.len(), 20_000);
        for (i, a) in root.attributes.iter().enumerate() {
            assert_eq!((a.line, a.value.as_str()), (i + 2, i.to_string().as_str()));
        }
    }

    #[test]
    fn quotations_in_errors_are_shortened() {
        let long = "x".repeat(10_000);
        let error = parse(&format!("<r>\n<{long}>\n</r>")).unwrap_err();
        assert!(error.message.len() < 1000, "{}", error.message.len());
        let error = parse(&format!("<r a=\"&{long};\"/>")).unwrap_err();
        assert!(error.message.contains("bytes in all"), "{error:?}");
        assert!(error.message.len() < 1000, "{}", error.message.len());
    }

    #[test]
    fn lines_are_counted_forward_and_behind() {
        let text = "ab\ncd\n\nef";
        let mut lines = LineCounter::new(text);
        for (offset, _) in text.char_indices() {
            let expected = 1 + text[..offset].matches('\n').count();
            assert_eq!(lines.line(offset as u64), expected, "offset {offset}");
        }
        assert_eq!(lines.line(1), 1);
        assert_eq!(lines.line(u64::MAX), 4);
    }
}
