//! Options shared by several commands, and the checks they share.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};

use super::values;
use crowd::anim::clip::Clip;
use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::anim::skeleton::Skeleton;
use crowd::anim::skinning::SkinnedMesh;
use crowd::asset;
use crowd::asset::import::{ImportOptions, UpAxis};
use crowd::asset::recording::{Recording, RecordingHeader, RecordingWriter};
use crowd::render::crowd_scene::{CrowdScene, Replay, StepsOn};
use crowd::render::lod::LodSettings;
use crowd::render::scene::CameraRig;
use crowd::sim::scenario::Simulation;
use crowd::sim::walkers::Walkers;
use crowd::vk::{GpuContext, GpuOptions};

/// Vulkan options shared by the commands that use the GPU.
#[derive(clap::Args, Clone)]
pub struct GpuArgs {
    /// Vulkan device to use: the first whose name contains this (default: a real GPU if there
    /// is one, else lavapipe). Also CROWD_DEVICE.
    #[arg(long)]
    pub device: Option<String>,
    /// Turn on the Khronos validation layer with synchronization validation; any validation
    /// error makes the command fail. Also CROWD_VALIDATION=1.
    #[arg(long)]
    pub validation: bool,
}

impl GpuArgs {
    pub fn options(&self) -> GpuOptions {
        let env = GpuOptions::from_env();
        GpuOptions {
            validation: self.validation || env.validation,
            device: self.device.clone().or(env.device),
            pipeline_cache: env.pipeline_cache,
        }
    }
}

/// How to read glTF and BVH files.
#[derive(clap::Args, Clone)]
pub struct ImportArgs {
    /// Animation to use, by name or index, in files with several (glTF).
    #[arg(long)]
    pub anim: Option<String>,
    /// Metres per file unit (default: 1 for glTF; for BVH chosen from the skeleton's height:
    /// 0.01 for centimetres, 0.056444 for CMU units).
    #[arg(long, allow_hyphen_values = true, value_parser = values::number(1e-6, 1e6, "metres per unit"))]
    pub scale: Option<f32>,
    /// The file's up axis.
    #[arg(long, value_enum, default_value = "y")]
    pub up: Up,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Up {
    Y,
    Z,
}

impl ImportArgs {
    pub fn options(&self) -> ImportOptions {
        ImportOptions {
            animation: self.anim.clone(),
            scale: self.scale,
            up: match self.up {
                Up::Y => UpAxis::Y,
                Up::Z => UpAxis::Z,
            },
        }
    }
}

/// The clips a crowd plays.
#[derive(clap::Args, Clone)]
pub struct ClipArgs {
    /// Clips the crowd plays: shipped names (walk, run, greet, box, jump, idle) or files (keyframe
    /// XML, .glb, .gltf, .bvh), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "walk,run")]
    pub clips: Vec<String>,
    /// One clip file for the whole crowd (the same as --clips FILE).
    #[arg(long, conflicts_with = "clips", value_parser = values::name_or_path)]
    pub clip: Option<String>,
    #[command(flatten)]
    pub import: ImportArgs,
}

/// How bodies are drawn, for `crowd render` and `crowd view`.
#[derive(clap::Args, Clone)]
pub struct LookArgs {
    /// How bodies look: a glTF clip file's skinned mesh (the default when it has one), or
    /// bone boxes (the keyframed humanoid's look).
    #[arg(long, value_enum)]
    pub look: Option<Look>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum Look {
    Mesh,
    Boxes,
}

impl LookArgs {
    /// The skinned mesh the bodies are drawn as: the first clip file's, unless `--look boxes`
    /// or it is not a glTF file with one (then, asked for with `--look mesh`, an error).
    pub fn mesh(&self, clips: &ClipArgs, skeleton: &Skeleton) -> Result<Option<SkinnedMesh>> {
        let first = clips.names().into_iter().next().unwrap_or_default();
        let path = std::path::Path::new(&first);
        let gltf = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf"));
        match (self.look, gltf) {
            (Some(Look::Boxes), _) => Ok(None),
            (Some(Look::Mesh), false) => bail!(
                "--look mesh: {first} has no mesh (meshes come from glTF files); drop --look or use --look boxes"
            ),
            (look, true) => match crowd::asset::mesh::load(path, skeleton) {
                Ok(mesh) => {
                    for note in &mesh.notes {
                        eprintln!("note: {}: {note}", path.display());
                    }
                    Ok(Some(mesh))
                }
                Err(e) if look.is_none() => {
                    eprintln!("drawing bone boxes: {e}");
                    Ok(None)
                }
                Err(e) => Err(anyhow::Error::new(e).context("--look mesh")),
            },
            (None, false) => Ok(None),
        }
    }
}

impl ClipArgs {
    pub fn names(&self) -> Vec<String> {
        match &self.clip {
            Some(c) => vec![c.clone()],
            None => self.clips.clone(),
        }
    }

