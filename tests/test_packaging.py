"""An installed package works anywhere: the shipped scenarios travel in the wheel, and a scenario
given by name is found through a documented lookup ($SFDPO_SUMO_NETWORKS, ./networks, shipped)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib

import pytest
from conftest import REPO

from sfdpo_sumo.scenario.scenario import NETWORKS_VARIABLE, find_scenario, known_scenarios, load_scenario


def _tracked(*paths: str) -> list[str]:
    done = subprocess.run(["git", "ls-files", *paths], capture_output=True, text=True, cwd=REPO)
    return done.stdout.split() if done.returncode == 0 else []


def test_pyproject_lists_every_subpackage_and_shipped_scenario():
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    packages = set(config["packages"])
    code = {".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "sfdpo_sumo").rglob("__init__.py")}
    assert code <= packages, f"add to pyproject.toml's packages: {sorted(code - packages)}"
    tracked = _tracked("networks") or [str(p.relative_to(REPO)) for p in (REPO / "networks").rglob("*.net.xml")]
    shipped = {f"sfdpo_sumo.scenarios.{path.split('/')[1]}" for path in tracked}
    assert shipped <= packages, f"add to pyproject.toml's packages and package-data: {sorted(shipped - packages)}"
    assert shipped <= set(config["package-data"]), sorted(shipped - set(config["package-data"]))
    assert config["package-dir"] == {"sfdpo_sumo.scenarios": "networks"}


def test_names_are_looked_up_in_the_variable_then_the_working_directory_then_the_shipped(tmp_path, monkeypatch):
    mine = tmp_path / "collection" / "mycrossing"
    shutil.copytree(REPO / "networks" / "crossing", mine)
    here = tmp_path / "project"
    shutil.copytree(REPO / "networks" / "tjunction", here / "networks" / "crossing")  # shadows the shipped
    monkeypatch.chdir(here)
    assert find_scenario("crossing") == (here / "networks" / "crossing").resolve()
    assert find_scenario("grid") == (REPO / "networks" / "grid").resolve()  # shipped
    assert find_scenario("mycrossing") is None
    monkeypatch.setenv(NETWORKS_VARIABLE, str(tmp_path / "collection"))
    assert find_scenario("mycrossing") == mine.resolve()
    assert "mycrossing" in known_scenarios() and "tjunction" in known_scenarios()
    assert load_scenario("mycrossing").folder == mine.resolve()
    assert find_scenario("../crossing") is None  # a path is not a name


@pytest.mark.slow
def test_the_wheel_installed_in_a_fresh_venv_evaluates_from_another_folder(tmp_path):
    """pip install of the built wheel (not editable) into a new venv, then `evaluate --scenario
    crossing` from a folder that holds nothing of the repository. pip installs the wheel alone
    (--no-deps --no-index: nothing is downloaded); only then does the venv get this environment's
    packages (torch, SUMO, ...) through a .pth file, so pip never sees, nor touches, them."""
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    for name in ("sfdpo_sumo", "networks"):
        shutil.copytree(REPO / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    wheels = tmp_path / "wheels"
    command = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(wheels)]
    build = subprocess.run([*command, str(source)], capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr[-2000:]
    (wheel,) = wheels.glob("sfdpo_sumo-*.whl")

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, capture_output=True, timeout=300)
    python = venv / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", NETWORKS_VARIABLE, "VIRTUAL_ENV")}
    install = [str(python), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)]
    done = subprocess.run(install, capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    ours = sorted({sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]})
    (venv / site).joinpath("test-dependencies.pth").write_text("\n".join(ours) + "\n")

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    where = subprocess.run(
        [str(python), "-c", "import sfdpo_sumo; print(sfdpo_sumo.__file__)"],
        capture_output=True,
        text=True,
        cwd=elsewhere,
        env=env,
    )
    assert where.stdout.strip().startswith(str(venv)), where.stdout + where.stderr
    evaluate = [str(python), "-m", "sfdpo_sumo", "evaluate", "--policy", "sumo", "--scenario"]
    # crossing-allav ships its scenario.toml alone and names its sibling's files, found in the package.
    for scenario, out in (("crossing", "out"), ("crossing-allav", "allav")):
        done = subprocess.run(
            [*evaluate, scenario, "--episodes", "1", "--out", out],
            capture_output=True,
            text=True,
            cwd=elsewhere,
            env=env,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr[-2000:]
        assert (elsewhere / out / "episodes.csv").is_file()
        net_file = json.loads((elsewhere / out / "evaluation.json").read_text())["net_file"]
        assert net_file.startswith(str(venv)) and net_file.endswith("sfdpo_sumo/scenarios/crossing/crossing.net.xml")
    script = subprocess.run([str(venv / "bin" / "sfdpo-sumo"), "--help"], capture_output=True, text=True, env=env)
    assert script.returncode == 0 and "evaluate" in script.stdout
