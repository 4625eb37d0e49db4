//! The repository holds what the project card promises.

#[test]
fn top_level_folders_and_data_exist() {
    for rel in [
        "Cargo.toml",
        "crates",
        "robots/biped.urdf",
        "maps/depot.yaml",
        "maps/depot.pgm",
        "maps/tb3_sandbox.yaml",
        "maps/tb3_sandbox.pgm",
        "scenarios",
        "xtask",
        "docs",
    ] {
        let p = e2e_tests::repo_path(rel);
        assert!(p.exists(), "missing {}", p.display());
    }
}
