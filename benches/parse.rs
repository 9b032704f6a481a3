//! Parsing time against file size: linear parsers read 100,000 keys or 10,000 joints in well
//! under a second. Inputs are generated: a clip of many keys on the shipped humanoid, a chain
//! skeleton of many joints in XML and in BVH, and a skeleton of many joints on one line.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use crowd::asset::import::ImportOptions;
use crowd::asset::{bvh, keyframes};

fn clip_of(keys: usize) -> String {
    let mut s =
        String::from("<clip name=\"long\" skeleton=\"humanoid.skeleton.xml\" loop=\"true\">\n");
    for k in 0..keys {
        s += &format!(
            "  <key duration=\"0.01\"><rotate joint=\"r_hip\" x=\"{}\"/><rotate joint=\"l_knee\" x=\"{}\"/></key>\n",
            k % 40,
            (k * 7) % 50
        );
    }
    s + "  <key/>\n</clip>\n"
}

/// A chain of joints, each the child of the one before; `separator` between elements.
fn skeleton_of(joints: usize, separator: &str) -> String {
    let mut s = String::from("<skeleton name=\"chain\">");
    s += "<joint name=\"j0\" offset=\"0 1 0\"/>";
    for j in 1..joints {
        s += separator;
        s += &format!(
            "<joint name=\"j{j}\" parent=\"j{}\" offset=\"0 0.001 0\"/>",
            j - 1
        );
    }
    s + separator + "</skeleton>\n"
}

fn bvh_of(joints: usize) -> String {
    // Siblings under the root: a chain this long would pass the depth limit.
    let mut s = String::from("HIERARCHY\nROOT root\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    for j in 0..joints {
        s += &format!("  JOINT j{j}\n  {{\n    OFFSET 0 {} 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {{\n      OFFSET 0 1 0\n    }}\n  }}\n", j % 7);
    }
    s += "}\nMOTION\nFrames: 2\nFrame Time: 0.0333\n";
    let line = vec!["0"; 6 + 3 * joints].join(" ");
    s + &line + "\n" + &line + "\n"
}

fn parse(c: &mut Criterion) {
    let file = Path::new("bench");
    let humanoid = keyframes::parse_skeleton(crowd::asset::SHIPPED_FILES[0].1, file).unwrap();
    let mut group = c.benchmark_group("parse");
    group.sample_size(10);
    for keys in [10_000, 100_000] {
        let text = clip_of(keys);
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_with_input(BenchmarkId::new("clip_keys", keys), &text, |b, text| {
            b.iter(|| {
                let doc = keyframes::parse_clip(text, file).unwrap();
                black_box(doc.build(&humanoid).unwrap())
            })
        });
    }
    for joints in [1_000, 10_000] {
        for (shape, separator) in [("skeleton_joints", "\n"), ("skeleton_one_line", "")] {
            let text = skeleton_of(joints, separator);
            group.throughput(Throughput::Bytes(text.len() as u64));
            group.bench_with_input(BenchmarkId::new(shape, joints), &text, |b, text| {
                b.iter(|| black_box(keyframes::parse_skeleton(text, file).unwrap()))
            });
        }
        let text = bvh_of(joints);
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_with_input(BenchmarkId::new("bvh_joints", joints), &text, |b, text| {
            b.iter(|| black_box(bvh::parse(text, file, &ImportOptions::default()).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, parse);
criterion_main!(benches);
