//! USD export of an animated crowd: a `.usda` text layer in the UsdSkel schema, Y up, metres.
//!
//! Every agent is a `SkelRoot` (`/Crowd/Agents/Agent_K`) holding a `Skeleton` that inherits
//! the one `HumanSkeleton` class (joints, bind and rest transforms: shared, not repeated), a
//! `SkelAnimation` with the agent's translations and rotations sampled at each frame (USD
//! interpolates them linearly, rotations by slerp), and its body as one `Mesh` bound with
//! `SkelBindingAPI` that inherits its topology from `HumanBody`: the bone boxes skinned
//! rigidly, or a glTF character's mesh with its texture. The ground and the walls are plain
//! meshes and cubes.
//!
//! Written as text by hand: the Rust USD crates either need a newer compiler than stable here
//! (openusd 0.8) or hold the whole layer in memory, and a crowd's samples are written agent by
//! agent while they are computed frame by frame. Frames go to a spool file beside the output as
//! they come (memory: one frame), and each agent's samples are read back from it at the end.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use glam::{Mat4, Quat, Vec3};

use super::export::{linear, ExportCrowd, FrameSpool, JointBox, Locals};
use super::output::OutputFile;
use crate::anim::skeleton::Skeleton;
use crate::anim::skinning::{SkinnedMesh, Texture};
use crate::error::{Error, Result};

/// An export being written: [`UsdExport::push_frame`] each frame in order, then
/// [`UsdExport::finish`]. Dropped before that, it leaves no file.
pub struct UsdExport {
    file: OutputFile,
    spool: FrameSpool,
    locals: Locals,
    frame: Vec<(Vec3, Quat)>,
    /// Where the mesh's texture goes, and the texture.
    texture: Option<(PathBuf, Texture)>,
    /// Each agent's uniform scale, carried by its `SkelRoot` (USD's `scales` are halfs,
    /// too coarse for a body's size); 1 where the agent does not scale.
    agent_scales: Vec<f32>,
    joint_paths: Vec<String>,
    agents: usize,
    joints: usize,
    frames: usize,
    pushed: usize,
    text_bytes: u64,
}

impl UsdExport {
    /// Starts writing `crowd` to `path` (a `.usda`), its first frame's matrices `first`
    /// (agent-major) fixing each joint's scale.
    pub fn create(path: &Path, crowd: &ExportCrowd, first: &[Mat4]) -> Result<UsdExport> {
        if path.extension().and_then(|e| e.to_str()) != Some("usda") {
            return Err(Error::in_file(
                path,
                "is not a .usda; give a file name ending in .usda",
            ));
        }
        let locals = Locals::new(path, &crowd.skeleton, crowd.agents, first)?;
        let joints = crowd.skeleton.len();
        let roots: Vec<usize> = (0..joints)
            .filter(|&j| crowd.skeleton.joints()[j].parent.is_none())
            .collect();
        let mut agent_scales = Vec::with_capacity(crowd.agents);
        for agent in 0..crowd.agents {
            let scales = &locals.scales()[agent * joints..(agent + 1) * joints];
            let s = scales[roots[0]].x;
            let uniform = |v: Vec3| (v - Vec3::splat(s)).abs().max_element() <= 1e-6 * s;
            let others_one = (0..joints)
                .filter(|j| !roots.contains(j))
                .all(|j| scales[j] == Vec3::ONE);
            if !(roots.iter().all(|&r| uniform(scales[r])) && others_one) {
                return Err(Error::in_file(
                    path,
                    format!("agent {agent}: its joints scale other than its whole body; USD export takes a uniform body scale only (export to .glb)"),
                ));
            }
            agent_scales.push(s);
        }
        let mut file = OutputFile::create(path)?;
        let joint_paths = joint_paths(&crowd.skeleton);
        // The mesh's texture goes beside the layer, written once the layer is.
        let texture = crowd
            .mesh
            .as_ref()
            .and_then(|m| m.texture.clone())
            .map(|t| {
                let mut name = path.file_stem().unwrap_or_default().to_os_string();
                name.push("_texture.png");
                (path.with_file_name(name), t)
            });
        let texture_name = texture
            .as_ref()
            .and_then(|(p, _)| p.file_name())
            .map(|n| n.to_string_lossy().into_owned());
        let head = header(crowd, &joint_paths, texture_name.as_deref());
        file.write_all(head.as_bytes())
            .map_err(|e| file.error("the USD layer", e))?;
        let spool = FrameSpool::create(path, crowd.agents, joints)?;
        let mut export = UsdExport {
            file,
            spool,
            locals,
            frame: Vec::with_capacity(crowd.agents * joints),
            texture,
            agent_scales,
            joint_paths,
            agents: crowd.agents,
            joints,
            frames: crowd.frames,
            pushed: 0,
            text_bytes: head.len() as u64,
        };
        export.push_frame(first)?;
        Ok(export)
    }

