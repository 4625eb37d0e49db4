"""Shared helpers: the repository root and the CLI (`cargo xtask`) the bindings are compared against.

BIPED_XTASK may name a built xtask binary (.ci/run builds it once); otherwise `cargo run -q -p xtask --` runs
in the repository the module was built from.
"""

import json
import os
import pathlib
import subprocess

import pytest

import biped_locomotion as bl

ROOT = pathlib.Path(bl.REPOSITORY_ROOT)


def xtask(*args, check=True):
    """Runs `cargo xtask ARGS` and returns the completed process (text output)."""
    exe = os.environ.get("BIPED_XTASK")
    cmd = [exe, *args] if exe else ["cargo", "run", "-q", "-p", "xtask", "--", *args]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"{cmd} failed ({p.returncode}): {p.stderr}")
    return p


def xtask_json(*args):
    """The JSON object `cargo xtask ARGS` prints on stdout."""
    return json.loads(xtask(*args).stdout)


@pytest.fixture(scope="session")
def root():
    return ROOT
