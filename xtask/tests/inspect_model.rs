//! `cargo xtask inspect-model` end to end: JSON on success, one-line error and exit code 2 on bad input.

use std::path::PathBuf;
use std::process::Command;

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

fn biped() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/biped.urdf")
}

#[test]
fn prints_the_documented_json_for_the_biped() {
    let out = xtask()
        .arg("inspect-model")
        .arg(biped())
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    for key in [
        "nq",
        "nv",
        "total_mass",
        "joint_names",
        "q",
        "v",
        "com",
        "mass_matrix",
        "bias",
        "gravity",
        "com_jacobian",
    ] {
        assert!(json.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(json["nq"], 15);
    assert_eq!(json["nv"], 14);
    let mass = json["total_mass"].as_f64().expect("number");
    assert!((mass - 29.3).abs() < 1e-9, "total mass {mass}");
    let a = json["mass_matrix"].as_array().expect("rows");
    assert_eq!(a.len(), 14);
    // At rest the bias is gravity alone; its vertical base component is the weight M g along base z.
    assert_eq!(json["bias"], json["gravity"]);
    let fz = json["gravity"][2].as_f64().expect("number");
    assert!(
        (fz - 29.3 * 9.81).abs() < 1e-9,
        "vertical gravity force {fz}"
    );
}

#[test]
fn wrong_vector_length_is_exit_code_2_with_one_line() {
    let out = xtask()
        .arg("inspect-model")
        .arg(biped())
        .args(["--q", "[0, 0, 0]"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.contains("expected 15"), "{err}");
}

#[test]
fn bad_urdf_is_exit_code_2() {
    let dir = std::env::temp_dir().join(format!("inspect-model-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    let path = dir.join("broken.urdf");
    std::fs::write(&path, "<robot name='x'><link name='a'>").expect("write");
    let out = xtask()
        .arg("inspect-model")
        .arg(&path)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim().lines().count(),
        1
    );
}

/// Given the small robot's description, the JSON adds the description and the scaling factors: λ = 0.30/0.80,
/// and the impulse factor (m/29.3 kg)·√λ with the model's own mass (2.0 kg in robots/small.urdf).
#[test]
fn a_robot_description_adds_its_feet_and_scaling() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/small.toml");
    let out = xtask()
        .arg("inspect-model")
        .arg(&path)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    let robot = &json["robot"];
    assert_eq!(robot["feet"]["left"]["link"], "left_shank");
    assert_eq!(robot["legs"]["left"]["knee"], "left_knee");
    assert!(
        robot["legs"]["left"].get("ankle").is_none(),
        "no ankle: {robot}"
    );
    let f = |k: &str| robot["scaling_from_biped"][k].as_f64().expect(k);
    let lambda = 0.30 / 0.80;
    assert!((f("length") - lambda).abs() < 1e-12);
    assert!((f("kp") - 1.0 / lambda).abs() < 1e-12);
    let mass = json["total_mass"].as_f64().expect("mass");
    assert!(
        (mass - 2.0).abs() < 1e-9,
        "the URDF's masses sum to 2.0 kg: {mass}"
    );
    assert!((f("impulse") - mass / 29.3 * lambda.sqrt()).abs() < 1e-12);
}

#[test]
fn a_broken_description_is_exit_code_2_naming_the_field() {
    let dir = std::env::temp_dir().join(format!("inspect-robot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots");
    std::fs::copy(repo.join("small.urdf"), dir.join("small.urdf")).expect("copy");
    let text = std::fs::read_to_string(repo.join("small.toml")).expect("read");
    let path = dir.join("small.toml");
    std::fs::write(
        &path,
        text.replace("knee = \"left_knee\"", "knee = \"left_kne\""),
    )
    .expect("write");
    let out = xtask()
        .arg("inspect-model")
        .arg(&path)
        .output()
        .expect("runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("legs.left.knee") && err.contains("left_kne"),
        "stderr: {err}"
    );
}
