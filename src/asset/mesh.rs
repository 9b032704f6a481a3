//! A glTF file's skinned mesh: the triangle primitives of the meshes that its first skin
//! deforms, with their joints mapped onto crowd's skeleton, the inverse bind matrices, and the
//! first primitive's base colour and texture (PNG or JPEG, embedded or beside the file), read
//! into the model's [`SkinnedMesh`] (`anim::skinning`, which skins it on the CPU).

use std::path::Path;

use glam::{Mat4, Vec2, Vec3};
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use gltf::json::Root;

use super::files;
use super::gltf_data::{Data, Expect};
use crate::anim::skeleton::Skeleton;
use crate::anim::skinning::{SkinnedMesh, Texture};
use crate::error::{Error, Result};

/// How far a vertex's weights may sum from 1 before they are renormalised with a note.
const WEIGHT_SUM_TOLERANCE: f32 = 1e-3;
/// How far from the origin a vertex may lie, in file units.
pub const MAX_COORDINATE: f32 = 1e6;
/// The most bytes a texture may decode to (RGBA8): 8192 x 8192 texels. Larger images are
/// refused from their headers, before anything is decoded.
const MAX_TEXTURE_BYTES: u64 = 256 << 20;

const POSITIONS: Expect = Expect::floats(Type::Vec3);
const UVS: Expect = Expect {
    ty: Type::Vec2,
    normalized_ints: &[ComponentType::U8, ComponentType::U16],
    plain_ints: &[],
};
const JOINTS: Expect = Expect {
    ty: Type::Vec4,
    normalized_ints: &[],
    plain_ints: &[ComponentType::U8, ComponentType::U16],
};
const WEIGHTS: Expect = Expect {
    ty: Type::Vec4,
    normalized_ints: &[ComponentType::U8, ComponentType::U16],
    plain_ints: &[],
};
const INDICES: Expect = Expect {
    ty: Type::Scalar,
    normalized_ints: &[],
    plain_ints: &[ComponentType::U8, ComponentType::U16, ComponentType::U32],
};
const MATRICES: Expect = Expect::floats(Type::Mat4);

/// The skinned mesh of the glTF file at `path`, whose skeleton crowd imported as `skeleton`.
pub fn load(path: &Path, skeleton: &Skeleton) -> Result<SkinnedMesh> {
    parse(&files::read_bytes(path)?, path, skeleton)
}

/// The skinned mesh of a glTF file's bytes (`path` names it in errors, and is where its
/// external buffers and images are looked for).
pub fn parse(bytes: &[u8], path: &Path, skeleton: &Skeleton) -> Result<SkinnedMesh> {
    let fail = |message: String| Error::in_file(path, message);
    let gltf = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| fail(format!("not a readable glTF 2.0 file ({e})")))?;
    let root = gltf.document.as_json();
    let data = Data::load(path, root, gltf.blob.as_deref()).map_err(fail)?;
    let mut mesh = read_mesh(path, root, &data, skeleton).map_err(fail)?;
    // The importer scaled every translation by its unit (chosen, or given with --scale),
    // which scales the joints' spaces about their origins: the bind space scales with them.
    let unit = Mat4::from_scale(Vec3::splat(import_unit(root, skeleton)));
    for m in &mut mesh.inverse_bind {
        *m = unit * *m;
    }
    Ok(mesh)
}

/// Metres per file unit, as the import chose it: a non-root joint's offset in the skeleton
/// against its node's in the file (1 when no joint is offset).
fn import_unit(root: &Root, skeleton: &Skeleton) -> f32 {
    skeleton
        .joints()
        .iter()
        .filter(|j| j.parent.is_some())
        .find_map(|joint| {
            let node = root
                .nodes
                .iter()
                .find(|n| n.name.as_deref() == Some(&joint.name))?;
            let file = Vec3::from(node.translation.unwrap_or([0.0; 3])).length();
            (file > 1e-6).then(|| joint.rest.translation.length() / file)
        })
        .unwrap_or(1.0)
}

