//! glTF 2.0 export of an animated crowd: `.glb`, or `.gltf` beside its `.bin`.
//!
//! Every agent is a tree of joint nodes named `agent K JOINT`, with its own translation and
//! rotation channels sampled at the export's rate (LINEAR: lerp and slerp between samples, as
//! crowd interpolates); its bone boxes are cube meshes under the joints they follow, shared by
//! colour; the ground (two-colour checker) and the obstacles' walls are static meshes. The
//! JSON is built with `gltf-json`. Frames go to a spool as they come (memory: one frame,
//! whatever the run's length); at the end each agent's channels are read back, reduced to the
//! keys that linear interpolation needs within a tolerance if asked, and written in order.

use std::io::Write;
use std::path::Path;

use glam::{Mat4, Quat, Vec3};
use gltf::json;
use json::validation::{Checked, USize64};

use super::export::{linear, ExportCrowd, FrameSpool, Locals};
use super::output::OutputFile;
use crate::anim::skinning::SkinnedMesh;
use crate::error::{Error, Result};

/// The largest `.glb`: its lengths are 32-bit.
const GLB_MAX: u64 = u32::MAX as u64;
/// The most frames one key of a reduced channel may stand for, so that reducing stays linear
/// in the run's length.
const MAX_SPAN: usize = 64;

/// Where the bytes go.
enum Files {
    Glb(OutputFile),
    Gltf { json: OutputFile, bin: OutputFile },
}

/// An export being written: [`GltfExport::push_frame`] each frame in order, then
/// [`GltfExport::finish`]. Dropped before that, it leaves no file.
pub struct GltfExport {
    files: Files,
    /// The `.bin`'s name, which a `.gltf`'s buffer names.
    uri: Option<String>,
    crowd: ExportCrowd,
    locals: Locals,
    spool: FrameSpool,
    frame: Vec<(Vec3, Quat)>,
    reduce: Option<f32>,
    pushed: usize,
}

