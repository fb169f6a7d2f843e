//! A small element tree read with quick-xml's namespace-aware reader. The
//! SSD reader validates against it; every element remembers the line it
//! starts on, so every error can name its line.

use quick_xml::NsReader;
use quick_xml::XmlVersion;
use quick_xml::events::Event;
use quick_xml::name::ResolveResult;

/// The namespace of SSP 1.0 system structure descriptions (`ssd:`).
pub const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// The namespace of SSP 1.0 common content (`ssc:`).
pub const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// The namespace of SSP 1.0 parameter values (`ssv:`).
pub const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// One element of the document.
#[derive(Debug)]
pub struct Element {
    /// Namespace URI; empty when the name is in no namespace.
    pub ns: String,
    /// The local part of the name, e.g. `Component`.
    pub local: String,
    /// The name as written, e.g. `ssd:Component`: error messages show this.
    pub qname: String,
    /// The attributes without a prefix, in document order, with their values
    /// normalised as XML prescribes (entities replaced, tabs and line breaks
    /// turned into spaces). SSP's own attributes are all unprefixed; prefixed
    /// ones (`xsi:schemaLocation`, tool extensions) belong to other
    /// vocabularies and are not kept, nor are namespace declarations.
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
    /// Line (from 1) of the element's `<`.
    pub line: usize,
    /// Line of the element's first character data other than whitespace.
    pub text_line: Option<usize>,
}

impl Element {
    /// The value of the unprefixed attribute `name`.
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(key, _)| key == name)
            .map(|(_, value)| value.as_str())
    }
}

/// A document that is not well-formed XML, or not UTF-8 XML without a DTD.
#[derive(Debug, PartialEq)]
pub struct XmlError {
    pub line: usize,
    /// The element at fault, where the fault is in one element's tag.
    pub element: Option<String>,
    pub message: String,
}

/// Maps byte offsets to line numbers.
struct Lines(Vec<usize>);

impl Lines {
    fn new(text: &str) -> Self {
        Lines(text.match_indices('\n').map(|(i, _)| i).collect())
    }

    /// The line (from 1) holding byte `offset`: one more than the number of
    /// line feeds before it.
    fn line(&self, offset: u64) -> usize {
        let offset = usize::try_from(offset).unwrap_or(usize::MAX);
        self.0.partition_point(|&newline| newline < offset) + 1
    }
}