    pub fn load(&self) -> Result<(Skeleton, Vec<Clip>)> {
        asset::load_crowd_clips(&self.names(), &self.import.options()).context("--clips")
    }
}

/// How the crowd's speeds are set.
#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum Speeds {
    /// Each agent plays one of the clips at its own fixed rate, in a straight line.
    Clips,
    /// A walking crowd on a gait: each agent's desired speed rises from standing to its own
    /// peak (0.8 to 4.2 m/s) and falls back, every 16 s, along a ring around the centre; the
    /// gait follows it, idle to walk to run, feet planted.
    Wave,
}

/// Where the crowd's speeds come from, and the gait of a walking crowd.
#[derive(clap::Args, Clone)]
pub struct SpeedArgs {
    /// Where the crowd's speeds come from.
    #[arg(long, value_enum, default_value = "clips")]
    pub speeds: Speeds,
    /// The gait of a walking crowd (--speeds wave), and of a scenario's bodies (over the one
    /// the scenario names).
    #[arg(long, default_value = asset::SHIPPED_GAIT, value_parser = values::path)]
    pub gait: PathBuf,
}

impl SpeedArgs {
    /// Whether `--gait` names another gait than the shipped one.
    fn gait_given(&self) -> bool {
        self.gait != std::path::Path::new(asset::SHIPPED_GAIT)
    }

    /// Refuses a `--gait` that nothing would walk on: a crowd playing its clips (`--speeds
    /// clips`, no scenario) has no gait.
    fn check_gait_used(&self, scenario: bool) -> Result<()> {
        if self.gait_given() && !scenario && self.speeds == Speeds::Clips {
            bail!(
                "--gait is the gait of a walking crowd (--speeds wave) and of a scenario's bodies (--scenario); a crowd on --speeds clips plays its --clips: add one of those, or drop --gait"
            );
        }
        Ok(())
    }

