//! Eq. (6) as posed in docs/planner.md: on an L-shaped corridor, the optimised turning footholds have an
//! objective no larger than the nominal ones (recomputed here from the documented formula), satisfy the step
//! constraints, and lie in free space.

use biped_core::Side;
use planner_high::footsteps::{nominal_foothold, step_components, step_frame};
use planner_high::{FootstepPlanner, OccupancyGrid, Path, PlanStart, Planner, PlannerSettings};

fn l_corridor() -> OccupancyGrid {
    // 8 m × 8 m at 0.05 m: free band 1.6 m wide along the bottom and up the right side.
    let (w, h) = (160usize, 160usize);
    let mut text = String::new();
    for row in 0..h {
        let y = h - 1 - row; // grid row
        for col in 0..w {
            let in_bottom = (10..42).contains(&y) && (10..150).contains(&col);
            let in_right = (118..150).contains(&col) && (10..150).contains(&y);
            text.push(if in_bottom || in_right { '.' } else { '#' });
        }
        text.push('\n');
    }
    OccupancyGrid::from_text(&text, 0.05, [0.0; 3]).unwrap()
}

/// The Eq. 6 objective over the window `a..=b`, written again from docs/planner.md.
fn objective(
    feet: &[[f64; 2]],
    sides: &[Side],
    sigma: &[f64],
    path: &Path,
    st: &PlannerSettings,
    a: usize,
    b: usize,
) -> f64 {
    let n = feet.len();
    let mut j_val = 0.0;
    for j in a..=(b + 1).min(n - 1) {
        let (t, nn) = step_frame(path, sigma[j - 1], sigma[j]);
        let len = sigma[j] - sigma[j - 1];
        let sg = sides[j].sign();
        let c = [feet[j][0] - feet[j - 1][0], feet[j][1] - feet[j - 1][1]];
        let chat = [
            len * t[0] + sg * st.step_width * nn[0],
            len * t[1] + sg * st.step_width * nn[1],
        ];
        j_val += st.turn_weight_step * ((c[0] - chat[0]).powi(2) + (c[1] - chat[1]).powi(2));
    }
    for i in (a - 1)..=b.min(n - 2) {
        let (m, _) = path.point_tangent(0.5 * (sigma[i] + sigma[i + 1]));
        let mid = [
            0.5 * (feet[i][0] + feet[i + 1][0]),
            0.5 * (feet[i][1] + feet[i + 1][1]),
        ];
        j_val += st.turn_weight_midpoint * ((mid[0] - m[0]).powi(2) + (mid[1] - m[1]).powi(2));
    }
    j_val
}

#[test]
fn eq6_turn_improves_the_objective_and_meets_the_constraints() {
    let st = PlannerSettings::default();
    let planner = Planner::new(&l_corridor(), st).unwrap();
    let plan = planner
        .plan(
            &PlanStart::Standstill {
                p_world: [1.5, 1.3],
                first_stance: Side::Left,
            },
            [6.7, 6.5],
        )
        .unwrap();
    let path = Path::new(plan.segments.clone());
    assert!(plan.path.len() >= 3, "the L must turn: {:?}", plan.path);
    assert!(
        !plan.turn_windows.is_empty() && plan.turn_windows.iter().all(|w| w.solved),
        "{:?}",
        plan.turn_windows
    );
    let feet: Vec<[f64; 2]> = plan.footsteps.iter().map(|f| f.p_world()).collect();
    let sides: Vec<Side> = plan.footsteps.iter().map(|f| f.side).collect();
    let sigma: Vec<f64> = plan.footsteps.iter().map(|f| f.s).collect();
    let nominal: Vec<[f64; 2]> = (0..feet.len())
        .map(|j| nominal_foothold(&path, sigma[j], sides[j], st.step_width))
        .collect();
    let mut improved = false;
    for w in &plan.turn_windows {
        let j_opt = objective(&feet, &sides, &sigma, &path, &st, w.first, w.last);
        let j_nom = objective(&nominal, &sides, &sigma, &path, &st, w.first, w.last);
        // The QP minimises this objective (+ a 1e-6 regulariser) over a set that contains the nominal footholds.
        assert!(
            j_opt <= j_nom + 1e-6,
            "window {w:?}: optimised {j_opt} > nominal {j_nom}"
        );
        improved |= j_opt < 0.9 * j_nom;
        for j in w.first..=w.last + 1 {
            let (t, n) = step_frame(&path, sigma[j - 1], sigma[j]);
            let (fwd, lat) = step_components(feet[j - 1], feet[j], sides[j], t, n);
            assert!(
                (-1e-6..=st.max_step_length + 1e-6).contains(&fwd),
                "step {j}: forward {fwd}"
            );
            assert!(
                (st.min_step_width - 1e-6..=st.max_step_width + 1e-6).contains(&lat),
                "step {j}: width {lat}"
            );
            assert!(
                planner.inflated().is_free_world(feet[j]),
                "foothold {j} {:?} not free",
                feet[j]
            );
        }
    }
    assert!(
        improved,
        "the 90° turn must leave the nominal footholds clearly suboptimal"
    );
}
