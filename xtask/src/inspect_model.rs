//! `cargo xtask inspect-model <urdf | robot.toml> [--strict] [--q JSON] [--v JSON]`: the dynamics of a URDF at
//! one configuration, as one JSON object on stdout; the loader's warnings (permissive mode) on stderr. Given a
//! robot description, it checks it against its URDF first and adds it (with the scaling factors of
//! docs/robot.md) as `"robot"`.

use std::path::PathBuf;
use std::process::ExitCode;

use wbos_low::{DynamicsData, LoadOptions, RobotModel};

const LAYOUT: &str = "Generalized coordinates (wbos-low convention):
  q = [x, y, z of the base origin in the world [m],
       base orientation world<-base as a quaternion (qx, qy, qz, qw),
       joint positions in joint order [rad or m]]                       (nq = 7 + n)
  v = [linear velocity of the base origin, in the BASE frame [m/s] (3),
       angular velocity of the base, in the BASE frame [rad/s] (3),
       joint velocities in joint order]                                   (nv = 6 + n)
Joint order: depth-first from the root link, children in file order (printed as joint_names).
Defaults: q = neutral joints, base at the origin, identity orientation; v = 0.
Output: {nq, nv, total_mass, joint_names, q, v, com, mass_matrix, bias, gravity, com_jacobian};
bias = b + g at (q, v); matrices are arrays of rows; com_jacobian is 3 x nv in world axes.";

/// Print the mass matrix, bias, gravity and CoM Jacobian of a URDF at a configuration as one JSON object.
#[derive(Debug, clap::Args)]
#[command(after_long_help = LAYOUT)]
pub struct Args {
    /// The URDF file, or a robot description (`robots/<name>.toml`) naming one.
    urdf: PathBuf,
    /// Reject what the permissive loader accepts with a warning (massless links on moving joints, singular or
    /// slightly negative inertias, triangle-inequality violations, <mesh>/<texture> without filename).
    #[arg(long)]
    strict: bool,
    /// Generalized positions q as a JSON array of nq numbers (see --help for the layout).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Generalized velocities v as a JSON array of nv numbers (see --help for the layout).
    #[arg(long, allow_hyphen_values = true)]
    v: Option<String>,
}

fn parse_vector(name: &str, text: &str, expected: usize) -> Result<nalgebra::DVector<f64>, String> {
    let values: Vec<f64> = serde_json::from_str(text)
        .map_err(|e| format!("--{name} is not a JSON array of numbers: {e}"))?;
    if values.len() != expected {
        return Err(format!(
            "--{name} has {} entries, expected {expected}",
            values.len()
        ));
    }
    if values.iter().any(|x| !x.is_finite()) {
        return Err(format!("--{name} has a non-finite entry"));
    }
    Ok(nalgebra::DVector::from_vec(values))
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect()
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let opts = LoadOptions {
        strict: args.strict,
    };
    let robot = if args.urdf.extension().is_some_and(|e| e == "toml") {
        match runner::robot::Robot::load(&args.urdf) {
            Ok(r) => Some(r),
            Err(e) => return crate::bad_input(e),
        }
    } else {
        None
    };
    let urdf = robot.as_ref().map_or(&args.urdf, |r| &r.urdf_path);
    let model = match RobotModel::load_urdf_path(urdf, opts) {
        Ok(loaded) => {
            for w in &loaded.warnings {
                eprintln!("warning: {w}");
            }
            loaded.model
        }
        Err(e) => return crate::bad_input(e),
    };
    let q = match &args.q {
        Some(t) => match parse_vector("q", t, model.nq()) {
            Ok(q) => q,
            Err(e) => return crate::bad_input(e),
        },
        None => model.neutral_q(),
    };
    let v = match &args.v {
        Some(t) => match parse_vector("v", t, model.nv()) {
            Ok(v) => v,
            Err(e) => return crate::bad_input(e),
        },
        None => nalgebra::DVector::zeros(model.nv()),
    };
    let mut data = DynamicsData::new(&model);
    if let Err(e) = wbos_low::compute_all_terms(&model, &mut data, &q, &v) {
        return crate::bad_input(e);
    }
    let com = data.com();
    let mut out = serde_json::json!({
        "nq": model.nq(),
        "nv": model.nv(),
        "total_mass": model.total_mass(),
        "joint_names": model.joint_names(),
        "q": q.as_slice(),
        "v": v.as_slice(),
        "com": [com.x, com.y, com.z],
        "mass_matrix": rows(data.mass_matrix()),
        "bias": data.bias().as_slice(),
        "gravity": data.gravity().as_slice(),
        "com_jacobian": rows(data.com_jacobian()),
    });
    if let Some(r) = &robot {
        out["robot"] = crate::inspect_robot::describe(r, model.total_mass());
    }
    println!("{out}");
    ExitCode::SUCCESS
}
