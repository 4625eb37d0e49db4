#!/usr/bin/env python3
"""Pinocchio's dynamics of every example-robot-data URDF with a free-flyer root, as JSON for the Rust oracle test
crates/wbos-low/tests/pinocchio_oracle.rs (run with --features pinocchio-oracle, PINOCCHIO_CORPUS_JSON=<out>).

Usage: pinocchio_corpus.py OUT.json [--configs N] [--seed S]

Conventions written (they are wbos-low's, so the Rust side only permutes joints by name):
- base_q = [x, y, z, qx, qy, qz, qw]: base origin in the world [m], orientation world<-base (Pinocchio's
  free-flyer q, the same layout as wbos-low's);
- base_v = [linear velocity of the base origin, angular velocity], both in the BASE frame (Pinocchio's LOCAL
  free-flyer twist, the same as wbos-low's);
- joint_q / joint_v: one angle [rad] (or offset [m]) and rate per joint name. Pinocchio's continuous joints
  (nq = 2, cos/sin) get q = (cos th, sin th) from the same angle th;
- M (nv x nv rows), nle = b + g, g, in Pinocchio's velocity order, given per joint by pin_joints[].idx_v;
- com: world CoM [m]. Gravity is Pinocchio's default (0, 0, -9.81) m/s^2, wbos-low's too.
A URDF Pinocchio rejects is written with its error and no configurations.
"""
import argparse
import glob
import json
import os
import sys

import numpy as np
import pinocchio as pin


def corpus_root():
    # The pip package example-robot-data installs data only (no Python module) under cmeel.prefix.
    roots = glob.glob(os.path.join(sys.prefix, "lib", "python*", "site-packages", "cmeel.prefix", "share",
                                   "example-robot-data", "robots"))
    if not roots:
        sys.exit("example-robot-data's robots/ directory not found under " + sys.prefix)
    return roots[0]


def random_joint(rng, jm, lo, hi):
    """One angle (or offset) within the limits, clipped to [-pi, pi] (or [-1, 1] m) where they are wide."""
    wide = np.pi if "Prismatic" not in jm.shortname() and not jm.shortname().startswith("JointModelP") else 1.0
    a, b = max(lo, -wide), min(hi, wide)
    if not (np.isfinite(a) and np.isfinite(b)) or a > b:
        a, b = -wide, wide
    return float(rng.uniform(a, b))


def robot_entry(path, rel, rng, n_configs):
    try:
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    except Exception as e:  # Pinocchio's own rejection: recorded, not fatal
        return {"file": rel, "path": path, "pinocchio_error": str(e).replace("\n", " ")}
    data = model.createData()
    joints = []
    for i in range(2, model.njoints):  # 0: universe, 1: the free-flyer root_joint
        jm = model.joints[i]
        joints.append({"name": model.names[i], "idx_q": jm.idx_q, "nq": jm.nq, "idx_v": jm.idx_v, "nv": jm.nv})
    configs = []
    for _ in range(n_configs):
        q = np.zeros(model.nq)
        v = rng.normal(size=model.nv)
        q[0:3] = rng.uniform(-1.0, 1.0, 3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        joint_q, joint_v = {}, {}
        for j in joints:
            jm = model.joints[model.getJointId(j["name"])]
            if j["nv"] != 1 or j["nq"] not in (1, 2):
                sys.exit(f"{rel}: joint {j['name']} ({jm.shortname()}) has nq={j['nq']}, nv={j['nv']}")
            iq = j["idx_q"]
            if j["nq"] == 2:
                th = float(rng.uniform(-np.pi, np.pi))
                q[iq], q[iq + 1] = np.cos(th), np.sin(th)
            else:
                th = random_joint(rng, jm, model.lowerPositionLimit[iq], model.upperPositionLimit[iq])
                q[iq] = th
            joint_q[j["name"]] = th
            joint_v[j["name"]] = float(v[j["idx_v"]])
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T  # Pinocchio fills the upper triangle only
        nle = pin.nonLinearEffects(model, data, q, v)
        g = pin.computeGeneralizedGravity(model, data, q)
        com = pin.centerOfMass(model, data, q)
        configs.append({
            "base_q": q[0:7].tolist(), "base_v": v[0:6].tolist(), "joint_q": joint_q, "joint_v": joint_v,
            "M": m.tolist(), "nle": nle.tolist(), "g": g.tolist(), "com": com.tolist(),
        })
    return {"file": rel, "path": path, "nv": model.nv, "total_mass": float(pin.computeTotalMass(model)),
            "pin_joints": joints, "configs": configs}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--configs", type=int, default=3)
    ap.add_argument("--seed", type=int, default=16)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    root = corpus_root()
    robots = []
    for path in sorted(glob.glob(os.path.join(root, "**", "*.urdf"), recursive=True)):
        robots.append(robot_entry(path, os.path.relpath(path, root), rng, args.configs))
    loaded = sum(1 for r in robots if "configs" in r)
    with open(args.out, "w") as f:
        json.dump({"pinocchio_version": pin.__version__, "corpus_root": root, "robots": robots}, f)
    print(f"pinocchio {pin.__version__}: {loaded} of {len(robots)} corpus URDFs load with a free-flyer; "
          f"wrote {args.out}")


if __name__ == "__main__":
    main()