impl GltfExport {
    /// Starts writing `crowd` to `path`: `.glb` is one binary file, `.gltf` a JSON file and a
    /// `.bin` beside it of the same stem. The first frame's matrices (`first`, agent-major)
    /// fix each joint's scale. With `reduce`, each channel keeps only the samples that linear
    /// interpolation of the kept ones misses by more than that many metres (translations) or
    /// radians (rotations).
    pub fn create(
        path: &Path,
        crowd: &ExportCrowd,
        first: &[Mat4],
        reduce: Option<f32>,
    ) -> Result<GltfExport> {
        let joints = crowd.skeleton.len();
        let locals = Locals::new(path, &crowd.skeleton, crowd.agents, first)?;
        let glb = match path.extension().and_then(|e| e.to_str()) {
            Some("glb") => true,
            Some("gltf") => false,
            _ => {
                return Err(Error::in_file(
                    path,
                    "is neither .glb nor .gltf; give a file name ending in one of them",
                ))
            }
        };
        if let Some(tolerance) = reduce.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(Error::in_file(
                path,
                format!("a reduction tolerance of {tolerance}; give one above 0"),
            ));
        }
        let bin_path = path.with_extension("bin");
        let uri = (!glb).then(|| {
            bin_path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
        let files = if glb {
            Files::Glb(OutputFile::create(path)?)
        } else {
            Files::Gltf {
                json: OutputFile::create(path)?,
                bin: OutputFile::create(&bin_path)?,
            }
        };
        let mut export = GltfExport {
            files,
            uri,
            crowd: crowd.clone(),
            locals,
            spool: FrameSpool::create(path, crowd.agents, joints)?,
            frame: Vec::with_capacity(crowd.agents * joints),
            reduce,
            pushed: 0,
        };
        export.push_frame(first)?;
        Ok(export)
    }

    /// Adds the next frame: every agent's joint world matrices, agent-major.
    pub fn push_frame(&mut self, world: &[Mat4]) -> Result<()> {
        let path = self.files.path().to_path_buf();
        if self.pushed == self.crowd.frames {
            return Err(Error::in_file(
                &path,
                format!("has room for {} frames", self.crowd.frames),
            ));
        }
        self.frame.clear();
        self.locals.push(&path, world, &mut self.frame)?;
        self.spool.push(&self.frame)?;
        self.pushed += 1;
        Ok(())
    }

    /// The kept samples of each of agent `agent`'s channels (joint by joint, translation
    /// then rotation), from its `samples` (frame-major).
    fn keys(&self, samples: &[(Vec3, Quat)]) -> Vec<Vec<usize>> {
        let (frames, joints) = (self.crowd.frames, self.crowd.skeleton.len());
        let mut out = Vec::with_capacity(2 * joints);
        for j in 0..joints {
            let at = |f: usize| samples[f * joints + j];
            match self.reduce {
                None => {
                    out.push((0..frames).collect());
                    out.push((0..frames).collect());
                }
                Some(tolerance) => {
                    out.push(kept(frames, |a, b, i| {
                        let s = (i - a) as f32 / (b - a) as f32;
                        (at(a).0.lerp(at(b).0, s) - at(i).0).length() <= tolerance
                    }));
                    out.push(kept(frames, |a, b, i| {
                        let s = (i - a) as f32 / (b - a) as f32;
                        at(a).1.slerp(at(b).1, s).angle_between(at(i).1) <= tolerance
                    }));
                }
            }
        }
        out
    }

    /// Reduces the channels, writes the JSON and the binary data, and gives the files their
    /// names; returns the bytes written.
    pub fn finish(mut self) -> Result<u64> {
        let path = self.files.path().to_path_buf();
        let (frames, agents, joints) = (
            self.crowd.frames,
            self.crowd.agents,
            self.crowd.skeleton.len(),
        );
        if self.pushed != frames {
            return Err(Error::in_file(
                &path,
                format!(
                    "got {} of its {} frames; nothing was written",
                    self.pushed, frames
                ),
            ));
        }
        // Each channel's key count, for the layout; the keys are found again when written.
        let mut samples = Vec::new();
        let mut counts = Vec::with_capacity(2 * agents * joints);
        for agent in 0..agents {
            match self.reduce {
                None => counts.extend(std::iter::repeat_n(frames, 2 * joints)),
                Some(_) => {
                    self.spool.agent(agent, &mut samples)?;
                    counts.extend(self.keys(&samples).iter().map(Vec::len));
                }
            }
        }
        let (root, statics, bin_length) =
            layout(&self.crowd, self.locals.scales(), self.uri.clone(), &counts)?;
        let mut text = root
            .to_vec()
            .map_err(|e| Error::in_file(&path, format!("cannot write the glTF JSON: {e}")))?;
        let mut bytes = bin_length;
        match &mut self.files {
            Files::Glb(file) => {
                // JSON chunk padded with spaces, binary chunk with zeros (glTF 2.0, GLB).
                while text.len() % 4 != 0 {
                    text.push(b' ');
                }
                let total = 12 + 8 + text.len() as u64 + 8 + bin_length;
                if total > GLB_MAX {
                    return Err(Error::in_file(
                        &path,
                        format!(
                            "would be {:.1} GiB; a .glb holds at most 4 GiB: export fewer agents or frames, reduce (--reduce), or write .gltf",
                            total as f64 / f64::from(1u32 << 30)
                        ),
                    ));
                }
                let mut header = Vec::with_capacity(28);
                header.extend_from_slice(b"glTF");
                header.extend_from_slice(&2u32.to_le_bytes());
                header.extend_from_slice(&(total as u32).to_le_bytes());
                header.extend_from_slice(&(text.len() as u32).to_le_bytes());
                header.extend_from_slice(b"JSON");
                write(file, &header)?;
                write(file, &text)?;
                let mut bin_header = Vec::with_capacity(8);
                bin_header.extend_from_slice(&(bin_length as u32).to_le_bytes());
                bin_header.extend_from_slice(b"BIN\0");
                write(file, &bin_header)?;
                bytes = total;
            }
            Files::Gltf { json, .. } => {
                write(json, &text)?;
                bytes += text.len() as u64;
            }
        }
        let times: Vec<f32> = (0..frames).map(|f| f as f32 / self.crowd.fps).collect();
        let mut written = statics.len() as u64;
        write(self.files.bin(), &statics)?;
        if counts.contains(&frames) {
            write(self.files.bin(), bytemuck::cast_slice(&times))?;
            written += 4 * frames as u64;
        }
        let mut data = Vec::new();
        for agent in 0..agents {
            self.spool.agent(agent, &mut samples)?;
            let keys = self.keys(&samples);
            data.clear();
            for (c, keys) in keys.iter().enumerate() {
                let j = c / 2;
                if keys.len() != frames {
                    for &f in keys {
                        data.extend_from_slice(bytemuck::bytes_of(&times[f]));
                    }
                }
                for &f in keys {
                    let (t, r) = samples[f * joints + j];
                    if c % 2 == 0 {
                        data.extend_from_slice(bytemuck::cast_slice(&t.to_array()));
                    } else {
                        data.extend_from_slice(bytemuck::cast_slice(&r.to_array()));
                    }
                }
            }
            write(self.files.bin(), &data)?;
            written += data.len() as u64;
        }
        assert_eq!(written, bin_length, "the data fills the layout");
        match self.files {
            Files::Glb(file) => file.commit()?,
            Files::Gltf { json, bin } => {
                bin.commit()?;
                json.commit()?;
            }
        }
        Ok(bytes)
    }
}

/// The samples of a channel of `n` that linear interpolation between the kept ones needs:
/// the first and the last, and each that ends the longest run (of at most [`MAX_SPAN`]) from
/// the last kept over which `fits(a, b, i)` holds for every sample `i` between `a` and `b`.
fn kept(n: usize, fits: impl Fn(usize, usize, usize) -> bool) -> Vec<usize> {
    let mut out = vec![0];
    let mut a = 0;
    let mut b = 1;
    while b < n {
        let next = b + 1;
        if next < n && next - a <= MAX_SPAN && (a + 1..next).all(|i| fits(a, next, i)) {
            b = next;
        } else {
            out.push(b);
            a = b;
            b = a + 1;
        }
    }
    out
}

impl Files {
    /// The file the binary data goes to.
    fn bin(&mut self) -> &mut OutputFile {
        match self {
            Files::Glb(file) => file,
            Files::Gltf { bin, .. } => bin,
        }
    }

