//! glTF binary data, read with every rule of the glTF 2.0 spec that keeps a read in bounds
//! checked first: indices, component types per use, alignment, strides, ranges and sparse
//! substitutions. A declared count is believed only when the data it declares is there.

use base64::Engine;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use gltf::json::Root;

use super::files;
use crate::error::quoted;

/// Elements an accessor without a buffer view (all zeros, perhaps with sparse values) may
/// declare: such a count is backed by no data, so it is bounded here.
const MAX_ZERO_FILLED: u64 = 1 << 24;
/// Floats all accessor reads of one file may produce together (256 MB): many channels may name
/// one large accessor, and small integers widen to floats, so the file's size alone does not
/// bound what its reads allocate.
const MAX_READ_FLOATS: u64 = 1 << 26;

/// What a use of an accessor allows (glTF 2.0, section 3.11 for animation samplers).
#[derive(Debug, Clone, Copy)]
pub struct Expect {
    pub ty: Type,
    /// Floats, and the integer types allowed when normalised.
    pub normalized_ints: &'static [ComponentType],
    /// The integer types allowed as plain values (joint indices, vertex indices).
    pub plain_ints: &'static [ComponentType],
}

impl Expect {
    pub const fn floats(ty: Type) -> Expect {
        Expect {
            ty,
            normalized_ints: &[],
            plain_ints: &[],
        }
    }
}

/// The buffers of a glTF file, and the document that describes them.
pub struct Data<'a> {
    pub root: &'a Root,
    /// The GLB chunk is borrowed, however many buffers name it.
    buffers: Vec<std::borrow::Cow<'a, [u8]>>,
    /// Floats read so far, against [`MAX_READ_FLOATS`].
    read: std::cell::Cell<u64>,
}