    /// Adds the next frame: every agent's joint world matrices, agent-major.
    pub fn push_frame(&mut self, world: &[Mat4]) -> Result<()> {
        let path = self.file.path().to_path_buf();
        if self.pushed == self.frames {
            return Err(Error::in_file(
                &path,
                format!("has room for {} frames", self.frames),
            ));
        }
        self.frame.clear();
        self.locals.push(&path, world, &mut self.frame)?;
        self.spool.push(&self.frame)?;
        self.pushed += 1;
        Ok(())
    }

    /// Writes every agent's prims from the spool and gives the file its name.
    pub fn finish(mut self) -> Result<u64> {
        let path = self.file.path().to_path_buf();
        if self.pushed != self.frames {
            return Err(Error::in_file(
                &path,
                format!(
                    "got {} of its {} frames; nothing was written",
                    self.pushed, self.frames
                ),
            ));
        }
        let mut out = String::from("    def Xform \"Agents\"\n    {\n");
        let mut samples = Vec::new();
        let mut frames: Vec<Vec<(Vec3, Quat)>> = Vec::with_capacity(self.frames);
        for agent in 0..self.agents {
            self.spool.agent(agent, &mut samples)?;
            frames.clear();
            frames.extend(samples.chunks_exact(self.joints).map(<[_]>::to_vec));
            self.agent(&mut out, agent, &frames);
            self.write(&out)?;
            out.clear();
        }
        out.push_str("    }\n}\n");
        self.write(&out)?;
        let mut bytes = self.text_bytes;
        if let Some((texture_path, texture)) = &self.texture {
            super::output::write_png(texture_path, texture.width, texture.height, &texture.rgba)?;
            bytes += std::fs::metadata(texture_path).map_or(0, |m| m.len());
        }
        self.file.commit()?;
        Ok(bytes)
    }

    fn write(&mut self, text: &str) -> Result<()> {
        self.text_bytes += text.len() as u64;
        self.file
            .write_all(text.as_bytes())
            .map_err(|e| self.file.error("the USD layer", e))
    }

    /// Agent `agent`'s prims, its `samples` per frame per joint.
    fn agent(&self, out: &mut String, agent: usize, samples: &[Vec<(Vec3, Quat)>]) {
        let scale = self.agent_scales[agent];
        let joints = self.joint_paths.join("\", \"");
        let _ = write!(
            out,
            "        def SkelRoot \"Agent_{agent}\" (\n            prepend apiSchemas = [\"SkelBindingAPI\"]\n        )\n        {{\n"
        );
        if scale != 1.0 {
            let _ = write!(
                out,
                "            float3 xformOp:scale = ({scale}, {scale}, {scale})\n            uniform token[] xformOpOrder = [\"xformOp:scale\"]\n"
            );
        }
        let _ = write!(
            out,
            "            rel skel:skeleton = <Skeleton>\n\n            def Skeleton \"Skeleton\" (\n                prepend apiSchemas = [\"SkelBindingAPI\"]\n                inherits = </HumanSkeleton>\n            )\n            {{\n                rel skel:animationSource = <../Animation>\n            }}\n\n"
        );
        let _ = write!(
            out,
            "            def SkelAnimation \"Animation\"\n            {{\n                uniform token[] joints = [\"{joints}\"]\n                float3[] translations.timeSamples = {{\n"
        );
        let roots = |j: usize| self.locals_is_root(j);
        for (f, frame) in samples.iter().enumerate() {
            let _ = write!(out, "                    {f}: [");
            for (j, (t, _)) in frame.iter().enumerate() {
                // The SkelRoot carries the body's scale: a root's translation is in its frame.
                let t = if roots(j) { *t / scale } else { *t };
                let sep = if j == 0 { "" } else { ", " };
                let _ = write!(out, "{sep}({}, {}, {})", t.x, t.y, t.z);
            }
            out.push_str("],\n");
        }
        out.push_str("                }\n                quatf[] rotations.timeSamples = {\n");
        for (f, frame) in samples.iter().enumerate() {
            let _ = write!(out, "                    {f}: [");
            for (j, (_, r)) in frame.iter().enumerate() {
                let sep = if j == 0 { "" } else { ", " };
                // USD writes a quaternion real part first.
                let _ = write!(out, "{sep}({}, {}, {}, {})", r.w, r.x, r.y, r.z);
            }
            out.push_str("],\n");
        }
        // Every joint's scale is 1 (an agent's size is its SkelRoot's); UsdSkel wants all
        // three parts authored.
        let _ = write!(
            out,
            "                }}\n                half3[] scales = [{}]\n            }}\n\n",
            list(0..self.joints, |_| "(1, 1, 1)".to_string())
        );
        let _ = write!(
            out,
            "            def Mesh \"Body\" (\n                prepend apiSchemas = [\"SkelBindingAPI\"]\n                inherits = </HumanBody>\n            )\n            {{\n                rel skel:skeleton = <../Skeleton>\n            }}\n        }}\n"
        );
    }

