//! Mutation testing of every parser (skeleton, clip, gait and scenario XML, BVH, .glb, .gltf,
//! and the skinned meshes of glTF files), in process: thousands of inputs made from the shipped and
//! tests/data files by fixed-seed mutations (byte flips, truncation, numbers replaced by huge,
//! NaN, infinite, empty or non-numeric values, duplicated, deleted and swapped lines, deep
//! nesting, huge declared counts). Every result must be a value or an error; a panic, a
//! non-finite or out-of-reach pose, or a case slower than a bound fails the test.

mod common;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::{Duration, Instant};

use crowd::anim::clip::Clip;
use crowd::anim::crowd::SplitMix64;
use crowd::anim::poses::model_poses;
use crowd::anim::skeleton::Skeleton;
use crowd::asset::import::ImportOptions;
use crowd::asset::{bvh, gltf, keyframes};

/// A case slower than this is a failure: linear parsers read these files in milliseconds.
const SLOW: Duration = Duration::from_secs(2);

const NUMBERS: &[&str] = &[
    "1e39",
    "-1e39",
    "3.4e38",
    "-3.4e38",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "",
    "abc",
    "0",
    "-0",
    "1e-45",
    "-1",
    "99999999999999999999",
    "4294967296",
    "4611686018427387904",
    "18446744073709551616",
    "2147483648",
    "0x10",
    "1,5",
    "--1",
    ".",
    "1e",
];