/// Parses `text` into its root element.
pub fn parse(text: &str) -> Result<Element, XmlError> {
    // A byte order mark is not part of the document; it is one line-less
    // character, so stripping it leaves every line number as it was.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines = Lines::new(text);
    let fail = |line, message: String| {
        Err(XmlError {
            line,
            element: None,
            message,
        })
    };
    let fail_in = |line, element: &str, message: String| {
        Err(XmlError {
            line,
            element: Some(element.to_owned()),
            message,
        })
    };
    let mut reader = NsReader::from_str(text);
    let mut version = XmlVersion::Implicit1_0;
    let mut open: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        // With text events kept, every byte belongs to some event, so the
        // position before reading one is where it starts.
        let offset = reader.buffer_position();
        let line = lines.line(offset);
        let (namespace, event) = match reader.read_resolved_event() {
            Ok((resolved, event)) => (owned_namespace(resolved), event),
            Err(e) => {
                return fail(
                    lines.line(reader.error_position()),
                    format!("not well-formed XML: {e}"),
                );
            }
        };
        let (element, is_empty) = match event {
            Event::Start(start) => (start, false),
            Event::Empty(start) => (start, true),
            Event::End(_) => {
                let element = open.pop().expect("the reader checks that end tags match");
                match open.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => root = Some(element),
                }
                continue;
            }
            Event::Text(text) => {
                // The line of the first character that is not whitespace.
                if let Some(first) = text.bytes().position(|b| !is_xml_whitespace(b)) {
                    let line = lines.line(offset + first as u64);
                    match open.last_mut() {
                        Some(parent) => {
                            parent.text_line.get_or_insert(line);
                        }
                        None => return fail(line, "text outside the root element".into()),
                    }
                }
                continue;
            }
            Event::CData(_) | Event::GeneralRef(_) => {
                match open.last_mut() {
                    Some(parent) => {
                        parent.text_line.get_or_insert(line);
                    }
                    None => return fail(line, "text outside the root element".into()),
                }
                continue;
            }
            Event::Decl(declaration) => {
                version = match declaration.xml_version() {
                    Ok(v) => v,
                    Err(e) => return fail(line, format!("bad XML declaration: {e}")),
                };
                if let Some(encoding) = declaration.encoding() {
                    let encoding = match encoding {
                        Ok(encoding) => encoding,
                        Err(e) => return fail(line, format!("bad XML declaration: {e}")),
                    };
                    if !encoding.eq_ignore_ascii_case("utf-8") {
                        return fail(
                            line,
                            format!(
                                "encoding `{encoding}` is not supported: SSD files must be UTF-8"
                            ),
                        );
                    }
                }
                continue;
            }
            Event::DocType(_) => {
                return fail(
                    line,
                    "document type declarations (DTDs) are not supported".into(),
                );
            }
            Event::Comment(_) | Event::PI(_) => continue,
            Event::Eof => {
                if let Some(unclosed) = open.last() {
                    return fail_in(
                        unclosed.line,
                        &unclosed.qname,
                        "the element is never closed".into(),
                    );
                }
                break;
            }
        };
        let qname = element.name().as_ref().to_owned();
        let ns = match namespace {
            Namespace::Bound(ns) => ns,
            Namespace::Unbound => String::new(),
            Namespace::Unknown(prefix) => {
                return fail_in(
                    line,
                    &qname,
                    format!("namespace prefix `{prefix}` is not declared"),
                );
            }
        };
        let mut attributes = Vec::new();
        for attribute in element.attributes() {
            let attribute = match attribute {
                Ok(a) => a,
                Err(e) => return fail_in(line, &qname, format!("bad attribute: {e}")),
            };
            if attribute.key.as_namespace_binding().is_some() || attribute.key.prefix().is_some() {
                continue;
            }
            let value = match attribute.normalized_value(version) {
                Ok(v) => v.into_owned(),
                Err(e) => {
                    return fail_in(
                        line,
                        &qname,
                        format!("attribute `{}`: {e}", attribute.key.as_ref()),
                    );
                }
            };
            attributes.push((attribute.key.as_ref().to_owned(), value));
        }
        let element = Element {
            ns,
            local: element.local_name().as_ref().to_owned(),
            qname,
            attributes,
            children: Vec::new(),
            line,
            text_line: None,
        };
        if open.is_empty() && root.is_some() {
            return fail_in(line, &element.qname, "a second root element".into());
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
    match root {
        Some(root) => Ok(root),
        None => fail(
            lines.line(reader.buffer_position()),
            "no root element".into(),
        ),
    }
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

    #[test]
    fn elements_know_their_namespace_name_and_line() {
        let text = "<?xml version=\"1.0\"?>\n<a:root xmlns:a=\"urn:a\" xmlns=\"urn:d\">\n\n  <child x=\"1\"\n    y=\"tab\there\" a:z=\"2\"/>\n  <a:other/></a:root>";
        let root = parse(text).unwrap();
        assert_eq!((root.ns.as_str(), root.local.as_str()), ("urn:a", "root"));
        assert_eq!((root.qname.as_str(), root.line), ("a:root", 2));
        let [child, other] = &root.children[..] else {
            panic!("two children expected: {:?}", root.children)
        };
        assert_eq!(
            (child.ns.as_str(), child.local.as_str()),
            ("urn:d", "child")
        );
        assert_eq!(child.line, 4);
        // The prefixed attribute is another vocabulary's; the tab is
        // normalised to a space as XML prescribes.
        assert_eq!(
            child.attributes,
            [("x".into(), "1".into()), ("y".into(), "tab here".into())]
        );
        assert_eq!((other.qname.as_str(), other.line), ("a:other", 6));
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
        let cases: [(&str, usize, Option<&str>, &str); 8] = [
            ("<r>\n<a>\n</b></r>", 3, None, "not well-formed"),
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
        ];
        for (text, line, element, message) in cases {
            let error = parse(text).unwrap_err();
            assert_eq!(error.line, line, "{text:?}: {error:?}");
            assert_eq!(error.element.as_deref(), element, "{text:?}: {error:?}");
            assert!(error.message.contains(message), "{text:?}: {error:?}");
        }
    }

    #[test]
    fn line_of_offset_counts_preceding_line_feeds() {
        let text = "ab\ncd\n\nef";
        let lines = Lines::new(text);
        for (offset, _) in text.char_indices() {
            let expected = 1 + text[..offset].matches('\n').count();
            assert_eq!(lines.line(offset as u64), expected, "offset {offset}");
        }
    }
}