    /// The file the user named.
    fn path(&self) -> &Path {
        match self {
            Files::Glb(file) => file.path(),
            Files::Gltf { json, .. } => json.path(),
        }
    }
}

fn write(file: &mut OutputFile, bytes: &[u8]) -> Result<()> {
    file.write_all(bytes)
        .map_err(|e| file.error("the glTF data", e))
}

/// The unit cube's 24 vertices (4 a face, each face its own normal) and 36 indices.
fn cube() -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u16>) {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = positions.len() as u16;
            // Counter-clockwise seen from outside: u then v for +, v then u for -.
            let corners = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)];
            for (a, b) in corners {
                let mut p = [0.0; 3];
                p[axis] = 0.5 * sign;
                if sign > 0.0 {
                    p[u] = a;
                    p[v] = b;
                } else {
                    p[u] = b;
                    p[v] = a;
                }
                positions.push(p);
                normals.push(n);
            }
            indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    (positions, normals, indices)
}

fn pad4(bytes: &mut Vec<u8>) {
    while bytes.len() % 4 != 0 {
        bytes.push(0);
    }
}

/// Builds the JSON, each channel (agent by agent, joint by joint, translation then rotation)
/// of `counts` keys: all the frames, sampled at the shared frame times, or fewer, with times
/// of their own written before them. Returns it with the static data that opens the binary
/// data, and the data's whole length.
fn layout(
    crowd: &ExportCrowd,
    scales: &[Vec3],
    uri: Option<String>,
    counts: &[usize],
) -> Result<(json::Root, Vec<u8>, u64)> {
    let mut b = Builder::default();
    // The unit cube, for boxes and walls, where there are any.
    let cube = (!crowd.boxes.is_empty() || !crowd.walls.is_empty()).then(|| {
        let (positions, normals, indices) = cube();
        let positions_at = b.data(
            "box positions",
            bytemuck::cast_slice(&positions),
            positions.len(),
            json::accessor::Type::Vec3,
            json::accessor::ComponentType::F32,
            Some((&[-0.5; 3], &[0.5; 3])),
            Some(json::buffer::Target::ArrayBuffer),
        );
        let normals_at = b.data(
            "box normals",
            bytemuck::cast_slice(&normals),
            normals.len(),
            json::accessor::Type::Vec3,
            json::accessor::ComponentType::F32,
            None,
            Some(json::buffer::Target::ArrayBuffer),
        );
        let indices_at = b.data(
            "box indices",
            bytemuck::cast_slice(&indices),
            indices.len(),
            json::accessor::Type::Scalar,
            json::accessor::ComponentType::U16,
            None,
            Some(json::buffer::Target::ElementArrayBuffer),
        );
        (positions_at, normals_at, indices_at)
    });
    // One cube mesh per colour, shared by every box of that colour.
    let mut colors: Vec<[f32; 4]> = Vec::new();
    let mut cube_meshes = Vec::new();
    let mut cube_mesh = |b: &mut Builder, color: [f32; 4]| -> json::Index<json::Mesh> {
        if let Some(at) = colors.iter().position(|c| *c == color) {
            return cube_meshes[at];
        }
        let (positions, normals, indices) = cube.expect("the cube, for boxes and walls");
        let material = b.material(color);
        let mesh = b.mesh(
            &format!("box {}", colors.len()),
            vec![primitive(positions, normals, indices, material)],
        );
        colors.push(color);
        cube_meshes.push(mesh);
        mesh
    };
    let mut scene_nodes = Vec::new();
    if let Some(ground) = &crowd.ground {
        let mut primitives = Vec::new();
        for (cells, color) in ground.cells().iter().zip([ground.light, ground.dark]) {
            let (positions, indices) = cells;
            if positions.is_empty() {
                continue;
            }
            let half = ground.size / 2.0;
            let p = b.data(
                "ground positions",
                bytemuck::cast_slice(positions),
                positions.len(),
                json::accessor::Type::Vec3,
                json::accessor::ComponentType::F32,
                Some((&[-half, 0.0, -half], &[half, 0.0, half])),
                Some(json::buffer::Target::ArrayBuffer),
            );
            let n = b.data(
                "ground normals",
                bytemuck::cast_slice(&vec![[0.0f32, 1.0, 0.0]; positions.len()]),
                positions.len(),
                json::accessor::Type::Vec3,
                json::accessor::ComponentType::F32,
                None,
                Some(json::buffer::Target::ArrayBuffer),
            );
            let i = b.data(
                "ground indices",
                bytemuck::cast_slice(indices),
                indices.len(),
                json::accessor::Type::Scalar,
                json::accessor::ComponentType::U32,
                None,
                Some(json::buffer::Target::ElementArrayBuffer),
            );
            let material = b.material(color);
            primitives.push(primitive(p, n, i, material));
        }
        let mesh = b.mesh("ground", primitives);
        scene_nodes.push(b.node(json::Node {
            name: Some("ground".into()),
            mesh: Some(mesh),
            ..Default::default()
        }));
    }
    let skinned = match &crowd.mesh {
        Some(mesh) => Some(skinned_mesh(&mut b, mesh)?),
        None => None,
    };
    let walls: Vec<_> = crowd
        .walls
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let mesh = cube_mesh(&mut b, w.color);
            b.node(json::Node {
                name: Some(format!("wall {i}")),
                mesh: Some(mesh),
                translation: Some(w.center.to_array()),
                rotation: Some(json::scene::UnitQuaternion(
                    Quat::from_rotation_y(w.yaw).to_array(),
                )),
                scale: Some(w.size.to_array()),
                ..Default::default()
            })
        })
        .collect();
    if !walls.is_empty() {
        scene_nodes.push(b.node(json::Node {
            name: Some("walls".into()),
            children: Some(walls),
            ..Default::default()
        }));
    }
    let frames = crowd.frames;
    let duration = frames.saturating_sub(1) as f32 / crowd.fps;
    // The frame times every channel that keeps all its samples shares, if any does.
    let full = counts.contains(&frames);
    let times = full.then(|| {
        b.view_and_accessor(
            "frame times",
            frames,
            json::accessor::Type::Scalar,
            json::accessor::ComponentType::F32,
            Some((&[0.0], &[duration])),
            None,
        )
    });
    let statics = std::mem::take(&mut b.statics);
    let skeleton = &crowd.skeleton;
    let joints = skeleton.joints();
    let mut animation = json::Animation {
        extensions: None,
        extras: Default::default(),
        channels: Vec::new(),
        name: Some(format!("{} crowd", crowd.name)),
        samplers: Vec::new(),
    };
    let mut agents = Vec::with_capacity(crowd.agents);
    for agent in 0..crowd.agents {
        // Joint nodes first (their indices known before their parents list them), then
        // each joint's boxes.
        let first = b.root.nodes.len() as u32;
        for (j, joint) in joints.iter().enumerate() {
            let scale = scales[agent * joints.len() + j];
            b.node(json::Node {
                name: Some(format!("agent {agent} {}", joint.name)),
                scale: (scale != Vec3::ONE).then(|| scale.to_array()),
                ..Default::default()
            });
        }
        for (j, joint) in joints.iter().enumerate() {
            let node = json::Index::new(first + j as u32);
            let mut children: Vec<json::Index<json::Node>> = joints
                .iter()
                .enumerate()
                .filter(|(_, c)| c.parent == Some(j))
                .map(|(c, _)| json::Index::new(first + c as u32))
                .collect();
            for (k, part) in crowd.boxes.iter().enumerate().filter(|(_, p)| p.joint == j) {
                let mesh = cube_mesh(&mut b, part.color);
                children.push(b.node(json::Node {
                    name: Some(format!("agent {agent} {} box {k}", joint.name)),
                    mesh: Some(mesh),
                    translation: Some(part.center.to_array()),
                    rotation: Some(json::scene::UnitQuaternion(part.rotation.to_array())),
                    scale: Some(part.size.to_array()),
                    ..Default::default()
                }));
            }
            if !children.is_empty() {
                b.root.nodes[node.value()].children = Some(children);
            }
            let label = format!("agent {agent} {}", joint.name);
            let channel = 2 * (agent * joints.len() + j);
            let channel_data = |b: &mut Builder, part: &str, count: usize, type_| {
                let input = if count == frames {
                    times.expect("the shared frame times")
                } else {
                    b.view_and_accessor(
                        &format!("{label} {part} times"),
                        count,
                        json::accessor::Type::Scalar,
                        json::accessor::ComponentType::F32,
                        Some((&[0.0], &[duration])),
                        None,
                    )
                };
                let output = b.view_and_accessor(
                    &format!("{label} {part}"),
                    count,
                    type_,
                    json::accessor::ComponentType::F32,
                    None,
                    None,
                );
                (input, output)
            };
            let translation = channel_data(
                &mut b,
                "translation",
                counts[channel],
                json::accessor::Type::Vec3,
            );
            let rotation = channel_data(
                &mut b,
                "rotation",
                counts[channel + 1],
                json::accessor::Type::Vec4,
            );
            for ((input, output), path) in [
                (translation, json::animation::Property::Translation),
                (rotation, json::animation::Property::Rotation),
            ] {
                let sampler = json::Index::new(animation.samplers.len() as u32);
                animation.samplers.push(json::animation::Sampler {
                    extensions: None,
                    extras: Default::default(),
                    input,
                    interpolation: Checked::Valid(json::animation::Interpolation::Linear),
                    output,
                });
                animation.channels.push(json::animation::Channel {
                    sampler,
                    target: json::animation::Target {
                        extensions: None,
                        extras: Default::default(),
                        node,
                        path: Checked::Valid(path),
                    },
                    extensions: None,
                    extras: Default::default(),
                });
            }
        }
        let roots: Vec<_> = joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.parent.is_none())
            .map(|(j, _)| json::Index::new(first + j as u32))
            .collect();
        agents.push(b.node(json::Node {
            name: Some(format!("agent {agent}")),
            children: Some(roots),
            ..Default::default()
        }));
        if let Some((mesh, inverse_binds)) = skinned {
            // A skinned mesh node stays at the scene's root: its own transform is unused.
            let skin = b.root.push(json::Skin {
                extensions: None,
                extras: Default::default(),
                inverse_bind_matrices: Some(inverse_binds),
                joints: (0..joints.len() as u32)
                    .map(|j| json::Index::new(first + j))
                    .collect(),
                name: Some(format!("agent {agent} skin")),
                skeleton: None,
            });
            scene_nodes.push(b.node(json::Node {
                name: Some(format!("agent {agent} mesh")),
                mesh: Some(mesh),
                skin: Some(skin),
                ..Default::default()
            }));
        }
    }
    scene_nodes.push(b.node(json::Node {
        name: Some("agents".into()),
        children: Some(agents),
        ..Default::default()
    }));
    let bin_length = b.offset;
    let mut root = b.root;
    root.animations.push(animation);
    root.buffers.push(json::Buffer {
        byte_length: USize64(bin_length),
        name: Some("crowd data".into()),
        uri,
        extensions: None,
        extras: Default::default(),
    });
    root.scenes.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(crowd.name.to_string()),
        nodes: scene_nodes,
    });
    root.scene = Some(json::Index::new(0));
    root.asset = json::Asset {
        generator: Some(format!("crowd {}", env!("CARGO_PKG_VERSION"))),
        ..Default::default()
    };
    Ok((root, statics, bin_length))
}