    fn locals_is_root(&self, j: usize) -> bool {
        !self.joint_paths[j].contains('/')
    }
}

/// A name USD takes as a path element: letters, digits and `_`, not starting with a digit.
fn usd_name(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out
}

/// Each joint's path from its root (`pelvis/spine/chest`), its names made USD names, kept
/// apart among siblings.
fn joint_paths(skeleton: &Skeleton) -> Vec<String> {
    let mut paths: Vec<String> = Vec::with_capacity(skeleton.len());
    for joint in skeleton.joints() {
        let base = usd_name(&joint.name);
        let parent = joint.parent.map(|p| paths[p].clone());
        let full = |name: &str| match &parent {
            Some(p) => format!("{p}/{name}"),
            None => name.to_string(),
        };
        let mut name = base.clone();
        let mut n = 1;
        while paths.contains(&full(&name)) {
            name = format!("{base}_{n}");
            n += 1;
        }
        paths.push(full(&name));
    }
    paths
}

fn matrix(m: &Mat4) -> String {
    // USD's matrices are row-vector: each row is one of glam's columns.
    let c = m.to_cols_array_2d();
    let row = |r: [f32; 4]| format!("({}, {}, {}, {})", r[0], r[1], r[2], r[3]);
    format!(
        "({}, {}, {}, {})",
        row(c[0]),
        row(c[1]),
        row(c[2]),
        row(c[3])
    )
}

/// The unit cube's 8 corners and its 6 faces, counter-clockwise from outside.
const CUBE_CORNERS: [[f32; 3]; 8] = [
    [-0.5, -0.5, -0.5],
    [0.5, -0.5, -0.5],
    [-0.5, 0.5, -0.5],
    [0.5, 0.5, -0.5],
    [-0.5, -0.5, 0.5],
    [0.5, -0.5, 0.5],
    [-0.5, 0.5, 0.5],
    [0.5, 0.5, 0.5],
];
const CUBE_FACES: [[usize; 4]; 6] = [
    [1, 3, 7, 5],
    [0, 4, 6, 2],
    [3, 2, 6, 7],
    [5, 4, 0, 1],
    [6, 4, 5, 7],
    [2, 3, 1, 0],
];

fn list<T>(items: impl IntoIterator<Item = T>, f: impl Fn(T) -> String) -> String {
    items.into_iter().map(f).collect::<Vec<_>>().join(", ")
}

fn color(c: [f32; 4]) -> String {
    let c = linear(c);
    format!("({}, {}, {})", c[0], c[1], c[2])
}

