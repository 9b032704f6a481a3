//! Every class of bad input gets a clear message naming the file (and the line and column where
//! there is one) and a non-zero exit, never a panic.

mod common;

use std::path::Path;
use std::process::Command;

const SKELETON: &str = r#"<skeleton name="arm">
  <joint name="shoulder" offset="0 1.4 0"/>
  <joint name="elbow" parent="shoulder" offset="0 -0.3 0"/>
</skeleton>
"#;

/// Runs `crowd poses` on a clip (with the two-joint skeleton beside it, unless `skeleton` says
/// otherwise) and returns the exit code and stderr.
fn poses_error(case: &str, clip: &str, skeleton: &str) -> (i32, String) {
    let dir = common::temp_dir(case);
    std::fs::write(dir.join("arm.skeleton.xml"), skeleton).unwrap();
    std::fs::write(dir.join("bad.clip.xml"), clip).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(["poses", "bad.clip.xml", "--times", "0"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{case}: panicked: {stderr}");
    assert!(
        out.stdout.is_empty(),
        "{case}: printed output despite the error"
    );
    (out.status.code().unwrap_or(-1), stderr)
}

fn clip_with_key(key_body: &str) -> String {
    format!(
        r#"<clip name="c" skeleton="arm.skeleton.xml" loop="true">
  <key duration="0.5">
{key_body}
  </key>
  <key/>
</clip>
"#
    )
}

/// Asserts exit 1 and a message containing every one of `needles`.
fn expect(case: &str, clip: &str, skeleton: &str, needles: &[&str]) {
    let (code, stderr) = poses_error(case, clip, skeleton);
    assert_eq!(code, 1, "{case}: exit code {code}: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{case}: message lacks {n:?}: {stderr}");
    }
}

#[test]
fn malformed_xml_names_file_line_and_column() {
    let clip = "<clip name=\"c\" skeleton=\"arm.skeleton.xml\">\n  <key duration=\"0.5\">\n  </kee>\n</clip>\n";
    expect(
        "malformed",
        clip,
        SKELETON,
        &["bad.clip.xml:3:", "malformed XML"],
    );
    let truncated = "<clip name=\"c\" skeleton=\"arm.skeleton.xml\">\n  <key>\n";
    expect(
        "truncated",
        truncated,
        SKELETON,
        &["bad.clip.xml:", "ends inside <key>"],
    );
}

#[test]
fn unknown_joint() {
    let clip = clip_with_key(r#"    <rotate joint="wrist" x="10"/>"#);
    expect(
        "unknown-joint",
        &clip,
        SKELETON,
        &[
            "bad.clip.xml:3:",
            "unknown joint 'wrist'",
            "shoulder, elbow",
        ],
    );
}

#[test]
fn unknown_axis_and_euler_order() {
    let axis = clip_with_key(r#"    <rotate joint="elbow" w="10"/>"#);
    expect(
        "unknown-axis",
        &axis,
        SKELETON,
        &["bad.clip.xml:3:", "unknown attribute 'w'", "x, y, z"],
    );
    let order = clip_with_key(r#"    <rotate joint="elbow" x="10" order="xxy"/>"#);
    expect(
        "unknown-order",
        &order,
        SKELETON,
        &["bad.clip.xml:3:", "unknown Euler order \"xxy\""],
    );
}

#[test]
fn nan_and_infinite_numbers() {
    for (case, value) in [("nan", "NaN"), ("inf", "inf"), ("word", "ten")] {
        let clip = clip_with_key(&format!(r#"    <rotate joint="elbow" x="{value}"/>"#));
        expect(case, &clip, SKELETON, &["bad.clip.xml:3:", value]);
    }
    let skeleton = SKELETON.replace("0 1.4 0", "0 nan 0");
    expect(
        "nan-offset",
        &clip_with_key(""),
        &skeleton,
        &["arm.skeleton.xml:2:", "not a finite number"],
    );
}

#[test]
fn zero_and_negative_durations() {
    for (case, d) in [("zero-duration", "0"), ("negative-duration", "-0.2")] {
        let clip = format!(
            "<clip skeleton=\"arm.skeleton.xml\">\n  <key duration=\"{d}\"/>\n  <key/>\n</clip>\n"
        );
        expect(
            case,
            &clip,
            SKELETON,
            &["bad.clip.xml:2:", "must be more than 0 seconds"],
        );
    }
    let missing = "<clip skeleton=\"arm.skeleton.xml\">\n  <key/>\n  <key/>\n</clip>\n";
    expect(
        "missing-duration",
        missing,
        SKELETON,
        &["bad.clip.xml:2:", "needs a duration"],
    );
}

#[test]
fn clip_with_no_keys() {
    let clip = "<clip name=\"empty\" skeleton=\"arm.skeleton.xml\" loop=\"true\">\n</clip>\n";
    expect("no-keys", clip, SKELETON, &["bad.clip.xml:1:", "no <key>"]);
}

#[test]
fn zero_length_quaternion() {
    let clip = clip_with_key(r#"    <rotate joint="elbow" quat="0 0 0 0"/>"#);
    expect(
        "zero-quat",
        &clip,
        SKELETON,
        &["bad.clip.xml:3:", "zero length"],
    );
}

#[test]
fn duplicate_joint_names() {
    let skeleton = SKELETON.replace("name=\"elbow\"", "name=\"shoulder\"");
    expect(
        "duplicate",
        &clip_with_key(""),
        &skeleton,
        &["arm.skeleton.xml:3:", "'shoulder' is used twice"],
    );
}

#[test]
fn missing_parent() {
    let skeleton = SKELETON.replace("parent=\"shoulder\"", "parent=\"clavicle\"");
    expect(
        "missing-parent",
        &clip_with_key(""),
        &skeleton,
        &["arm.skeleton.xml:3:", "parent 'clavicle'"],
    );
}

#[test]
fn cycle_and_self_parent() {
    let skeleton = r#"<skeleton name="loop">
  <joint name="root"/>
  <joint name="a" parent="b"/>
  <joint name="b" parent="c"/>
  <joint name="c" parent="a"/>
</skeleton>
"#;
    expect(
        "cycle",
        &clip_with_key(""),
        skeleton,
        &["arm.skeleton.xml:", "cycle", "a -> b -> c -> a"],
    );
    let own = SKELETON.replace("parent=\"shoulder\"", "parent=\"elbow\"");
    expect(
        "self-parent",
        &clip_with_key(""),
        &own,
        &["arm.skeleton.xml:3:", "its own parent"],
    );
}

#[test]
fn two_roots() {
    let skeleton = SKELETON.replace(" parent=\"shoulder\"", "");
    expect(
        "two-roots",
        &clip_with_key(""),
        &skeleton,
        &["arm.skeleton.xml:3:", "two roots, 'shoulder' and 'elbow'"],
    );
}

#[test]
fn missing_skeleton_file() {
    let clip = clip_with_key("").replace("arm.skeleton.xml", "nobody.skeleton.xml");
    expect(
        "missing-skeleton",
        &clip,
        SKELETON,
        &["bad.clip.xml:1:", "nobody.skeleton.xml", "--skeleton"],
    );
}

#[test]
fn missing_clip_file_and_bad_usage() {
    let out = Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(["poses", "no/such.clip.xml", "--times", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such.clip.xml: cannot read"));
    let usage = Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(["poses", "walk"])
        .output()
        .unwrap();
    assert_eq!(
        usage.status.code(),
        Some(2),
        "a missing --times is a usage error"
    );
    let bad_time = Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(["poses", "walk", "--times", "0,x"])
        .output()
        .unwrap();
    assert_eq!(bad_time.status.code(), Some(2));
}

#[test]
fn the_library_reports_the_same_errors_without_the_cli() {
    let err = crowd::asset::keyframes::parse_skeleton(
        "<skeleton><joint/></skeleton>",
        Path::new("inline.xml"),
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "inline.xml:1:11: <joint> needs a 'name' attribute"
    );
}