fn read_mesh(
    path: &Path,
    root: &Root,
    data: &Data,
    skeleton: &Skeleton,
) -> std::result::Result<SkinnedMesh, String> {
    if root.skins.len() > 1 {
        return Err(format!(
            "the file has {} skins; crowd draws one skinned character a file (draw it as boxes with --look boxes)",
            root.skins.len()
        ));
    }
    let skin = root.skins.first().ok_or("the file has no skin")?;
    let mut meshes: Vec<usize> = root
        .nodes
        .iter()
        .filter(|n| n.skin.is_some_and(|s| s.value() == 0))
        .filter_map(|n| n.mesh.map(|m| m.value()))
        .collect();
    meshes.sort_unstable();
    meshes.dedup();
    if meshes.is_empty() {
        return Err(
            "no mesh is skinned by the file's skin: draw it as boxes with --look boxes".into(),
        );
    }
    // The skin's joint k is skeleton joint skin_to_skeleton[k].
    let skin_to_skeleton: Vec<usize> = skin
        .joints
        .iter()
        .map(|node| {
            let name = root
                .nodes
                .get(node.value())
                .and_then(|n| n.name.clone())
                .unwrap_or_else(|| format!("node{}", node.value()));
            skeleton
                .find(&name)
                .ok_or_else(|| format!("the skin's joint '{name}' is not in the imported skeleton"))
        })
        .collect::<std::result::Result<_, String>>()?;
    let mut inverse_bind = vec![Mat4::IDENTITY; skeleton.len()];
    if let Some(accessor) = skin.inverse_bind_matrices {
        let values = data.read(accessor.value(), MATRICES)?;
        if values.len() != 16 * skin_to_skeleton.len() {
            return Err(format!(
                "the skin's inverse bind matrices are {}, its joints {}",
                values.len() / 16,
                skin_to_skeleton.len()
            ));
        }
        for (k, m) in values.chunks_exact(16).enumerate() {
            let matrix = Mat4::from_cols_slice(m);
            if !(matrix.is_finite() && matrix.determinant().is_normal()) {
                return Err(format!(
                    "the skin's inverse bind matrix {k} (joint '{}') is {}; give each joint a finite, invertible matrix",
                    skeleton.joints()[skin_to_skeleton[k]].name,
                    if matrix.is_finite() { "singular" } else { "not finite" }
                ));
            }
            inverse_bind[skin_to_skeleton[k]] = matrix;
        }
    }

    let mut mesh = SkinnedMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        uvs: Vec::new(),
        joints: Vec::new(),
        weights: Vec::new(),
        indices: Vec::new(),
        inverse_bind,
        base_color: [1.0; 4],
        texture: None,
        notes: Vec::new(),
    };
    let mut material = None;
    let mut renormalised = 0usize;
    let mut computed_normals = false;
    for &m in &meshes {
        let gltf_mesh = root
            .meshes
            .get(m)
            .ok_or_else(|| format!("mesh {m} does not exist"))?;
        for (p, primitive) in gltf_mesh.primitives.iter().enumerate() {
            let what = format!("mesh {m} primitive {p}");
            if primitive.targets.as_ref().is_some_and(|t| !t.is_empty()) {
                return Err(format!(
                    "{what} has morph targets, which crowd does not draw (draw it as boxes with --look boxes)"
                ));
            }
            let mode = match &primitive.mode {
                Checked::Valid(mode) => *mode,
                Checked::Invalid => return Err(format!("{what}: its mode is not valid")),
            };
            if mode != gltf::json::mesh::Mode::Triangles {
                return Err(format!("{what} draws {mode:?}; crowd draws triangles"));
            }
            let attribute = |name: &str| {
                primitive
                    .attributes
                    .iter()
                    .find_map(|(semantic, accessor)| match semantic {
                        Checked::Valid(s) if s.to_string() == name => Some(accessor.value()),
                        _ => None,
                    })
            };
            let need = |name: &str| {
                attribute(name)
                    .ok_or_else(|| format!("{what} has no {name}; a skinned mesh needs it"))
            };
            let positions = data.read(need("POSITION")?, POSITIONS)?;
            let count = positions.len() / 3;
            let per_vertex = |values: &[f32], n: usize, name: &str| {
                if values.len() == count * n {
                    Ok(())
                } else {
                    Err(format!(
                        "{what}: {name} has {} values, POSITION {count}",
                        values.len() / n
                    ))
                }
            };
            let joints = data.read(need("JOINTS_0")?, JOINTS)?;
            per_vertex(&joints, 4, "JOINTS_0")?;
            let weights = data.read(need("WEIGHTS_0")?, WEIGHTS)?;
            per_vertex(&weights, 4, "WEIGHTS_0")?;
            let normals = match attribute("NORMAL") {
                Some(a) => Some(data.read(a, POSITIONS)?),
                None => None,
            };
            if let Some(n) = &normals {
                per_vertex(n, 3, "NORMAL")?;
            }
            let uvs = match attribute("TEXCOORD_0") {
                Some(a) => Some(data.read(a, UVS)?),
                None => None,
            };
            if let Some(uv) = &uvs {
                per_vertex(uv, 2, "TEXCOORD_0")?;
            }
            let first = mesh.positions.len() as u32;
            let indices: Vec<u32> = match primitive.indices {
                Some(a) => data
                    .read(a.value(), INDICES)?
                    .into_iter()
                    .map(|i| i as u32)
                    .collect(),
                None => (0..count as u32).collect(),
            };
            if indices.len() % 3 != 0 {
                return Err(format!(
                    "{what}: {} indices do not make whole triangles",
                    indices.len()
                ));
            }
            if let Some(&bad) = indices.iter().find(|&&i| i as usize >= count) {
                return Err(format!("{what}: index {bad} is past its {count} vertices"));
            }
            for v in 0..count {
                let mut w = [0.0f32; 4];
                let mut j = [0u16; 4];
                for k in 0..4 {
                    w[k] = weights[4 * v + k];
                    let skin_joint = joints[4 * v + k] as usize;
                    if w[k] != 0.0 {
                        let joint = *skin_to_skeleton.get(skin_joint).ok_or_else(|| {
                            format!(
                                "{what}: vertex {v} follows skin joint {skin_joint}; the skin has {}",
                                skin_to_skeleton.len()
                            )
                        })?;
                        j[k] = joint as u16;
                    }
                }
                let top = w.iter().copied().fold(0.0f32, f32::max);
                if !(top > 0.0 && w.iter().all(|x| x.is_finite() && *x >= 0.0)) {
                    return Err(format!(
                        "{what}: vertex {v} has weights {w:?}; they must be finite, 0 or more and not all 0"
                    ));
                }
                let sum: f32 = w.iter().sum();
                if (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE {
                    renormalised += 1;
                }
                // Scaled by the largest first, so that weights near f32's limit do not sum to
                // infinity.
                let scaled = w.map(|x| x / top);
                let total: f32 = scaled.iter().sum();
                mesh.joints.push(j);
                mesh.weights.push(scaled.map(|x| x / total));
                let position = Vec3::from_slice(&positions[3 * v..]);
                if !(position.is_finite() && position.abs().max_element() <= MAX_COORDINATE) {
                    return Err(format!(
                        "{what}: vertex {v} is at {position}; positions are finite and within {MAX_COORDINATE} of the origin"
                    ));
                }
                mesh.positions.push(position);
                mesh.normals.push(
                    normals
                        .as_ref()
                        .map_or(Vec3::ZERO, |n| Vec3::from_slice(&n[3 * v..])),
                );
                let uv = uvs
                    .as_ref()
                    .map_or(Vec2::ZERO, |uv| Vec2::from_slice(&uv[2 * v..]));
                if !uv.is_finite() {
                    return Err(format!(
                        "{what}: vertex {v} has texture coordinates {uv}; give finite ones"
                    ));
                }
                mesh.uvs.push(uv);
            }
            if normals.is_none() {
                computed_normals = true;
                smooth_normals(&mut mesh, first, &indices);
            }
            mesh.indices.extend(indices.iter().map(|i| first + i));
            material = material.or(primitive.material.map(|m| m.value()));
        }
    }
    for n in &mut mesh.normals {
        *n = n.normalize_or_zero();
    }
    if renormalised > 0 {
        mesh.notes.push(format!(
            "{renormalised} vertices' weights did not sum to 1 (within {WEIGHT_SUM_TOLERANCE}): they were renormalised"
        ));
    }
    if computed_normals {
        mesh.notes
            .push("the mesh has no normals: smooth normals were made from its triangles".into());
    }
    if let Some(m) = material {
        let material = root
            .materials
            .get(m)
            .ok_or_else(|| format!("material {m} does not exist"))?;
        let pbr = &material.pbr_metallic_roughness;
        mesh.base_color = pbr.base_color_factor.0;
        if let Some(info) = &pbr.base_color_texture {
            mesh.texture = Some(read_texture(path, root, data, info.index.value())?);
        }
    }
    Ok(mesh)
}