/// The mesh every agent wears, with its material and texture, among the static data; and
/// the accessor of its inverse bind matrices, which every agent's skin shares.
fn skinned_mesh(
    b: &mut Builder,
    mesh: &SkinnedMesh,
) -> Result<(json::Index<json::Mesh>, json::Index<json::Accessor>)> {
    use json::accessor::{ComponentType as C, Type as T};
    use json::buffer::Target::{ArrayBuffer, ElementArrayBuffer};
    let n = mesh.positions.len();
    let floats3 = |v: &[Vec3]| -> Vec<[f32; 3]> { v.iter().map(|p| p.to_array()).collect() };
    let (points, normal_values) = (floats3(&mesh.positions), floats3(&mesh.normals));
    let uv_values: Vec<[f32; 2]> = mesh.uvs.iter().map(|p| p.to_array()).collect();
    let (lo, hi) = mesh.positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let positions = b.data(
        "mesh positions",
        bytemuck::cast_slice(&points),
        n,
        T::Vec3,
        C::F32,
        Some((&lo.to_array(), &hi.to_array())),
        Some(ArrayBuffer),
    );
    let normals = b.data(
        "mesh normals",
        bytemuck::cast_slice(&normal_values),
        n,
        T::Vec3,
        C::F32,
        None,
        Some(ArrayBuffer),
    );
    let uvs = b.data(
        "mesh uvs",
        bytemuck::cast_slice(&uv_values),
        n,
        T::Vec2,
        C::F32,
        None,
        Some(ArrayBuffer),
    );
    let joints = b.data(
        "mesh joints",
        bytemuck::cast_slice(&mesh.joints),
        n,
        T::Vec4,
        C::U16,
        None,
        Some(ArrayBuffer),
    );
    let weights = b.data(
        "mesh weights",
        bytemuck::cast_slice(&mesh.weights),
        n,
        T::Vec4,
        C::F32,
        None,
        Some(ArrayBuffer),
    );
    let indices = b.data(
        "mesh indices",
        bytemuck::cast_slice(&mesh.indices),
        mesh.indices.len(),
        T::Scalar,
        C::U32,
        None,
        Some(ElementArrayBuffer),
    );
    let binds: Vec<[f32; 16]> = mesh.inverse_bind.iter().map(Mat4::to_cols_array).collect();
    let inverse_binds = b.data(
        "inverse bind matrices",
        bytemuck::cast_slice(&binds),
        binds.len(),
        T::Mat4,
        C::F32,
        None,
        None,
    );
    let material = b.material_linear(mesh.base_color);
    if let Some(texture) = &mesh.texture {
        let mut png_bytes = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut png_bytes, texture.width, texture.height);
            encoder.set_color(png::ColorType::Rgba);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder
                .write_header()
                .map_err(|e| Error::Invalid(format!("cannot encode the mesh's texture: {e}")))?;
            writer
                .write_image_data(&texture.rgba)
                .map_err(|e| Error::Invalid(format!("cannot encode the mesh's texture: {e}")))?;
        }
        let view = b.image_view(&png_bytes);
        let image = b.root.push(json::Image {
            buffer_view: Some(view),
            mime_type: Some(json::image::MimeType("image/png".into())),
            name: Some("mesh texture".into()),
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        let sampler = b.root.push(json::texture::Sampler {
            mag_filter: Some(Checked::Valid(json::texture::MagFilter::Linear)),
            min_filter: Some(Checked::Valid(json::texture::MinFilter::LinearMipmapLinear)),
            ..Default::default()
        });
        let texture = b.root.push(json::Texture {
            name: Some("mesh texture".into()),
            sampler: Some(sampler),
            source: image,
            extensions: None,
            extras: Default::default(),
        });
        b.root.materials[material.value()]
            .pbr_metallic_roughness
            .base_color_texture = Some(json::texture::Info {
            index: texture,
            tex_coord: 0,
            extensions: None,
            extras: Default::default(),
        });
    }
    let mut attributes = std::collections::BTreeMap::new();
    for (semantic, accessor) in [
        (json::mesh::Semantic::Positions, positions),
        (json::mesh::Semantic::Normals, normals),
        (json::mesh::Semantic::TexCoords(0), uvs),
        (json::mesh::Semantic::Joints(0), joints),
        (json::mesh::Semantic::Weights(0), weights),
    ] {
        attributes.insert(Checked::Valid(semantic), accessor);
    }
    let primitive = json::mesh::Primitive {
        attributes,
        extensions: None,
        extras: Default::default(),
        indices: Some(indices),
        material: Some(material),
        mode: Checked::Valid(json::mesh::Mode::Triangles),
        targets: None,
    };
    Ok((b.mesh("character", vec![primitive]), inverse_binds))
}