    /// The crowd on the speed wave, from `humans` and `seed`, at 60 steps a second.
    pub fn walkers(&self, humans: usize, seed: u64, import: &ImportArgs) -> Result<Walkers> {
        let set = asset::gait::load(&self.gait, &import.options())?;
        check_drawable(&set.skeleton)?;
        Ok(Walkers::wave(
            set.skeleton,
            set.clips,
            set.gait,
            humans,
            seed,
            WALK_STEP,
        )?)
    }
}

/// A scenario in the place of `--speeds` and `--clips`.
#[derive(clap::Args, Clone)]
pub struct ScenarioArgs {
    /// A scenario (a shipped name such as plaza, or a file): agents with goals avoiding each
    /// other and the obstacles (ORCA), their bodies on the gait (--gait, or the scenario's).
    /// Takes the place of --speeds and --clips.
    #[arg(long, value_parser = values::name_or_path, conflicts_with_all = ["clips", "clip", "speeds"])]
    pub scenario: Option<String>,
    /// Agents in the scenario (its groups scaled in proportion).
    #[arg(long, requires = "scenario", allow_hyphen_values = true, value_parser = values::whole::<usize>(1, asset::scenario::MAX_AGENTS as u64, "agents"))]
    pub agents: Option<usize>,
    /// Change a scenario attribute, PATH=VALUE (repeatable), as `crowd simulate --set` does.
    #[arg(long = "set", value_name = "PATH=VALUE", requires = "scenario", value_parser = asset::scenario::Override::parse)]
    pub set: Vec<asset::scenario::Override>,
    /// Where the scenario is stepped: on the GPU, its state kept there, or by the CPU
    /// reference, its bodies' states uploaded each frame. Its bodies are posed on the GPU.
    #[arg(long, value_enum, default_value_t = StepBackend::Gpu, requires = "scenario")]
    pub backend: StepBackend,
    /// A recorded run (`crowd simulate SCENARIO --bodies --record FILE`) to draw again without
    /// stepping: its scenario is rebuilt as it was recorded, and refused if its file or gait
    /// has changed since.
    #[arg(long, value_parser = values::path, conflicts_with_all = ["scenario", "clips", "clip", "speeds"])]
    pub replay: Option<std::path::PathBuf>,
    /// The recorded frame a replay starts at (its frame 0 is the run's start); the replay's
    /// frames follow at the recording's rate.
    #[arg(long, default_value_t = 0, requires = "replay", allow_hyphen_values = true, value_parser = values::whole::<usize>(0, 100_000_000, "frame"))]
    pub from: usize,
}

/// The recorded run at `path`, from frame `from`, with its scenario rebuilt as it was recorded.
fn replay_scene(path: &std::path::Path, from: usize, import: &ImportArgs) -> Result<Replay> {
    let run = Recording::open(path)?;
    let header = run.header.clone();
    if from >= header.frames {
        bail!(
            "--from {from}: {} has frames 0 to {}",
            path.display(),
            header.frames.saturating_sub(1)
        );
    }
    let changed = |what: &str, file: &std::path::Path, hash: u64| -> Result<()> {
        let bytes = std::fs::read(file)
            .with_context(|| format!("{}: the recording's {what}", path.display()))?;
        if asset::recording::fnv1a(&bytes) != hash {
            bail!(
                "{}: the {what} {} has changed since it was recorded; record the run again",
                path.display(),
                file.display()
            );
        }
        Ok(())
    };
    let scenario_path = asset::scenario_path(&header.scenario);
    changed("scenario", &scenario_path, header.scenario_hash)?;
    changed("gait", std::path::Path::new(&header.gait), header.gait_hash)?;
    let overrides = header
        .overrides
        .iter()
        .map(|o| asset::scenario::Override::parse(o))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|why| anyhow::anyhow!("{}: its header's --set: {why}", path.display()))?;
    let file = asset::scenario::load_with(&scenario_path, &overrides)?;
    let scenario = match header.scaled_agents {
        Some(n) => file.scenario.with_agents(n),
        None => file.scenario,
    };
    let mut sim = Simulation::new(&scenario, header.seed)
        .map_err(|e| asset::scenario::invalid(&scenario_path, e))?;
    let set = asset::gait::load(std::path::Path::new(&header.gait), &import.options())?;
    check_drawable(&set.skeleton)?;
    sim.with_bodies(set.skeleton, set.clips, set.gait)?;
    if sim.len() != header.agents {
        bail!(
            "{}: it holds {} agents, the scenario makes {}; record the run again",
            path.display(),
            header.agents,
            sim.len()
        );
    }
    Ok(Replay {
        sim,
        run,
        first: from,
    })
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StepBackend {
    Gpu,
    Cpu,
}

/// The scenario `name` (shipped, or a file), scaled to `agents`, its agents with bodies on
/// its gait (or `--gait`, when given); with `ctx`, checked against that device's limits
/// before any agent is placed.
fn scenario_with_bodies(
    name: &str,
    agents: Option<usize>,
    overrides: &[asset::scenario::Override],
    seed: u64,
    speeds: &SpeedArgs,
    import: &ImportArgs,
    ctx: Option<&GpuContext>,
) -> Result<Simulation> {
    let path = asset::scenario_path(name);
    let file = asset::scenario::load_with(&path, overrides)?;
    let scenario = match agents {
        Some(n) => file.scenario.with_agents(n),
        None => file.scenario,
    };
    if let Some(ctx) = ctx {
        let agents = scenario.groups.iter().map(|g| g.count).sum();
        crowd::render::simulation::check_simulation_fits(ctx, agents)?;
    }
    let mut sim =
        Simulation::new(&scenario, seed).map_err(|e| asset::scenario::invalid(&path, e))?;
    let gait = body_gait(file.gait.as_ref(), speeds);
    let set = asset::gait::load(&gait, &import.options())?;
    check_drawable(&set.skeleton)?;
    sim.with_bodies(set.skeleton, set.clips, set.gait)?;
    note_body_steps(&path, scenario.dt, sim.dt());
    Ok(sim)
}

/// The gait a scenario's bodies walk on: the one it names, unless `--gait` names another.
fn body_gait(named: Option<&PathBuf>, speeds: &SpeedArgs) -> PathBuf {
    match (named, speeds.gait_given()) {
        (Some(g), false) => g.clone(),
        _ => speeds.gait.clone(),
    }
}

/// The gait the bodies of scenario `name` (with `overrides`) walk on, as `--scenario` gives
/// them one.
pub fn scenario_gait(
    name: &str,
    overrides: &[asset::scenario::Override],
    speeds: &SpeedArgs,
) -> Result<PathBuf> {
    let file = asset::scenario::load_with(&asset::scenario_path(name), overrides)?;
    Ok(body_gait(file.gait.as_ref(), speeds))
}

/// What a recorded run is of, as the command line gave it.
pub struct RecordedScenario<'a> {
    /// The scenario as given: a shipped name or a file.
    pub name: &'a str,
    /// `--agents`, if given.
    pub agents: Option<usize>,
    pub overrides: &'a [asset::scenario::Override],
    pub seed: u64,
    pub gait: &'a std::path::Path,
}

