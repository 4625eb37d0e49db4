use super::*;

fn biped() -> PathBuf {
    crate::workspace_root().join("robots/biped.toml")
}

/// Writes `text` as a description beside the repository's URDF (so `urdf = "biped.urdf"` resolves) in a
/// fresh temporary folder, and loads it.
fn load_text(tag: &str, text: &str) -> Result<Robot, DescriptionError> {
    let dir = std::env::temp_dir().join(format!("robot-desc-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    std::fs::copy(
        crate::workspace_root().join("robots/biped.urdf"),
        dir.join("biped.urdf"),
    )
    .expect("copy urdf");
    let path = dir.join("robot.toml");
    std::fs::write(&path, text).expect("write description");
    let out = Robot::load(&path);
    let _ = std::fs::remove_dir_all(&dir);
    out
}

fn biped_text() -> String {
    std::fs::read_to_string(biped()).expect("robots/biped.toml")
}

#[test]
fn the_papers_robot_loads_with_its_feet_torso_and_standing_pose() {
    let r = Robot::load(&biped()).expect("robots/biped.toml loads");
    assert_eq!(r.description.name, "biped");
    assert_eq!(r.foot_links(), ["left_foot", "right_foot"]);
    // The sole box is 1 cm tall with its top at the ankle axis (robots/biped.urdf).
    assert!((r.sole_depth(Side::Left).unwrap() - 0.01).abs() < 1e-12);
    // The pose of biped-sim's `biped_standing`, by name instead of by joint order.
    let init = r.standing(Isometry3::identity());
    assert_eq!(
        init.joint_positions,
        InitialState::biped_standing().joint_positions
    );
    assert!(init.feet_on_ground);
}

#[test]
fn every_wrong_name_is_reported_with_its_field() {
    let base = biped_text();
    let cases = [
        (
            "torso",
            r#"torso_link = "torso""#,
            r#"torso_link = "pelvis""#,
            "torso_link",
        ),
        (
            "notroot",
            r#"torso_link = "torso""#,
            r#"torso_link = "left_hip""#,
            "torso_link",
        ),
        (
            "foot",
            r#"link = "left_foot""#,
            r#"link = "left_toe""#,
            "feet.left.link",
        ),
        (
            "knee",
            r#"knee = "left_knee""#,
            r#"knee = "left_elbow""#,
            "legs.left.knee",
        ),
        (
            "twice",
            r#"hip_pitch = "right_hip_pitch""#,
            r#"hip_pitch = "left_hip_pitch""#,
            "legs.right.hip_pitch",
        ),
        (
            "pose",
            "left_knee = 0.70",
            "left_kne = 0.70",
            "standing.joint_positions_rad.left_kne",
        ),
        (
            "limit",
            "left_knee = 0.70",
            "left_knee = 3.0",
            "standing.joint_positions_rad.left_knee",
        ),
        (
            "leg",
            "leg_length_m = 0.80",
            "leg_length_m = -1.0",
            "leg_length_m",
        ),
        (
            "com",
            "com_height_m = 0.78",
            "com_height_m = 5.0",
            "com_height_m",
        ),
        (
            "urdf",
            r#"urdf = "biped.urdf""#,
            r#"urdf = "nope.urdf""#,
            "urdf",
        ),
        (
            "key",
            "com_height_m = 0.78",
            "com_height_m = 0.78\nheight = 1",
            "file",
        ),
    ];
    for (tag, from, to, field) in cases {
        assert!(base.contains(from), "{tag}: the base text has `{from}`");
        let err = load_text(tag, &base.replacen(from, to, 1)).expect_err(tag);
        assert_eq!(err.field, field, "{tag}: {err}");
        assert!(
            err.to_string().contains("robot.toml"),
            "{tag}: names the file: {err}"
        );
    }
}

#[test]
fn a_foot_that_is_not_below_its_knee_or_a_contact_point_under_the_sole_is_rejected() {
    let base = biped_text();
    // The right foot named as the left leg's foot: it does not hang below the left knee.
    let err = load_text(
        "side",
        &base.replacen(r#"link = "left_foot""#, r#"link = "right_foot""#, 1),
    )
    .expect_err("the right foot under the left knee");
    assert_eq!(err.field, "feet.left.link", "{err}");
    assert!(err.reason.contains("below the knee"), "{err}");
    // 2 cm below the ankle axis is 1 cm below the sole.
    let low = base.replace(
        "contact_point_m = [0.0, 0.0, 0.0]",
        "contact_point_m = [0.0, 0.0, -0.02]",
    );
    let err = load_text("sole", &low).expect_err("a contact point under the sole");
    assert!(err.reason.contains("below its sole"), "{err}");
    // Different contact points on the two feet.
    let odd = base.replacen(
        "contact_point_m = [0.0, 0.0, 0.0]",
        "contact_point_m = [0.01, 0.0, 0.0]",
        1,
    );
    let err = load_text("odd", &odd).expect_err("different contact points");
    assert_eq!(err.field, "feet.right.contact_point_m", "{err}");
}
