//! A small element tree read with quick-xml, keeping the line and column of every element and
//! attribute, so that errors found while interpreting the tree can point into the file.

use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{quoted, short, Error, Result, TextIndex, TextPos};

/// Deeper nesting than this is refused: no crowd file needs more than a few levels, and a tree
/// this deep is still cheap to build and drop.
pub const MAX_DEPTH: usize = 64;
/// More elements than this are refused: a clip of 100,000 keys holds about 2 million, and the
/// tree of this many stays under a gigabyte.
const MAX_ELEMENTS: usize = 4_000_000;

#[derive(Debug)]
pub struct Attr {
    pub name: String,
    pub value: String,
    pub pos: TextPos,
}

#[derive(Debug)]
pub struct Element {
    pub name: String,
    pub pos: TextPos,
    pub attrs: Vec<Attr>,
    pub children: Vec<Element>,
}

/// A parsed document and the file it came from, for messages.
#[derive(Debug)]
pub struct Document {
    pub file: PathBuf,
    pub root: Element,
}

impl Document {
    pub fn parse(text: &str, file: &Path) -> Result<Document> {
        // A byte-order mark is not part of the document; columns count from after it.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let index = TextIndex::new(text);
        let mut reader = Reader::from_str(text);
        reader.config_mut().check_end_names = true;
        let mut stack: Vec<Element> = Vec::new();
        let mut elements = 0usize;
        let mut root = None;
        loop {
            let start = reader.buffer_position() as usize;
            let event = reader.read_event().map_err(|e| {
                let pos = index.pos(reader.error_position() as usize);
                Error::at(file, pos, format!("malformed XML: {e}"))
            })?;
            match event {
                Event::Start(_) | Event::Empty(_) if root.is_some() => {
                    return Err(Error::at(
                        file,
                        index.pos(start),
                        "content after the document's root element",
                    ));
                }
                Event::Start(_) if stack.len() == MAX_DEPTH => {
                    return Err(Error::at(
                        file,
                        index.pos(start),
                        format!("elements nested more than {MAX_DEPTH} deep; crowd's files need a few levels"),
                    ));
                }
                Event::Start(_) | Event::Empty(_) if elements == MAX_ELEMENTS => {
                    return Err(Error::at(
                        file,
                        index.pos(start),
                        format!("more than {MAX_ELEMENTS} elements; crowd's files hold far fewer"),
                    ));
                }
                Event::Start(e) => {
                    elements += 1;
                    stack.push(element(&e, text, &index, start, file)?)
                }
                Event::Empty(e) => {
                    elements += 1;
                    let el = element(&e, text, &index, start, file)?;
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(el),
                        None => root = Some(el),
                    }
                }
                Event::End(_) => {
                    let el = stack.pop().expect("quick-xml checks end names");
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(el),
                        None => root = Some(el),
                    }
                }
                Event::Text(t) => {
                    let raw: &str = t.as_ref();
                    if !raw.trim().is_empty() {
                        return Err(Error::at(
                            file,
                            index.pos(start + (raw.len() - raw.trim_start().len())),
                            format!(
                                "unexpected text {}: values go in attributes",
                                quoted(raw.trim())
                            ),
                        ));
                    }
                }
                Event::CData(_) | Event::GeneralRef(_) => {
                    return Err(Error::at(
                        file,
                        index.pos(start),
                        "unexpected text: values go in attributes",
                    ))
                }
                Event::Eof => break,
                Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
            }
        }
        if let Some(open) = stack.last() {
            return Err(Error::at(
                file,
                index.end(),
                format!(
                    "malformed XML: the file ends inside <{}> opened at line {}, column {}",
                    open.name, open.pos.line, open.pos.col
                ),
            ));
        }
        let root = root.ok_or_else(|| Error::in_file(file, "the file holds no XML element"))?;
        Ok(Document {
            file: file.to_path_buf(),
            root,
        })
    }

    pub fn error(&self, pos: TextPos, message: impl Into<String>) -> Error {
        Error::at(&self.file, pos, message)
    }
}