/// Adds each triangle's area-weighted normal to its corners (normalised by the caller).
fn smooth_normals(mesh: &mut SkinnedMesh, first: u32, indices: &[u32]) {
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| (first + t[k]) as usize);
        let (pa, pb, pc) = (mesh.positions[a], mesh.positions[b], mesh.positions[c]);
        let n = (pb - pa).cross(pc - pa);
        for v in [a, b, c] {
            mesh.normals[v] += n;
        }
    }
}

fn read_texture(
    path: &Path,
    root: &Root,
    data: &Data,
    texture: usize,
) -> std::result::Result<Texture, String> {
    let image = root
        .textures
        .get(texture)
        .map(|t| t.source.value())
        .and_then(|s| root.images.get(s))
        .ok_or_else(|| format!("texture {texture} or its image does not exist"))?;
    let bytes: Vec<u8> = match (&image.buffer_view, &image.uri) {
        (Some(view), _) => data.view_bytes(view.value())?.to_vec(),
        (None, Some(uri)) if !uri.starts_with("data:") => {
            let file = files::resolve(path, uri).map_err(|why| format!("texture image: {why}"))?;
            files::read_bytes(&file).map_err(|e| e.to_string())?
        }
        _ => return Err("the texture's image is neither in a buffer view nor a file".into()),
    };
    decode_image(&bytes).map_err(|why| format!("texture {texture}: {why}"))
}