/// The layer's metadata, the shared skeleton and boxes classes, the ground and the walls.
fn header(crowd: &ExportCrowd, joint_paths: &[String], texture: Option<&str>) -> String {
    let skeleton = &crowd.skeleton;
    let rest: Vec<Mat4> = skeleton.joints().iter().map(|j| j.rest.to_mat4()).collect();
    // The joints' world transforms the body was bound in: a mesh's own (its inverse binds'
    // inverses), or the rest pose the boxes are placed in.
    let bind: Vec<Mat4> = match &crowd.mesh {
        Some(mesh) => mesh.inverse_bind.iter().map(Mat4::inverse).collect(),
        None => {
            let mut bind: Vec<Mat4> = Vec::with_capacity(rest.len());
            for (j, joint) in skeleton.joints().iter().enumerate() {
                let m = match joint.parent {
                    Some(p) => bind[p] * rest[j],
                    None => rest[j],
                };
                bind.push(m);
            }
            bind
        }
    };
    let mut out = String::new();
    let end = crowd.frames.saturating_sub(1);
    let _ = write!(
        out,
        "#usda 1.0\n(\n    defaultPrim = \"Crowd\"\n    doc = \"{} crowd: {} agents, {} frames at {} fps\"\n    metersPerUnit = 1\n    upAxis = \"Y\"\n    startTimeCode = 0\n    endTimeCode = {end}\n    timeCodesPerSecond = {}\n    framesPerSecond = {}\n)\n\n",
        crowd.name.replace('"', "'"),
        crowd.agents,
        crowd.frames,
        crowd.fps,
        crowd.fps,
        crowd.fps
    );
    let joints = joint_paths.join("\", \"");
    let _ = write!(
        out,
        "class Skeleton \"HumanSkeleton\"\n{{\n    uniform token[] joints = [\"{joints}\"]\n    uniform matrix4d[] bindTransforms = [{}]\n    uniform matrix4d[] restTransforms = [{}]\n}}\n\n",
        list(&bind, matrix),
        list(&rest, matrix)
    );
    match &crowd.mesh {
        Some(mesh) => out.push_str(&mesh_class(mesh)),
        None => out.push_str(&boxes_class(&crowd.boxes, &bind)),
    }
    out.push_str("def Xform \"Crowd\" (\n    kind = \"assembly\"\n)\n{\n");
    if let Some(mesh) = &crowd.mesh {
        out.push_str(&look(mesh, texture));
    }
    if let Some(ground) = &crowd.ground {
        let half = ground.size / 2.0;
        let cells = ground.cells();
        for ((name, c), (points, _)) in [("GroundLight", ground.light), ("GroundDark", ground.dark)]
            .into_iter()
            .zip(&cells)
        {
            if points.is_empty() {
                continue;
            }
            let quads = points.len() / 4;
            let _ = write!(
                out,
                "    def Mesh \"{name}\"\n    {{\n        float3[] extent = [(-{half}, 0, -{half}), ({half}, 0, {half})]\n        int[] faceVertexCounts = [{}]\n        int[] faceVertexIndices = [{}]\n        point3f[] points = [{}]\n        color3f[] primvars:displayColor = [{}]\n        uniform token subdivisionScheme = \"none\"\n    }}\n",
                list(0..quads, |_| "4".to_string()),
                list(0..points.len(), |i| i.to_string()),
                list(points, |p| format!("({}, {}, {})", p[0], p[1], p[2])),
                color(c)
            );
        }
    }
    if !crowd.walls.is_empty() {
        out.push_str("    def Xform \"Walls\"\n    {\n");
        for (i, w) in crowd.walls.iter().enumerate() {
            let q = Quat::from_rotation_y(w.yaw);
            let _ = write!(
                out,
                "        def Cube \"Wall_{i}\"\n        {{\n            double size = 1\n            color3f[] primvars:displayColor = [{}]\n            float3 xformOp:translate = ({}, {}, {})\n            quatf xformOp:orient = ({}, {}, {}, {})\n            float3 xformOp:scale = ({}, {}, {})\n            uniform token[] xformOpOrder = [\"xformOp:translate\", \"xformOp:orient\", \"xformOp:scale\"]\n        }}\n",
                color(w.color),
                w.center.x, w.center.y, w.center.z,
                q.w, q.x, q.y, q.z,
                w.size.x, w.size.y, w.size.z
            );
        }
        out.push_str("    }\n");
    }
    out
}

/// The boxes of a body as one mesh in the skeleton's bind pose, each box's 8 corners bound
/// rigidly to its joint, coloured per face.
fn boxes_class(boxes: &[JointBox], bind: &[Mat4]) -> String {
    let mut points = Vec::new();
    let mut indices = Vec::new();
    let mut joints = Vec::new();
    let mut colors = Vec::new();
    for b in boxes {
        let base = points.len();
        for c in CUBE_CORNERS {
            let local = b.center + b.rotation * (b.size * Vec3::from(c));
            points.push(bind[b.joint].transform_point3(local));
            joints.push(b.joint);
        }
        for face in CUBE_FACES {
            indices.extend(face.iter().map(|i| base + i));
            colors.push(b.color);
        }
    }
    let (lo, hi) = points.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let (lo, hi) = if points.is_empty() {
        (Vec3::ZERO, Vec3::ZERO)
    } else {
        (lo, hi)
    };
    format!(
        "class Mesh \"HumanBody\"\n{{\n    float3[] extent = [({}, {}, {}), ({}, {}, {})]\n    int[] faceVertexCounts = [{}]\n    int[] faceVertexIndices = [{}]\n    point3f[] points = [{}]\n    color3f[] primvars:displayColor = [{}] (\n        interpolation = \"uniform\"\n    )\n    int[] primvars:skel:jointIndices = [{}] (\n        elementSize = 1\n        interpolation = \"vertex\"\n    )\n    float[] primvars:skel:jointWeights = [{}] (\n        elementSize = 1\n        interpolation = \"vertex\"\n    )\n    matrix4d primvars:skel:geomBindTransform = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))\n    uniform token subdivisionScheme = \"none\"\n}}\n\n",
        lo.x, lo.y, lo.z, hi.x, hi.y, hi.z,
        list(0..boxes.len() * 6, |_| "4".to_string()),
        list(&indices, |i| i.to_string()),
        list(&points, |p| format!("({}, {}, {})", p.x, p.y, p.z)),
        list(&colors, |c| color(*c)),
        list(&joints, |j| j.to_string()),
        list(0..joints.len(), |_| "1".to_string())
    )
}

