"""The package installs as users install it: ucql/ without the simulator, data inside the wheel."""

import ast
import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SIM_ONLY = {"mujoco", "dm_control"}


def _imported_top_level_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def test_no_module_in_ucql_imports_mujoco_or_dm_control():
    offenders = {
        str(p.relative_to(ROOT)): sorted(_imported_top_level_modules(p) & SIM_ONLY)
        for p in (ROOT / "ucql").rglob("*.py")
    }
    assert {k: v for k, v in offenders.items() if v} == {}


def test_importing_every_ucql_module_loads_no_simulator():
    modules = [
        ".".join(p.relative_to(ROOT).with_suffix("").parts)
        for p in (ROOT / "ucql").rglob("*.py")
        if p.name != "__main__.py"
    ]
    code = (
        "import importlib, sys\n"
        f"for m in {modules!r}: importlib.import_module(m)\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('mujoco', 'dm_control'))\n"
        "print(','.join(bad))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True
    )
    assert proc.stdout.strip() == ""


@pytest.mark.slow
def test_a_plain_wheel_install_into_a_fresh_venv_ships_assets_and_scenarios(tmp_path):
    wheel_dir = tmp_path / "wheels"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(wheel_dir),
            str(ROOT),
        ],
        check=True,
    )
    wheel = next(wheel_dir.glob("*.whl"))
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    subprocess.run(
        [str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True
    )
    check = (
        "import assets, scenarios, sys\n"
        "a = sorted(p.relative_to(assets.ROOT).as_posix() for p in assets.ROOT.rglob('*.xml'))\n"
        "s = sorted(p.name for p in scenarios.ROOT.glob('*.yaml'))\n"
        "assert 'site-packages' in str(assets.ROOT), assets.ROOT\n"
        "print(len(a), 'sota/sota.xml' in a, 'paper_lobby.yaml' in s)\n"
    )
    clean_env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.run(
        [str(py), "-c", check],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=clean_env,
        check=True,
    )
    count, has_sota, has_lobby = proc.stdout.split()
    assert int(count) >= 4 and has_sota == "True" and has_lobby == "True"


def test_depth_conversion_gives_the_same_result_with_and_without_opencv(monkeypatch):
    import numpy as np

    import ucql.devices as devices

    rng = np.random.default_rng(0)
    z = rng.uniform(0.0, 12.0, (48, 64)).astype(np.float32)
    z[0, 0], z[0, 1], z[0, 2] = np.nan, np.inf, 0.1
    fast = devices.depth_metres_to_realsense(z, 0.001, 0.17, 10.0)
    monkeypatch.setattr(devices, "_cv2", None)
    slow = devices.depth_metres_to_realsense(z, 0.001, 0.17, 10.0)
    assert np.array_equal(fast, slow)
    assert fast[0, 0] == fast[0, 1] == fast[0, 2] == 0
    assert fast.dtype == np.uint16 and 9900 < fast.max() <= 10000
