"""The biped walks in Python's own MuJoCo, driven by biped_locomotion.WalkingController.

No Rust plant is involved: the model is the MJCF export of the scenario's robot and world
(WalkingController.mjcf), MuJoCo steps it, and this loop maps MuJoCo's state to the controller's
coordinates each control period:

  MuJoCo qpos = [p_world_torso (3), quaternion (w, x, y, z), joints]
  MuJoCo qvel = [v_world of the torso origin (WORLD axes), angular velocity (TORSO axes), joints]
  controller q = [p_world_torso (3), quaternion (x, y, z, w), joints]
  controller v = [v of the torso origin (TORSO axes), angular velocity (TORSO axes), joints]

A foot is in contact when the summed normal force of its geoms' contacts exceeds the controller's
contact_force_threshold; a contact of any other robot geom with the world is a fall. The passive ankles get
the built-in plants' swing spring (WalkingController.ankle_spring) while their foot is off the ground, and a
step is mj_step1 -> spring and torques -> mj_step2, as biped-sim's MuJoCo plant does it.

Usage: python walk_in_mujoco.py [--scenario walk_forward] [--duration 10]
Prints the steps (swing foot, swing time) and the real-time factor; exits 1 if the robot falls.
"""

import argparse
import sys
import time

import mujoco
import numpy as np

import biped_locomotion as bl


def quat_wxyz_to_matrix(w, x, y, z):
    """Rotation matrix world <- body of a unit quaternion (w, x, y, z)."""
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class MujocoBiped:
    """The controller's robot in MuJoCo: state in the controller's coordinates, torques in."""

    def __init__(self, ctrl):
        self.ctrl = ctrl
        self.model = mujoco.MjModel.from_xml_string(ctrl.mjcf)
        self.data = mujoco.MjData(self.model)
        m = self.model
        n_joints = len(ctrl.joint_names)
        if m.nq != 7 + n_joints or m.nv != 6 + n_joints or m.nu != len(ctrl.actuated_joint_names):
            raise RuntimeError(f"MJCF has nq={m.nq}, nv={m.nv}, nu={m.nu}: not the controller's robot")
        # Joint order: MuJoCo's joints after the free joint must be the controller's.
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(1, m.njnt)]
        if names != list(ctrl.joint_names):
            raise RuntimeError(f"joint order {names} differs from {ctrl.joint_names}")
        # geom id -> foot index, -1 for a robot body geom, None for the world.
        self.geom_role = [None] * m.ngeom
        for name, foot in ctrl.robot_geoms.items():
            self.geom_role[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name)] = foot
        self.n_feet = len(ctrl.foot_links)
        self.threshold = ctrl.contact_force_threshold
        self.spring_k, self.spring_c = ctrl.ankle_spring
        # Passive joints whose child body is a foot: (joint id, dof address, foot index, foot body id).
        foot_bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f) for f in ctrl.foot_links]
        actuated = set(ctrl.actuated_joint_names)
        self.springs = []
        for j in range(1, m.njnt):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)
            body = m.jnt_bodyid[j]
            if name not in actuated and body in foot_bodies:
                self.springs.append((j, m.jnt_dofadr[j], foot_bodies.index(body), body))
        q0, v0 = ctrl.initial_state()
        d = self.data
        d.qpos[:3] = q0[:3]
        d.qpos[3:7] = [q0[6], q0[3], q0[4], q0[5]]
        d.qpos[7:] = q0[7:]
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        # As the built-in plants: no contact is sensed before the first step.
        self.contacts = [False] * self.n_feet
        self.forces = np.zeros((self.n_feet, 3))
        self.body_contact = False
        self._f6 = np.zeros(6)

    def state(self):
        """(t, q, v) in the controller's coordinates."""
        d = self.data
        w, x, y, z = d.qpos[3:7]
        r = quat_wxyz_to_matrix(w, x, y, z)
        q = np.concatenate([d.qpos[:3], [x, y, z, w], d.qpos[7:]])
        v = np.concatenate([r.T @ d.qvel[:3], d.qvel[3:6], d.qvel[6:]])
        return d.time, q, v

    def _sense_contacts(self):
        """Per-foot contact flags and forces (world axes) of the contacts found in the last mj_step1."""
        m, d = self.model, self.data
        self.forces[:] = 0.0
        normal = np.zeros(self.n_feet)
        self.body_contact = False
        for i in range(d.ncon):
            c = d.contact[i]
            roles = (self.geom_role[c.geom1], self.geom_role[c.geom2])
            mujoco.mj_contactForce(m, d, i, self._f6)
            # Force of geom 1 on geom 2, contact frame -> world (rows of frame: normal, tangents).
            f_on_2 = c.frame.reshape(3, 3).T @ self._f6[:3]
            for side, role in enumerate(roles):
                if role is None:
                    continue
                if role < 0:
                    self.body_contact = True
                else:
                    self.forces[role] += f_on_2 if side == 1 else -f_on_2
                    normal[role] += self._f6[0]
        self.contacts = [bool(f > self.threshold) for f in normal]

    def step(self, tau):
        """Holds tau [N·m] (actuated joint order) for one timestep."""
        m, d = self.model, self.data
        mujoco.mj_step1(m, d)
        d.qfrc_applied[:] = 0.0
        for j, dof, foot, body in self.springs:
            if self.contacts[foot]:
                continue
            rot = d.xmat[body].reshape(3, 3)
            x_f = rot[:, 0]
            lever = np.cross(x_f, [0.0, 0.0, 1.0])
            axis = d.xaxis[j]
            w_world = d.cvel[body][:3]
            g = axis @ lever
            d.qfrc_applied[dof] = -g * (self.spring_k * x_f[2] + self.spring_c * (w_world @ lever))
        d.ctrl[:] = tau
        mujoco.mj_step2(m, d)
        self._sense_contacts()