/// Starts recording `sim`'s bodies into `out` at `fps` frames a second, its header naming
/// `what` (with the scenario's and gait's hashes, so that a replay refuses changed files).
pub fn start_recording(
    out: &std::path::Path,
    what: &RecordedScenario,
    sim: &Simulation,
    fps: f32,
) -> Result<RecordingWriter> {
    let read = |p: &std::path::Path| {
        std::fs::read(p).with_context(|| format!("{}: cannot read", p.display()))
    };
    let walkers = sim.bodies().expect("a recorded scenario has bodies");
    Ok(RecordingWriter::create(
        out,
        RecordingHeader {
            scenario: what.name.to_string(),
            scenario_hash: asset::recording::fnv1a(&read(&asset::scenario_path(what.name))?),
            scaled_agents: what.agents,
            overrides: what.overrides.iter().map(ToString::to_string).collect(),
            agents: sim.len(),
            fps,
            frames: 0,
            seed: what.seed,
            gait: what.gait.to_string_lossy().into_owned(),
            gait_hash: asset::recording::fnv1a(&read(what.gait)?),
            joints: walkers.skeleton().len(),
        },
    )?)
}

/// Says where a scenario's steps are too coarse for bodies and run finer with them.
pub fn note_body_steps(path: &std::path::Path, scenario_dt: f32, body_dt: f32) {
    if body_dt < scenario_dt {
        eprintln!(
            "note: {}: its steps of {scenario_dt} s are too coarse for bodies on a gait; with bodies it is stepped every {body_dt} s ({} steps each)",
            path.display(),
            (scenario_dt / body_dt).round()
        );
    }
}

/// The time step of a walking crowd, seconds.
const WALK_STEP: f32 = 1.0 / 60.0;

pub const MAX_IMAGE_SIDE: u32 = 16384;

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("\"{s}\" is not WIDTHxHEIGHT, e.g. 1280x720"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|n| (1..=MAX_IMAGE_SIDE).contains(n))
    };
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!(
            "{} is not WIDTHxHEIGHT with whole numbers from 1 to {MAX_IMAGE_SIDE}, e.g. 1280x720",
            crowd::error::quoted(s)
        )),
    }
}