fn primitive(
    positions: json::Index<json::Accessor>,
    normals: json::Index<json::Accessor>,
    indices: json::Index<json::Accessor>,
    material: json::Index<json::Material>,
) -> json::mesh::Primitive {
    let mut attributes = std::collections::BTreeMap::new();
    attributes.insert(Checked::Valid(json::mesh::Semantic::Positions), positions);
    attributes.insert(Checked::Valid(json::mesh::Semantic::Normals), normals);
    json::mesh::Primitive {
        attributes,
        extensions: None,
        extras: Default::default(),
        indices: Some(indices),
        material: Some(material),
        mode: Checked::Valid(json::mesh::Mode::Triangles),
        targets: None,
    }
}

/// The JSON as it grows, the static data (meshes, images) that opens the binary data, and
/// the binary data's length so far.
#[derive(Default)]
struct Builder {
    root: json::Root,
    statics: Vec<u8>,
    offset: u64,
}

impl Builder {
    /// A view of `bytes`, written among the static data, and an accessor of it.
    #[allow(clippy::too_many_arguments)]
    fn data(
        &mut self,
        name: &str,
        bytes: &[u8],
        count: usize,
        type_: json::accessor::Type,
        component: json::accessor::ComponentType,
        bounds: Option<(&[f32], &[f32])>,
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::Accessor> {
        assert_eq!(
            self.offset,
            self.statics.len() as u64,
            "static data comes first"
        );
        let accessor = self.view_and_accessor(name, count, type_, component, bounds, target);
        assert_eq!(self.offset - self.statics.len() as u64, bytes.len() as u64);
        self.statics.extend_from_slice(bytes);
        pad4(&mut self.statics);
        self.offset = self.statics.len() as u64;
        accessor
    }

    /// A view of `bytes` of an image, written among the static data.
    fn image_view(&mut self, bytes: &[u8]) -> json::Index<json::buffer::View> {
        let view = self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(self.offset)),
            byte_stride: None,
            name: Some("texture".into()),
            target: None,
            extensions: None,
            extras: Default::default(),
        });
        self.statics.extend_from_slice(bytes);
        pad4(&mut self.statics);
        self.offset = self.statics.len() as u64;
        view
    }

    /// A view of the next `bytes` of the binary data and an accessor of all of it.
    fn view_and_accessor(
        &mut self,
        name: &str,
        count: usize,
        type_: json::accessor::Type,
        component: json::accessor::ComponentType,
        bounds: Option<(&[f32], &[f32])>,
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::Accessor> {
        let bytes = (count * type_.multiplicity() * component.size()) as u64;
        let view = self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64(bytes),
            byte_offset: Some(USize64(self.offset)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: Default::default(),
        });
        self.offset += bytes;
        let (min, max) = match bounds {
            Some((lo, hi)) => (Some(json::Value::from(lo)), Some(json::Value::from(hi))),
            None => (None, None),
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64(count as u64),
            component_type: Checked::Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(type_),
            min,
            max,
            name: Some(name.to_string()),
            normalized: false,
            sparse: None,
        })
    }

    fn material(&mut self, color: [f32; 4]) -> json::Index<json::Material> {
        self.material_linear(linear(color))
    }

    /// A material of a base colour already in linear values.
    fn material_linear(&mut self, color: [f32; 4]) -> json::Index<json::Material> {
        let name = format!("colour {}", self.root.materials.len());
        self.root.push(json::Material {
            name: Some(name),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(color),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.9),
                ..Default::default()
            },
            ..Default::default()
        })
    }

    fn mesh(
        &mut self,
        name: &str,
        primitives: Vec<json::mesh::Primitive>,
    ) -> json::Index<json::Mesh> {
        self.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(name.to_string()),
            primitives,
            weights: None,
        })
    }

    fn node(&mut self, node: json::Node) -> json::Index<json::Node> {
        self.root.push(node)
    }
}
