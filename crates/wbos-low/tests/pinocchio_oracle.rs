//! The example-robot-data corpus against Pinocchio (issue 16, item 1): every URDF Pinocchio loads with a
//! free-flyer root loads permissively here, and M(q), b(q, v) + g(q), g(q) and the CoM agree with Pinocchio's
//! at its random configurations. Compiled with `--features pinocchio-oracle`; the JSON is named by
//! `PINOCCHIO_CORPUS_JSON` (written by `tests/oracle/pinocchio_corpus.py`, whose docstring gives the layout).
//! With the feature on, a missing JSON is a failure, not a skip.
#![cfg(feature = "pinocchio-oracle")]

use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use wbos_low::{DynamicsData, LoadOptions, RobotModel, compute_all_terms};

/// Relative agreement required, entry by entry ([`rel_err`]). Both sides are
/// recursive O(n) algorithms in double precision over ≤ 100 bodies: rounding grows like n·ε ≈ 1e-14, and the
/// inputs (rpy → rotation, inertia transport across merged fixed links) differ only by rounding. 1e-9 leaves
/// five orders of margin and still catches any mismodelled link heavier than 1e-9 of the robot.
const TOL: f64 = 1e-9;

/// Files Pinocchio loads that stay errors here, each with the link and the reason. romeo_laas_small's `body`
/// has principal moments (−0.021, 0.052, 0.099) kg·m² (a sign error in ixz, −0.0575): no body has them, and as
/// the root body it makes the free-floating M(q) indefinite (negative kinetic energy), so the dynamics are not
/// defined; it is 20 000× beyond the tolerance for rounding (`NEGATIVE_MOMENT_TOLERANCE_KGM2`).
const REJECTED: &[(&str, &str)] = &[("romeo_description/urdf/romeo_laas_small.urdf", "body")];

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(f).collect()
}

/// Entry-wise relative difference max_i |a_i − b_i| / max(|b_i|, FLOOR · max_j |b_j|), b the reference (an
/// all-zero reference compares absolutely). The floor keeps entries that are rounding-level zeros from dividing
/// by nothing, while a small entry (a finger's inertia, 1e-3 of the robot's mass) is still held to TOL of
/// itself: with this floor a 1e-7 change of a 0.026 kg·m² entry of Talos's M (max 90) fails, as a plain
/// norm-relative check would not.
fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    const FLOOR: f64 = 1e-3;
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| {
        let d = (x - y).abs();
        let s = y.abs().max(FLOOR * scale);
        m.max(if s > 0.0 { d / s } else { d })
    })
}

