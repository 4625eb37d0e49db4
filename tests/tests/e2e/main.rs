//! The end-to-end tests, one module per concern, linked into one test binary: each binary links the whole
//! stack (rapier, faer, clarabel, plotters), so one binary instead of one per file saves a link and ~25 MB of
//! disk per module. Run one module with `cargo test -p e2e-tests --test e2e <module>::`.

mod actuation;
mod estimation;
mod height_continuity;
mod height_controllers_walk;
mod hip_yaw_walk;
mod hybrid_handover;
mod model_error;
mod mutated_inputs;
mod push_sweep;
#[cfg(feature = "browser")]
mod replay_browser;
mod scenario_indoor_sandbox;
mod scenario_indoor_walk;
mod scenario_push_recovery;
mod scenario_stepping_in_place;
mod scenario_unknown_obstacle;
mod scenario_walk_forward;
mod sim_gravity_hold;
mod sim_model_vs_sim;
mod sim_to_sim;
mod small_robot;
mod streamed_log;
mod workspace_layout;