/// Camera placement for `crowd render`.
#[derive(clap::Args, Clone)]
pub struct CameraArgs {
    /// Camera angle about the vertical, in degrees (when following: from the agent's front).
    #[arg(long, allow_hyphen_values = true, value_parser = values::number(-3600.0, 3600.0, "degrees"))]
    pub orbit: Option<f32>,
    /// Camera height above the ground in metres.
    #[arg(long, allow_hyphen_values = true, value_parser = values::number(0.05, 100_000.0, "metres"))]
    pub height: Option<f32>,
    /// Camera distance from its target along the ground, in metres.
    #[arg(long, allow_hyphen_values = true, value_parser = values::number(0.5, 100_000.0, "metres"))]
    pub distance: Option<f32>,
    /// Follow this agent (0-based index) instead of framing the crowd; a crowd of one is
    /// followed anyway.
    #[arg(long, allow_hyphen_values = true, value_parser = values::whole::<usize>(0, u64::MAX, "an agent index"))]
    pub follow: Option<usize>,
    /// Stand the camera in the crowd (2.5 m up, near its edge) looking along it, instead of
    /// framing it from above.
    #[arg(long, conflicts_with = "follow")]
    pub inside: bool,
}

impl CameraArgs {
    pub fn rig(&self) -> CameraRig {
        CameraRig {
            orbit: self.orbit,
            height: self.height,
            distance: self.distance,
            follow: self.follow,
            inside: self.inside,
        }
    }
}

/// Levels of detail, for `crowd render` and `crowd view`.
#[derive(clap::Args, Clone)]
pub struct LodArgs {
    /// Levels of detail by an agent's height on screen: every bone box (or the full mesh) from
    /// NEAR pixels up, merged boxes (the simplified mesh) from MIDDLE, two boxes (the
    /// character's impostor) from FAR, nothing below [default: 64,20,1.5; 64,40,1.5 for a
    /// mesh].
    #[arg(long, value_name = "NEAR,MIDDLE,FAR", value_parser = parse_lod_pixels)]
    pub lod_pixels: Option<LodSettings>,
    /// Draw every agent in view with every bone box (no levels of detail).
    #[arg(long, conflicts_with = "lod_pixels")]
    pub no_lod: bool,
    /// Colour each agent by its level of detail: green near, yellow middle, red far.
    #[arg(long)]
    pub lod_colors: bool,
}

impl LodArgs {
    /// The levels asked for, or the defaults for boxes or, with `mesh`, a skinned mesh.
    pub fn settings(&self, mesh: bool) -> LodSettings {
        match (self.no_lod, self.lod_pixels, mesh) {
            (true, _, _) => LodSettings::ALL_NEAR,
            (false, Some(asked), _) => asked,
            (false, None, false) => LodSettings::default(),
            (false, None, true) => LodSettings::MESH,
        }
    }
}

fn parse_lod_pixels(s: &str) -> Result<LodSettings, String> {
    let sizes: Vec<f32> = s
        .split(',')
        .map(|v| v.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            format!(
                "{} is not NEAR,MIDDLE,FAR in pixels, e.g. 64,20,1.5",
                crowd::error::quoted(s)
            )
        })?;
    let [near_pixels, middle_pixels, far_pixels] = sizes[..] else {
        return Err(format!(
            "{} gives {} sizes: give three, NEAR,MIDDLE,FAR in pixels, e.g. 64,20,1.5",
            crowd::error::quoted(s),
            sizes.len()
        ));
    };
    let settings = LodSettings {
        near_pixels,
        middle_pixels,
        far_pixels,
        ..LodSettings::default()
    };
    settings.check()?;
    Ok(settings)
}

/// The device's limits for a crowd, checked before anything is allocated for it.
pub fn check_crowd_fits(ctx: &GpuContext, humans: usize, joints: usize) -> Result<()> {
    crowd::render::animate::check_crowd_fits(ctx, humans, joints)?;
    Ok(())
}

/// A crowd drawn as bone boxes needs a skeleton that has some.
fn check_drawable(skeleton: &Skeleton) -> Result<()> {
    if skeleton.joints().iter().all(|j| j.bone.is_none()) {
        bail!(
            "skeleton '{}' has no bone boxes, so there is nothing to draw: give its joints <bone> elements (or, for imported files, a joint with a child or an end site)",
            skeleton.name()
        );
    }
    Ok(())
}