impl<'a> Data<'a> {
    /// Loads every buffer: the GLB binary chunk, a base64 data URI, or a file in the glTF's
    /// folder (see [`files::resolve`]), reading no more of a file than the buffer declares.
    pub fn load(
        path: &std::path::Path,
        root: &'a Root,
        blob: Option<&'a [u8]>,
    ) -> Result<Data<'a>, String> {
        use std::borrow::Cow;
        let mut buffers = Vec::with_capacity(root.buffers.len());
        // Bytes decoded or read from other files, all buffers together.
        let mut loaded = 0u64;
        for (i, buffer) in root.buffers.iter().enumerate() {
            let declared = buffer.byte_length.0;
            if buffer.uri.is_some() {
                loaded = loaded.saturating_add(declared);
                if loaded > files::MAX_FILE_BYTES {
                    return Err(format!(
                        "the buffers declare more than {} bytes in all (buffer {i} passes it); crowd reads at most that",
                        files::MAX_FILE_BYTES
                    ));
                }
            }
            let data: Cow<[u8]> = match buffer.uri.as_deref() {
                None => Cow::Borrowed(blob.ok_or_else(|| {
                    format!("buffer {i} is the GLB binary chunk, which the file does not have")
                })?),
                Some(uri) if uri.starts_with("data:") => {
                    let (_, encoded) = uri.split_once(";base64,").ok_or_else(|| {
                        format!("buffer {i}: only base64 data URIs are supported")
                    })?;
                    Cow::Owned(
                        base64::engine::general_purpose::STANDARD
                            .decode(encoded)
                            .map_err(|e| format!("buffer {i}: bad base64 data: {e}"))?,
                    )
                }
                Some(uri) => {
                    let decoded = percent_decode(uri).ok_or_else(|| {
                        format!(
                            "buffer {i}: the URI {} is not valid percent-encoded UTF-8",
                            quoted(uri)
                        )
                    })?;
                    let file = files::resolve(path, &decoded)
                        .map_err(|why| format!("buffer {i}: {why}"))?;
                    if declared > files::MAX_FILE_BYTES {
                        return Err(format!(
                            "buffer {i} declares {declared} bytes; crowd reads at most {}",
                            files::MAX_FILE_BYTES
                        ));
                    }
                    Cow::Owned(
                        files::read_prefix(&file, declared)
                            .map_err(|why| format!("buffer {i}: {why}"))?,
                    )
                }
            };
            if (data.len() as u64) < declared {
                return Err(format!(
                    "buffer {i} holds {} bytes, the file says {declared}: it is truncated",
                    data.len()
                ));
            }
            buffers.push(data);
        }
        Ok(Data {
            root,
            buffers,
            read: std::cell::Cell::new(0),
        })
    }

    /// The values of accessor `index`, `components` floats per element, as `expect` allows.
    pub fn read(&self, index: usize, expect: Expect) -> Result<Vec<f32>, String> {
        let accessor = self.root.accessors.get(index).ok_or_else(|| {
            format!(
                "accessor {index} does not exist (the file has {})",
                self.root.accessors.len()
            )
        })?;
        let what = format!("accessor {index}");
        let ty = valid(&accessor.type_).ok_or_else(|| format!("{what}: its type is not valid"))?;
        if ty != expect.ty {
            return Err(format!("{what} is {ty:?}; this use needs {:?}", expect.ty));
        }
        let component = valid(&accessor.component_type)
            .map(|c| c.0)
            .ok_or_else(|| format!("{what}: its componentType is not valid"))?;
        let allowed = match component {
            ComponentType::F32 => !accessor.normalized && expect.plain_ints.is_empty(),
            c if accessor.normalized => expect.normalized_ints.contains(&c),
            c => expect.plain_ints.contains(&c),
        };
        if !allowed {
            let mut wanted: Vec<String> = Vec::new();
            if expect.plain_ints.is_empty() {
                wanted.push("F32".into());
            }
            wanted.extend(
                expect
                    .normalized_ints
                    .iter()
                    .map(|c| format!("normalized {c:?}")),
            );
            wanted.extend(expect.plain_ints.iter().map(|c| format!("{c:?}")));
            return Err(format!(
                "{what} holds {}{component:?}, which this use does not allow (it needs {})",
                if accessor.normalized {
                    "normalized "
                } else {
                    ""
                },
                wanted.join(" or ")
            ));
        }
        let n = ty.multiplicity();
        let count = accessor.count.0;
        let mut values = match accessor.buffer_view {
            Some(view) => {
                let offset = accessor.byte_offset.map_or(0, |o| o.0);
                self.elements(&what, view.value(), offset, count, (component, accessor.normalized), n)?
            }
            None if count > MAX_ZERO_FILLED => {
                return Err(format!(
                    "{what} declares {count} elements but no data; crowd accepts at most {MAX_ZERO_FILLED} zero-filled elements"
                ))
            }
            None => {
                self.take(&what, count * n as u64)?;
                vec![0.0; count as usize * n]
            }
        };
        if let Some(sparse) = &accessor.sparse {
            let substitutions = sparse.count.0;
            // Indices are decoded through f32, exact up to 2^24.
            if count > MAX_ZERO_FILLED {
                return Err(format!("{what}: crowd reads sparse accessors of at most {MAX_ZERO_FILLED} elements, not {count}"));
            }
            if substitutions > count {
                return Err(format!(
                    "{what}: sparse count {substitutions} exceeds its {count} elements"
                ));
            }
            let index_type = valid(&sparse.indices.component_type)
                .map(|c| c.0)
                .filter(|c| {
                    matches!(
                        c,
                        ComponentType::U8 | ComponentType::U16 | ComponentType::U32
                    )
                })
                .ok_or_else(|| format!("{what}: sparse indices must be unsigned integers"))?;
            let indices = self.elements(
                &format!("{what} sparse indices"),
                sparse.indices.buffer_view.value(),
                sparse.indices.byte_offset.0,
                substitutions,
                (index_type, false),
                1,
            )?;
            let replacements = self.elements(
                &format!("{what} sparse values"),
                sparse.values.buffer_view.value(),
                sparse.values.byte_offset.0,
                substitutions,
                (component, accessor.normalized),
                n,
            )?;
            for (k, &i) in indices.iter().enumerate() {
                let i = i as u64;
                if i >= count {
                    return Err(format!(
                        "{what}: sparse index {i} is past its {count} elements"
                    ));
                }
                let i = i as usize;
                values[i * n..(i + 1) * n].copy_from_slice(&replacements[k * n..(k + 1) * n]);
            }
        }
        Ok(values)
    }

    /// The bytes of buffer view `index` (an embedded image's, say), checked to lie in its buffer.
    pub fn view_bytes(&self, index: usize) -> Result<&[u8], String> {
        let view = self
            .root
            .buffer_views
            .get(index)
            .ok_or_else(|| format!("buffer view {index} does not exist"))?;
        let buffer = self.buffers.get(view.buffer.value()).ok_or_else(|| {
            format!(
                "buffer view {index}: buffer {} does not exist",
                view.buffer.value()
            )
        })?;
        let start = view.byte_offset.map_or(0, |o| o.0);
        start
            .checked_add(view.byte_length.0)
            .filter(|&end| end <= buffer.len() as u64)
            .map(|end| &buffer[start as usize..end as usize])
            .ok_or_else(|| {
                format!(
                    "buffer view {index} runs past its buffer's {} bytes",
                    buffer.len()
                )
            })
    }

    /// Counts `values` floats against the file's budget, before they are allocated.
    fn take(&self, what: &str, values: u64) -> Result<(), String> {
        let total = self.read.get().saturating_add(values);
        if total > MAX_READ_FLOATS {
            return Err(format!(
                "{what}: the file's accessors would make more than {MAX_READ_FLOATS} values; crowd reads at most that"
            ));
        }
        self.read.set(total);
        Ok(())
    }

    /// `count` elements of `n` components from a buffer view, decoded to f32.
    fn elements(
        &self,
        what: &str,
        view_index: usize,
        offset: u64,
        count: u64,
        (component, normalized): (ComponentType, bool),
        n: usize,
    ) -> Result<Vec<f32>, String> {
        let view = self
            .root
            .buffer_views
            .get(view_index)
            .ok_or_else(|| format!("{what}: buffer view {view_index} does not exist"))?;
        let buffer = self
            .buffers
            .get(view.buffer.value())
            .ok_or_else(|| format!("{what}: buffer {} does not exist", view.buffer.value()))?;
        let size = component.size() as u64;
        let element = size * n as u64;
        let view_offset = view.byte_offset.map_or(0, |o| o.0);
        let view_length = view.byte_length.0;
        let stride = match &view.byte_stride {
            None => element,
            Some(s) => {
                let s = s.0 as u64;
                if s < element || s % size != 0 || !(4..=252).contains(&s) {
                    return Err(format!(
                        "{what}: buffer view {view_index} has byteStride {s}; it must be 4 to 252, a multiple of {size} and at least the element's {element} bytes"
                    ));
                }
                s
            }
        };
        if offset % size != 0
            || view_offset
                .checked_add(offset)
                .is_none_or(|o| o % size != 0)
        {
            return Err(format!(
                "{what}: byte offset {offset} in buffer view {view_index} (at {view_offset}) is not a multiple of the component size {size}"
            ));
        }
        let view_end = view_offset
            .checked_add(view_length)
            .filter(|&end| end <= buffer.len() as u64)
            .ok_or_else(|| {
                format!(
                    "{what}: buffer view {view_index} (bytes {view_offset} + {view_length}) runs past its buffer's {} bytes",
                    buffer.len()
                )
            })?;
        let needed = match count {
            0 => Some(0),
            c => (c - 1)
                .checked_mul(stride)
                .and_then(|v| v.checked_add(element))
                .and_then(|v| v.checked_add(offset)),
        }
        .filter(|&end| end <= view_length)
        .ok_or_else(|| {
            format!(
                "{what} declares {count} elements of {element} bytes from offset {offset}, more than buffer view {view_index}'s {view_length} bytes hold"
            )
        })?;
        debug_assert!(view_offset + needed <= view_end);
        self.take(what, count * n as u64)?;
        let bytes = &buffer[view_offset as usize..view_end as usize];
        let mut out = Vec::with_capacity(count as usize * n);
        for e in 0..count as usize {
            let start = offset as usize + e * stride as usize;
            for c in 0..n {
                let at = start + c * size as usize;
                out.push(decode(
                    component,
                    normalized,
                    &bytes[at..at + size as usize],
                ));
            }
        }
        Ok(out)
    }
}

fn valid<T: Copy>(checked: &Checked<T>) -> Option<T> {
    match checked {
        Checked::Valid(v) => Some(*v),
        Checked::Invalid => None,
    }
}

/// One little-endian component; normalised integers as glTF 2.0 section 3.11 maps them to
/// floats, the others (sparse indices) as their values.
fn decode(component: ComponentType, normalized: bool, b: &[u8]) -> f32 {
    let (value, max) = match component {
        ComponentType::F32 => return f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        ComponentType::I8 => (f32::from(b[0] as i8), 127.0),
        ComponentType::U8 => (f32::from(b[0]), 255.0),
        ComponentType::I16 => (f32::from(i16::from_le_bytes([b[0], b[1]])), 32767.0),
        ComponentType::U16 => (f32::from(u16::from_le_bytes([b[0], b[1]])), 65535.0),
        ComponentType::U32 => (u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32, 1.0),
    };
    if normalized {
        (value / max).max(-1.0)
    } else {
        value
    }
}

/// `%XX` escapes of a URI reference decoded (glTF URIs are RFC 3986 references).
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}
