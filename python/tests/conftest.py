"""Shared fixtures: the `swarm-rmp` command the Python results are compared with."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli_path():
    """The `swarm-rmp` binary: $SWARM_RMP_CLI, else the newer of the repository's debug and
    release builds, else one on the PATH."""
    if os.environ.get("SWARM_RMP_CLI"):
        return os.environ["SWARM_RMP_CLI"]
    built = [ROOT / "target" / profile / "swarm-rmp" for profile in ("debug", "release")]
    built = [path for path in built if path.exists()]
    if built:
        return str(max(built, key=lambda path: path.stat().st_mtime))
    return shutil.which("swarm-rmp")


@pytest.fixture(scope="session")
def cli():
    """Runs `swarm-rmp ARGS...`; returns (exit code, stdout, stderr)."""
    path = cli_path()
    if path is None:
        pytest.fail("no swarm-rmp binary: run `cargo build` first or set SWARM_RMP_CLI")

    def run(*args):
        done = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        return done.returncode, done.stdout, done.stderr

    return run