def walk(scenario="walk_forward", duration=10.0, verbose=True):
    """Walks `duration` [s] in MuJoCo. Returns a dict of the outcome and the timings."""
    ctrl = bl.WalkingController(scenario)
    sim = MujocoBiped(ctrl)
    if abs(sim.model.opt.timestep - ctrl.dt) > 1e-12:
        raise RuntimeError("the MJCF timestep is not the controller's period")
    n = int(round(duration / ctrl.dt))
    t_ctrl = 0.0
    fell = None
    t_start = time.perf_counter()
    for _ in range(n):
        t, q, v = sim.state()
        a = time.perf_counter()
        tau = ctrl.step(t, q, v, sim.contacts, sim.forces)
        t_ctrl += time.perf_counter() - a
        sim.step(tau)
        if ctrl.stop_reason is not None:
            fell = ctrl.stop_reason
            break
        if sim.body_contact:
            fell = "a link other than a foot touched the ground"
            break
        if sim.data.qpos[2] < 0.3:
            fell = f"torso too low (z = {sim.data.qpos[2]:.3f} m)"
            break
    wall = time.perf_counter() - t_start
    ticks = int(round(sim.data.time / ctrl.dt))
    steps = ctrl.steps()
    out = {
        "fell": fell,
        "sim_time_s": sim.data.time,
        "steps": steps,
        "x_m": float(sim.data.qpos[0]),
        "y_m": float(sim.data.qpos[1]),
        "controller_us_per_call": 1e6 * t_ctrl / max(ticks, 1),
        # The tick's own time inside Rust (the runner's controller_us, averaged): the rest of a call is the
        # Python binding's overhead (argument conversion, the external plant, the GIL release).
        "rust_tick_us": ctrl.summary()["mean_controller_us"],
        "rtf": sim.data.time / wall,
    }
    if verbose:
        print(f"scenario {scenario}: {sim.data.time:.2f} s simulated in MuJoCo {mujoco.__version__}")
        for k, s in enumerate(steps):
            print(f"  step {k + 1:2d}: {s['swing']:5s} swing {s['t_start']:6.3f} -> {s['t_end']:6.3f} s "
                  f"({s['swing_time']:.3f} s), touchdown at ({s['p_world_touchdown'][0]:.3f}, "
                  f"{s['p_world_touchdown'][1]:.3f}) m")
        swing = [s["swing_time"] for s in steps[1:]]
        if swing:
            print(f"  {len(steps)} steps; swing time mean {np.mean(swing):.3f} s, "
                  f"min {np.min(swing):.3f} s, max {np.max(swing):.3f} s")
        print(f"  torso at x = {out['x_m']:.3f} m, y = {out['y_m']:.3f} m; "
              f"{'FELL: ' + fell if fell else 'no fall'}")
        print(f"  WalkingController.step: {out['controller_us_per_call']:.1f} us per call, of which "
              f"{out['rust_tick_us']:.1f} us the Rust tick (overhead "
              f"{out['controller_us_per_call'] - out['rust_tick_us']:.1f} us); "
              f"Python + MuJoCo loop RTF {out['rtf']:.2f}")
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="walk_forward")
    p.add_argument("--duration", type=float, default=10.0)
    a = p.parse_args()
    out = walk(a.scenario, a.duration)
    return 1 if out["fell"] else 0


if __name__ == "__main__":
    sys.exit(main())
