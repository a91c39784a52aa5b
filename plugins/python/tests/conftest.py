"""Fixtures of the Python package's tests: the repository, the `vtol` command they compare
against (VTOL_BIN, else target/release/vtol) and the example aircraft."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
AIRCRAFT = ROOT / "aircraft"


def vtol_bin() -> str:
    path = os.environ.get("VTOL_BIN") or str(ROOT / "target" / "release" / "vtol")
    if not Path(path).is_file():
        pytest.fail(f"the vtol command is not built at {path}: cargo build --workspace --release --locked (or set VTOL_BIN)")
    return path


def run_cli(*args: str, cwd=None) -> subprocess.CompletedProcess:
    out = subprocess.run([vtol_bin(), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert out.returncode == 0, f"vtol {' '.join(map(str, args))} failed:\n{out.stdout}\n{out.stderr}"
    return out


def cli_json(*args: str):
    return json.loads(run_cli(*args, "--json").stdout)


@pytest.fixture(scope="session")
def quadrotor():
    import vtol

    return vtol.Aircraft.load(AIRCRAFT / "quadrotor.toml")


@pytest.fixture(scope="session")
def lift_cruise():
    import vtol

    return vtol.Aircraft.load(AIRCRAFT / "lift_cruise.toml")