/// Byte ranges of the numbers in a text.
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if text[i].is_ascii_digit() {
            let start = if i > 0 && text[i - 1] == b'-' {
                i - 1
            } else {
                i
            };
            while i < text.len() && (text[i].is_ascii_digit() || b".eE+-".contains(&text[i])) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

fn line_starts(text: &[u8]) -> Vec<usize> {
    std::iter::once(0)
        .chain(
            text.iter()
                .enumerate()
                .filter(|(_, &b)| b == b'\n')
                .map(|(i, _)| i + 1),
        )
        .collect()
}

/// One mutation of `input`, chosen by `rng`; `nest` is what opens one more level of nesting
/// in this format, `count` a place where a count is declared.
fn mutate(input: &[u8], rng: &mut SplitMix64, nest: (&str, &str), count: Option<&str>) -> Vec<u8> {
    let mut out = input.to_vec();
    if out.is_empty() {
        return out;
    }
    match rng.below(9) {
        0 => {
            for _ in 0..1 + rng.below(8) {
                let i = rng.below(out.len());
                out[i] ^= 1 << rng.below(8);
            }
        }
        1 => out.truncate(rng.below(out.len())),
        2 | 3 => {
            let spans = numbers(&out);
            for _ in 0..1 + rng.below(3) {
                if spans.is_empty() {
                    break;
                }
                let (a, b) = spans[rng.below(spans.len())];
                if b <= out.len() {
                    let with = NUMBERS[rng.below(NUMBERS.len())].as_bytes();
                    out.splice(a..b, with.iter().copied());
                }
            }
        }
        4 | 5 => {
            // Duplicate, delete or swap lines.
            let starts = line_starts(&out);
            let line = |rng: &mut SplitMix64| {
                let k = rng.below(starts.len());
                let end = starts.get(k + 1).copied().unwrap_or(out.len());
                (starts[k], end)
            };
            let (a, b) = line(rng);
            let (c, d) = line(rng);
            let first: Vec<u8> = out[a..b].to_vec();
            match rng.below(3) {
                0 => {
                    let times = if rng.below(4) == 0 { 1000 } else { 1 };
                    let copies: Vec<u8> = first.repeat(times);
                    out.splice(a..a, copies);
                }
                1 => {
                    out.drain(a..b);
                }
                _ if (c, d) != (a, b) && (b <= c || d <= a) => {
                    let second: Vec<u8> = out[c..d].to_vec();
                    let (lo, hi) = if a < c {
                        ((a, b), (c, d))
                    } else {
                        ((c, d), (a, b))
                    };
                    let (lo_text, hi_text) = if a < c {
                        (first, second)
                    } else {
                        (second, first)
                    };
                    out.splice(hi.0..hi.1, lo_text);
                    out.splice(lo.0..lo.1, hi_text);
                }
                _ => {}
            }
        }
        6 => {
            let depth = [10, 100, 10_000, 200_000][rng.below(4)];
            let at = rng.below(out.len());
            let open = nest.0.repeat(depth);
            let close = nest.1.repeat(depth);
            out.splice(at..at, open.bytes().chain(close.bytes()));
        }
        7 => {
            if let Some(word) = count {
                if let Some(at) = find(&out, word.as_bytes()) {
                    let start = at + word.len();
                    let end = start
                        + out[start..]
                            .iter()
                            .take_while(|b| b.is_ascii_whitespace() || b.is_ascii_digit())
                            .count();
                    let huge =
                        ["4611686018427387904", "2147483648", "100000000000", "0"][rng.below(4)];
                    out.splice(start..end, format!(" {huge}").into_bytes());
                }
            }
        }
        _ => {
            // Several mutations at once.
            let once = mutate(&out, rng, nest, count);
            out = mutate(&once, rng, nest, count);
        }
    }
    out
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// What every successful parse must give: finite poses that stay in reach, at keys and
/// between them, and a height that is a number.
fn check_result(skeleton: &Skeleton, clip: &Clip) -> Result<(), String> {
    clip.check_reach(skeleton)
        .map_err(|e| format!("accepted out of reach: {e}"))?;
    let end = clip.duration();
    let times = [0.0, end * 0.37, end, end * 1.5 + 0.1];
    for (t, pose) in times.iter().zip(model_poses(skeleton, clip, &times)) {
        if let Some(j) = pose.iter().position(|m| !m.is_finite()) {
            return Err(format!("joint {j} is not finite at {t} s"));
        }
    }
    if let Some(h) = crowd::asset::first_key_height(skeleton, clip) {
        if !h.is_finite() {
            return Err(format!("height {h}"));
        }
    }
    let mut in_place = clip.clone();
    if crowd::anim::locomotion::make_in_place(&mut in_place, skeleton).is_ok()
        && !in_place.ground_speed().is_finite()
    {
        return Err("ground speed is not finite".into());
    }
    Ok(())
}

struct Campaign {
    cases: usize,
    accepted: usize,
    failures: Vec<String>,
    slowest: Duration,
}

impl Campaign {
    fn new() -> Campaign {
        Campaign {
            cases: 0,
            accepted: 0,
            failures: Vec::new(),
            slowest: Duration::ZERO,
        }
    }

    /// Runs one case; `parse` returns the model or the error message.
    fn run(
        &mut self,
        label: String,
        parse: impl FnOnce() -> Result<Option<(Skeleton, Clip)>, String>,
    ) {
        self.cases += 1;
        let started = Instant::now();
        // The panics are counted, not printed.
        std::panic::set_hook(Box::new(|_| {}));
        let result = catch_unwind(AssertUnwindSafe(parse));
        let _ = std::panic::take_hook();
        let took = started.elapsed();
        self.slowest = self.slowest.max(took);
        let failure = match result {
            Err(panic) => Some(format!(
                "panicked: {}",
                panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default()
            )),
            Ok(Err(message)) if message.trim().is_empty() => Some("an empty error message".into()),
            Ok(Err(_)) => None,
            Ok(Ok(None)) => {
                self.accepted += 1;
                None
            }
            Ok(Ok(Some((skeleton, clip)))) => {
                self.accepted += 1;
                check_result(&skeleton, &clip).err()
            }
        };
        let failure = failure.or_else(|| (took > SLOW).then(|| format!("took {took:?}")));
        if let Some(f) = failure {
            self.failures.push(format!("{label}: {f}"));
        }
    }
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn mutated_inputs_give_values_or_errors() {
    let mut campaign = Campaign::new();
    let mut rng = SplitMix64(0x5EED);
    let file = Path::new("mutated");
    let xml_nest = ("<key>", "</key>");
    let json_nest = ("[", "]");
    let bvh_nest = ("JOINT j { OFFSET 0 0 0 ", "}");

    let shipped = crowd::asset::SHIPPED_FILES;
    let skeleton_text = shipped[0].1;
    let humanoid = keyframes::parse_skeleton(skeleton_text, file).unwrap();
    for i in 0..1500 {
        let input = mutate(skeleton_text.as_bytes(), &mut rng, xml_nest, None);
        campaign.run(format!("skeleton #{i}"), || {
            keyframes::parse_skeleton(&text(&input), file)
                .map(|_| None)
                .map_err(|e| e.to_string())
        });
    }
    for i in 0..2500 {
        let (_, clip_text) = shipped[1 + i % (shipped.len() - 1)];
        let input = mutate(clip_text.as_bytes(), &mut rng, xml_nest, None);
        campaign.run(format!("clip #{i}"), || {
            let doc = keyframes::parse_clip(&text(&input), file).map_err(|e| e.to_string())?;
            let clip = doc.build(&humanoid).map_err(|e| e.to_string())?;
            Ok(Some((humanoid.clone(), clip)))
        });
    }

    // Gait files, which name the shipped clips beside them.
    let gait_path = Path::new(crowd::asset::SHIPPED_GAIT);
    let gait_text = crowd::asset::read_text(gait_path).unwrap();
    for i in 0..400 {
        let input = mutate(gait_text.as_bytes(), &mut rng, ("<clip>", "</clip>"), None);
        campaign.run(format!("gait #{i}"), || {
            crowd::asset::gait::parse(&text(&input), gait_path, &ImportOptions::default())
                .map(|set| {
                    let top = set.gait.max_speed();
                    // Every speed gives weights that add up to 1.
                    for k in 0..=20 {
                        let blend = set.gait.blend_at(top * k as f32 / 20.0);
                        let total: f32 = blend.layers.iter().flatten().map(|l| l.weight).sum();
                        assert!((total - 1.0).abs() < 1e-4 && blend.speed.is_finite());
                    }
                    None
                })
                .map_err(|e| e.to_string())
        });
    }

    // Scenarios, placed as a run would place them (a few agents each, to keep cases quick).
    for (i, name) in (0..400).zip(crowd::asset::SHIPPED_SCENARIOS.iter().cycle()) {
        let path = crowd::asset::scenario_path(name);
        let original = crowd::asset::read_text(&path).unwrap();
        let input = mutate(original.as_bytes(), &mut rng, ("<group>", "</group>"), None);
        campaign.run(format!("scenario {name} #{i}"), || {
            let file =
                crowd::asset::scenario::parse(&text(&input), &path).map_err(|e| e.to_string())?;
            let scenario = file.scenario.with_agents(file.scenario.groups.len().max(8));
            match crowd::sim::scenario::Simulation::new(&scenario, 1) {
                Ok(mut sim) => {
                    for _ in 0..3 {
                        sim.step();
                    }
                    let moved = sim.positions.iter().find(|p| !p.is_finite());
                    assert!(
                        moved.is_none(),
                        "accepted, then moved an agent to {moved:?}"
                    );
                    Ok(None)
                }
                Err(e) => Err(e.to_string()),
            }
        });
    }

    for name in ["cmu_cgspeed/02_01.bvh", "cmu_iclone/002_03.bvh"] {
        let whole =
            std::fs::read_to_string(common::repo_path(&format!("tests/data/bvh/{name}"))).unwrap();
        let header_end = whole.find("Frame Time:").unwrap();
        let frames_start = header_end + whole[header_end..].find('\n').unwrap() + 1;
        let frames: Vec<&str> = whole[frames_start..].lines().take(40).collect();
        let short = format!("{}\n{}\n", &whole[..frames_start], frames.join("\n")).replacen(
            &format!("Frames: {}", whole[frames_start..].lines().count()),
            "Frames: 40",
            1,
        );
        bvh::parse(&short, file, &ImportOptions::default()).unwrap();
        for i in 0..800 {
            let input = mutate(short.as_bytes(), &mut rng, bvh_nest, Some("Frames:"));
            campaign.run(format!("{name} #{i}"), || {
                bvh::parse(&text(&input), file, &ImportOptions::default())
                    .map(Some)
                    .map_err(|e| e.to_string())
            });
        }
    }

    for name in ["RiggedSimple.glb", "RiggedFigure.glb", "CesiumMan.glb"] {
        let original =
            std::fs::read(common::repo_path(&format!("tests/data/gltf/{name}"))).unwrap();
        let (json, bin) = common::glb_chunks(&original);
        gltf::parse(&original, file, &ImportOptions::default()).unwrap();
        for i in 0..700 {
            // Mostly the JSON, framed again so that the mutation reaches the importer; now and
            // then the raw file.
            let input = if i % 7 == 0 {
                mutate(&original, &mut rng, json_nest, None)
            } else {
                common::glb(
                    &mutate(&json, &mut rng, json_nest, Some("\"count\":")),
                    &bin,
                )
            };
            campaign.run(format!("{name} #{i}"), || {
                gltf::parse(&input, file, &ImportOptions::default())
                    .map(Some)
                    .map_err(|e| e.to_string())
            });
        }
    }

    // A .gltf with its buffer in a data URI: mutations of the JSON text alone.
    let original = std::fs::read(common::repo_path("tests/data/gltf/RiggedSimple.glb")).unwrap();
    let (json, bin) = common::glb_chunks(&original);
    let mut doc: serde_json::Value = serde_json::from_slice(&json).unwrap();
    use base64::Engine;
    doc["buffers"][0]["uri"] = serde_json::json!(format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    ));
    let gltf_text = serde_json::to_vec_pretty(&doc).unwrap();
    gltf::parse(&gltf_text, file, &ImportOptions::default()).unwrap();
    for i in 0..700 {
        let input = mutate(&gltf_text, &mut rng, json_nest, Some("\"count\":"));
        campaign.run(format!("RiggedSimple.gltf #{i}"), || {
            gltf::parse(&input, file, &ImportOptions::default())
                .map(Some)
                .map_err(|e| e.to_string())
        });
    }

    // Skinned meshes: the glTF's JSON mutated as above, then its mesh read on the skeleton it
    // imports to; and the textures' PNG and JPEG bytes alone.
    for name in ["RiggedSimple.glb", "CesiumMan.glb"] {
        let original =
            std::fs::read(common::repo_path(&format!("tests/data/gltf/{name}"))).unwrap();
        let (json, bin) = common::glb_chunks(&original);
        for i in 0..300 {
            let input = common::glb(
                &mutate(&json, &mut rng, json_nest, Some("\"count\":")),
                &bin,
            );
            campaign.run(format!("{name} mesh #{i}"), || {
                let (skeleton, _) = gltf::parse(&input, file, &ImportOptions::default())
                    .map_err(|e| e.to_string())?;
                let mesh = crowd::asset::mesh::parse(&input, file, &skeleton)
                    .map_err(|e| e.to_string())?;
                assert!(mesh.positions.iter().all(|p| p.is_finite()));
                assert!(mesh.inverse_bind.iter().all(|m| m.is_finite()));
                for w in &mesh.weights {
                    assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-4, "weights {w:?}");
                }
                Ok(None)
            });
        }
    }
    for name in ["Fox.glb", "CesiumMan.glb"] {
        let (json, bin) = common::glb_parts(
            &std::fs::read(common::repo_path(&format!("tests/data/gltf/{name}"))).unwrap(),
        );
        let view = &json["bufferViews"][json["images"][0]["bufferView"].as_u64().unwrap() as usize];
        let start = view["byteOffset"].as_u64().unwrap_or(0) as usize;
        let image = &bin[start..start + view["byteLength"].as_u64().unwrap() as usize];
        for i in 0..100 {
            let input = mutate(image, &mut rng, ("", ""), None);
            campaign.run(format!("{name} texture #{i}"), || {
                let texture = crowd::asset::mesh::decode_image(&input)?;
                assert_eq!(
                    texture.rgba.len(),
                    4 * (texture.width * texture.height) as usize
                );
                Ok(None)
            });
        }
    }

    println!(
        "{} cases, {} accepted, {} refused with an error, slowest {:?}",
        campaign.cases,
        campaign.accepted,
        campaign.cases - campaign.accepted - campaign.failures.len(),
        campaign.slowest
    );
    assert!(
        campaign.failures.is_empty(),
        "{} of {} cases failed; the first:\n{}",
        campaign.failures.len(),
        campaign.cases,
        campaign
            .failures
            .iter()
            .take(15)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(campaign.cases >= 9900);
}