/// Fails when validation reported errors.
pub fn check_validation(ctx: &GpuContext) -> Result<()> {
    match ctx.validation_errors() {
        0 => Ok(()),
        n => bail!("{n} Vulkan validation errors (printed above)"),
    }
}

/// What `crowd render` and `crowd view` draw: agents playing clips, the speed wave or a
/// scenario.
#[derive(clap::Args)]
pub struct SceneArgs {
    #[command(flatten)]
    pub clips: ClipArgs,
    #[command(flatten)]
    pub speeds: SpeedArgs,
    #[command(flatten)]
    pub scenario: ScenarioArgs,
}

/// The options that choose what `crowd render` and `crowd view` draw.
pub struct SceneChoice<'a> {
    pub scene: &'a SceneArgs,
    pub look: &'a LookArgs,
    pub humans: usize,
    pub seed: u64,
}

impl SceneChoice<'_> {
    /// The scene, chosen here once for every command that draws: a scenario with bodies
    /// (`--scenario`), the speed wave (`--speeds wave`) or agents playing clips, with the clip
    /// crowd's skinned mesh if it has one to draw. `ctx` sizes a scenario's bodies to the
    /// device, for a command that steps them there.
    pub fn scene(&self, ctx: Option<&GpuContext>) -> Result<(CrowdScene, Option<SkinnedMesh>)> {
        self.scene
            .speeds
            .check_gait_used(self.scene.scenario.scenario.is_some())?;
        if let Some(path) = &self.scene.scenario.replay {
            let replay = replay_scene(path, self.scene.scenario.from, &self.scene.clips.import)?;
            return Ok((CrowdScene::Replay(Box::new(replay)), None));
        }
        Ok(
            match (&self.scene.scenario.scenario, self.scene.speeds.speeds) {
                (Some(name), _) => {
                    let sim = scenario_with_bodies(
                        name,
                        self.scene.scenario.agents,
                        &self.scene.scenario.set,
                        self.seed,
                        &self.scene.speeds,
                        &self.scene.clips.import,
                        ctx,
                    )?;
                    (CrowdScene::Scenario(Box::new(sim)), None)
                }
                (None, Speeds::Clips) => {
                    let (skeleton, clips) = self.scene.clips.load()?;
                    check_drawable(&skeleton)?;
                    let mesh = self.look.mesh(&self.scene.clips, &skeleton)?;
                    let config = CrowdConfig::new(self.humans, self.seed);
                    (
                        CrowdScene::Clips(Crowd::generate(skeleton, clips, &config)?),
                        mesh,
                    )
                }
                (None, Speeds::Wave) => {
                    let walkers = self.scene.speeds.walkers(
                        self.humans,
                        self.seed,
                        &self.scene.clips.import,
                    )?;
                    (CrowdScene::Walking(walkers), None)
                }
            },
        )
    }

    /// Where a scenario is stepped (`--backend`).
    pub fn steps_on(&self) -> StepsOn {
        match self.scene.scenario.backend {
            StepBackend::Gpu => StepsOn::Gpu,
            StepBackend::Cpu => StepsOn::Cpu,
        }
    }

    /// What the scene is, for the line that starts a command; a scenario's says where it is
    /// stepped.
    pub fn describe(&self, scene: &CrowdScene) -> String {
        match scene {
            CrowdScene::Clips(_) => self.scene.clips.names().join(", "),
            CrowdScene::Walking(walkers) => {
                let names: Vec<&str> = walkers
                    .gait()
                    .clips()
                    .iter()
                    .map(|c| walkers.clips()[c.clip].name())
                    .collect();
                format!("on the speed wave, gait {}", names.join(", "))
            }
            CrowdScene::Scenario(_) => format!(
                "scenario {}, simulated on {}",
                self.scene.scenario.scenario.as_deref().unwrap_or_default(),
                self.steps_on().describe()
            ),
            CrowdScene::Replay(replay) => format!(
                "a recording of scenario {}, {} frames at {} fps, from frame {}",
                replay.run.header.scenario,
                replay.run.header.frames,
                replay.run.header.fps,
                replay.first
            ),
        }
    }
}