fn element(
    e: &BytesStart,
    text: &str,
    index: &TextIndex,
    start: usize,
    file: &Path,
) -> Result<Element> {
    let name = e.name().as_ref().to_string();
    let tag_pos = index.pos(start);
    // The tag's own text, to place each attribute.
    let tag_text = text[start..]
        .split_once('>')
        .map_or(&text[start..], |(t, _)| t);
    let mut attrs = Vec::new();
    for attr in e.attributes() {
        let attr = attr.map_err(|err| Error::at(file, tag_pos, format!("malformed XML: {err}")))?;
        let key = attr.key.as_ref().to_string();
        let value = attr
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|err| Error::at(file, tag_pos, format!("malformed XML: {err}")))?
            .into_owned();
        let pos = find_attr(tag_text, &key).map_or(tag_pos, |offset| index.pos(start + offset));
        if attrs.iter().any(|a: &Attr| a.name == key) {
            return Err(Error::at(
                file,
                pos,
                format!("attribute '{}' is given twice", short(&key)),
            ));
        }
        attrs.push(Attr {
            name: key,
            value,
            pos,
        });
    }
    Ok(Element {
        name,
        pos: tag_pos,
        attrs,
        children: Vec::new(),
    })
}

/// Byte offset of `name=` inside a tag's text, where `name` starts after whitespace.
fn find_attr(tag: &str, name: &str) -> Option<usize> {
    let bytes = tag.as_bytes();
    tag.match_indices(name).map(|(i, _)| i).find(|&i| {
        i > 0
            && bytes[i - 1].is_ascii_whitespace()
            && tag[i + name.len()..].trim_start().starts_with('=')
    })
}

impl Element {
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }

    /// Fails on any attribute not in `known`, so a typo is reported rather than ignored.
    pub fn check_attrs(&self, doc: &Document, known: &[&str]) -> Result<()> {
        match self
            .attrs
            .iter()
            .find(|a| !known.contains(&a.name.as_str()))
        {
            Some(a) => Err(doc.error(
                a.pos,
                format!(
                    "unknown attribute '{}' on <{}>; expected one of: {}",
                    short(&a.name),
                    short(&self.name),
                    known.join(", ")
                ),
            )),
            None => Ok(()),
        }
    }

    pub fn required(&self, doc: &Document, name: &str) -> Result<&Attr> {
        self.attr(name).ok_or_else(|| {
            doc.error(
                self.pos,
                format!("<{}> needs a '{name}' attribute", short(&self.name)),
            )
        })
    }
}

impl Attr {
    pub fn f32(&self, doc: &Document) -> Result<f32> {
        parse_finite(&self.value)
            .map_err(|why| doc.error(self.pos, format!("'{}': {why}", self.name)))
    }

    /// `N` whitespace-separated finite numbers.
    pub fn floats<const N: usize>(&self, doc: &Document) -> Result<[f32; N]> {
        let parts: Vec<&str> = self.value.split_whitespace().collect();
        if parts.len() != N {
            return Err(doc.error(
                self.pos,
                format!(
                    "'{}' needs {N} numbers, found {} in {}",
                    self.name,
                    parts.len(),
                    quoted(&self.value)
                ),
            ));
        }
        let mut out = [0.0; N];
        for (o, p) in out.iter_mut().zip(parts) {
            *o = parse_finite(p)
                .map_err(|why| doc.error(self.pos, format!("'{}': {why}", self.name)))?;
        }
        Ok(out)
    }

    pub fn bool(&self, doc: &Document) -> Result<bool> {
        match self.value.as_str() {
            "true" | "yes" | "1" => Ok(true),
            "false" | "no" | "0" => Ok(false),
            v => Err(doc.error(
                self.pos,
                format!("'{}' is {}; use true or false", self.name, quoted(v)),
            )),
        }
    }
}

fn parse_finite(s: &str) -> std::result::Result<f32, String> {
    let v: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("{} is not a number", quoted(s)))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{} is not a finite number", quoted(s)))
    }
}