/// A PNG or JPEG image (told apart by their signatures) as RGBA8.
pub fn decode_image(bytes: &[u8]) -> std::result::Result<Texture, String> {
    if bytes.starts_with(b"\x89PNG") {
        // The decoder's own limit too, for what it allocates beside the image.
        let limits = png::Limits {
            bytes: MAX_TEXTURE_BYTES as usize,
        };
        let mut decoder = png::Decoder::new_with_limits(std::io::Cursor::new(bytes), limits);
        decoder.set_transformations(png::Transformations::normalize_to_color8());
        let mut reader = decoder.read_info().map_err(|e| format!("bad PNG: {e}"))?;
        let header = reader.info();
        check_texture_size(header.width, header.height)?;
        let mut buf = vec![0; reader.output_buffer_size().ok_or("PNG too large")?];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| format!("bad PNG: {e}"))?;
        let channels = info.color_type.samples();
        let rgba = to_rgba(&buf[..info.buffer_size()], channels)?;
        return Ok(Texture {
            width: info.width,
            height: info.height,
            rgba,
        });
    }
    if bytes.starts_with(&[0xFF, 0xD8]) {
        let mut decoder = jpeg_decoder::Decoder::new(bytes);
        decoder.read_info().map_err(|e| format!("bad JPEG: {e}"))?;
        let header = decoder.info().ok_or("bad JPEG: no image information")?;
        check_texture_size(u32::from(header.width), u32::from(header.height))?;
        decoder.set_max_decoding_buffer_size(MAX_TEXTURE_BYTES as usize);
        let pixels = decoder.decode().map_err(|e| format!("bad JPEG: {e}"))?;
        let info = decoder.info().ok_or("bad JPEG: no image information")?;
        let channels = match info.pixel_format {
            jpeg_decoder::PixelFormat::L8 => 1,
            jpeg_decoder::PixelFormat::RGB24 => 3,
            other => return Err(format!("JPEG pixels of {other:?} are not supported")),
        };
        return Ok(Texture {
            width: u32::from(info.width),
            height: u32::from(info.height),
            rgba: to_rgba(&pixels, channels)?,
        });
    }
    Err("the image is neither PNG nor JPEG".into())
}

/// Refuses, from its header, an image that would decode to more than [`MAX_TEXTURE_BYTES`].
fn check_texture_size(width: u32, height: u32) -> std::result::Result<(), String> {
    let bytes = 4 * u64::from(width) * u64::from(height);
    if bytes > MAX_TEXTURE_BYTES {
        return Err(format!(
            "the image is {width} x {height} texels ({} MiB as RGBA); crowd decodes textures of at most {} MiB (8192 x 8192): scale the image down",
            bytes >> 20,
            MAX_TEXTURE_BYTES >> 20
        ));
    }
    Ok(())
}

fn to_rgba(pixels: &[u8], channels: usize) -> std::result::Result<Vec<u8>, String> {
    Ok(match channels {
        1 => pixels.iter().flat_map(|&l| [l, l, l, 255]).collect(),
        2 => pixels
            .chunks_exact(2)
            .flat_map(|p| [p[0], p[0], p[0], p[1]])
            .collect(),
        3 => pixels
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        4 => pixels.to_vec(),
        n => return Err(format!("images of {n} channels are not supported")),
    })
}