/// Checks one robot at each of its configurations; returns their number, or the first disagreement.
fn check_robot(r: &Value, worst: &mut f64) -> Result<usize, String> {
    let file = r["file"].as_str().expect("file");
    let path = std::path::Path::new(r["path"].as_str().expect("path"));
    let loaded = RobotModel::load_urdf_path(path, LoadOptions::permissive())
        .map_err(|e| format!("{file}: Pinocchio loads it, ours rejects it: {e}"))?;
    let model = &loaded.model;
    let pin_joints = r["pin_joints"].as_array().expect("pin_joints");
    if pin_joints.len() != model.n_joints() {
        return Err(format!(
            "{file}: {} moving joints here, {} in Pinocchio",
            model.n_joints(),
            pin_joints.len()
        ));
    }
    // perm[our velocity index] = Pinocchio's velocity index.
    let mut perm: Vec<usize> = (0..6).collect();
    for name in model.joint_names() {
        let pj = pin_joints
            .iter()
            .find(|j| j["name"].as_str() == Some(name.as_str()))
            .ok_or_else(|| format!("{file}: joint `{name}` missing in Pinocchio's model"))?;
        perm.push(pj["idx_v"].as_u64().expect("idx_v") as usize);
    }
    let nv = model.nv();
    let mut data = DynamicsData::new(model);
    let configs = r["configs"].as_array().expect("configs");
    for (k, c) in configs.iter().enumerate() {
        let mut q = DVector::zeros(model.nq());
        let mut v = DVector::zeros(nv);
        for (i, x) in vec_of(&c["base_q"]).into_iter().enumerate() {
            q[i] = x;
        }
        for (i, x) in vec_of(&c["base_v"]).into_iter().enumerate() {
            v[i] = x;
        }
        for (i, name) in model.joint_names().iter().enumerate() {
            q[7 + i] = f(&c["joint_q"][name]);
            v[6 + i] = f(&c["joint_v"][name]);
        }
        compute_all_terms(model, &mut data, &q, &v)
            .map_err(|e| format!("{file} config {k}: {e}"))?;
        let pm: Vec<Vec<f64>> = c["M"].as_array().expect("M").iter().map(vec_of).collect();
        let m_pin = DMatrix::from_fn(nv, nv, |a, b| pm[perm[a]][perm[b]]);
        let permute = |key: &str| -> Vec<f64> {
            let x = vec_of(&c[key]);
            perm.iter().map(|&p| x[p]).collect()
        };
        let checks = [
            (
                "M",
                rel_err(data.mass_matrix().as_slice(), m_pin.as_slice()),
            ),
            ("nle", rel_err(data.bias().as_slice(), &permute("nle"))),
            ("g", rel_err(data.gravity().as_slice(), &permute("g"))),
            ("com", rel_err(data.com().as_slice(), &vec_of(&c["com"]))),
        ];
        for (what, e) in checks {
            *worst = worst.max(e);
            if e.is_nan() || e > TOL {
                return Err(format!(
                    "{file} config {k}: {what} differs from Pinocchio's by {e:e} relative (tolerance {TOL:e})"
                ));
            }
        }
    }
    Ok(configs.len())
}

#[test]
fn corpus_agrees_with_pinocchio() {
    let path = std::env::var("PINOCCHIO_CORPUS_JSON")
        .expect("PINOCCHIO_CORPUS_JSON must name the JSON of tests/oracle/pinocchio_corpus.py");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    let json: Value = serde_json::from_str(&text).expect("valid JSON");
    let robots = json["robots"].as_array().expect("robots");
    let mut failures = Vec::new();
    let (mut pin_loads, mut agree, mut configs, mut worst) = (0, 0, 0, 0.0f64);
    for r in robots {
        if r.get("configs").is_none() {
            println!("{}: Pinocchio rejects it too", r["file"]);
            continue;
        }
        pin_loads += 1;
        let file = r["file"].as_str().expect("file");
        if let Some((_, link)) = REJECTED.iter().find(|(f, _)| *f == file) {
            // Bound from the other side: the exception must still be rejected, for the reason given.
            let path = std::path::Path::new(r["path"].as_str().expect("path"));
            match RobotModel::load_urdf_path(path, LoadOptions::permissive()) {
                Err(wbos_low::ModelError::InertiaNotPositiveDefinite { link: l, moments })
                    if l == *link =>
                {
                    println!("{file}: rejected as expected (link `{l}`, moments {moments:?})");
                }
                other => failures.push(format!(
                    "{file}: expected InertiaNotPositiveDefinite on `{link}`, got {other:?}"
                )),
            }
            continue;
        }
        match check_robot(r, &mut worst) {
            Ok(n) => {
                agree += 1;
                configs += n;
            }
            Err(e) => failures.push(e),
        }
    }
    println!(
        "corpus: Pinocchio loads {pin_loads} of {}; {agree} load here and agree to {TOL:e} ({configs} \
         configurations, worst relative difference {worst:e}); {} rejected by design",
        robots.len(),
        REJECTED.len()
    );
    // Both sides bounded: a JSON with no robot (wrong path, empty corpus) must not pass.
    assert!(pin_loads > 0, "no robot in {path}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