/// A skinned mesh in its bind pose, up to four joints a vertex, wearing the `Character`
/// material.
fn mesh_class(mesh: &SkinnedMesh) -> String {
    let (lo, hi) = mesh.positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let vec3 = |p: &Vec3| format!("({}, {}, {})", p.x, p.y, p.z);
    format!(
        "class Mesh \"HumanBody\" (\n    prepend apiSchemas = [\"MaterialBindingAPI\"]\n)\n{{\n    float3[] extent = [({}, {}, {}), ({}, {}, {})]\n    int[] faceVertexCounts = [{}]\n    int[] faceVertexIndices = [{}]\n    point3f[] points = [{}]\n    normal3f[] normals = [{}] (\n        interpolation = \"vertex\"\n    )\n    texCoord2f[] primvars:st = [{}] (\n        interpolation = \"vertex\"\n    )\n    int[] primvars:skel:jointIndices = [{}] (\n        elementSize = 4\n        interpolation = \"vertex\"\n    )\n    float[] primvars:skel:jointWeights = [{}] (\n        elementSize = 4\n        interpolation = \"vertex\"\n    )\n    matrix4d primvars:skel:geomBindTransform = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))\n    rel material:binding = </Crowd/Looks/Character>\n    uniform token subdivisionScheme = \"none\"\n}}\n\n",
        lo.x, lo.y, lo.z, hi.x, hi.y, hi.z,
        list(0..mesh.indices.len() / 3, |_| "3".to_string()),
        list(&mesh.indices, |i| i.to_string()),
        list(&mesh.positions, vec3),
        list(&mesh.normals, vec3),
        list(&mesh.uvs, |uv| format!("({}, {})", uv.x, 1.0 - uv.y)),
        list(mesh.joints.iter().flatten(), |j| j.to_string()),
        list(mesh.weights.iter().flatten(), |w| w.to_string())
    )
}

/// The mesh's material: a preview surface of its base colour, times its texture (the file
/// `texture`, beside the layer) where it has one.
fn look(mesh: &SkinnedMesh, texture: Option<&str>) -> String {
    let [r, g, b, a] = mesh.base_color;
    let root = "/Crowd/Looks/Character";
    let mut out = format!(
        "    def Scope \"Looks\"\n    {{\n        def Material \"Character\"\n        {{\n            token outputs:surface.connect = <{root}/Surface.outputs:surface>\n\n            def Shader \"Surface\"\n            {{\n                uniform token info:id = \"UsdPreviewSurface\"\n"
    );
    match texture {
        Some(file) => {
            let _ = write!(
                out,
                "                color3f inputs:diffuseColor.connect = <{root}/Texture.outputs:rgb>\n                float inputs:roughness = 0.8\n                token outputs:surface\n            }}\n\n            def Shader \"Texture\"\n            {{\n                uniform token info:id = \"UsdUVTexture\"\n                asset inputs:file = @./{file}@\n                float4 inputs:scale = ({r}, {g}, {b}, {a})\n                float2 inputs:st.connect = <{root}/St.outputs:result>\n                token inputs:sourceColorSpace = \"sRGB\"\n                float3 outputs:rgb\n            }}\n\n            def Shader \"St\"\n            {{\n                uniform token info:id = \"UsdPrimvarReader_float2\"\n                string inputs:varname = \"st\"\n                float2 outputs:result\n            }}\n"
            );
        }
        None => {
            let _ = write!(
                out,
                "                color3f inputs:diffuseColor = ({r}, {g}, {b})\n                float inputs:roughness = 0.8\n                token outputs:surface\n            }}\n"
            );
        }
    }
    out.push_str("        }\n    }\n");
    out
}
