"""guidedog installs like any Python application: the wheel alone carries what the program reads.

The test builds the wheel from a copy of the repository (offline, with the project's own
setuptools), installs it into a fresh virtual environment that has no guidedog and no
checkout, only the dependencies (the project environment's site-packages, put on the path by a
``.pth`` file: a plain path, so the editable install's finder there never runs), and runs the
installed ``guidedog`` from an empty folder with ``HOME`` pointing at another.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

from app import __version__
from tests.conftest import ROOT

# What the build needs from the repository: the package, the data folders its links point to,
# and the project files.
SOURCES = ("app", "config", "voices", "scenes", "trials", "pyproject.toml", "README.md")
DATA = {"config": "default.yaml", "voices": "default.yaml", "scenes": "office.yaml",
        "trials": "walk_to_door.yaml"}


def _run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: float = 120) -> str:
    done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)
    assert done.returncode == 0, f"{' '.join(cmd)}: exit {done.returncode}\n{done.stderr}"
    return done.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path]:
    """The fresh environment with the wheel installed, and the wheel."""
    base = tmp_path_factory.mktemp("install")
    src = base / "src"
    src.mkdir()
    for name in SOURCES:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, src / name, symlinks=True,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(ROOT / name, src / name)
    env = {"PATH": os.environ.get("PATH", ""), "HOME": str(base / "build-home"),
           "PIP_NO_INDEX": "1", "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    wheels = base / "wheels"
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-index",
          "--no-build-isolation", "--wheel-dir", str(wheels), str(src)], src, env)
    (wheel,) = wheels.glob("guidedog-*.whl")
    fresh = base / "venv"
    venv.EnvBuilder(with_pip=False).create(fresh)
    python = fresh / "bin" / "python"
    purelib = Path(_run([str(python), "-c", "import sysconfig; "
                         "print(sysconfig.get_paths()['purelib'])"], base, env).strip())
    # the dependencies only: a plain path line, so no .pth of that folder (the editable
    # guidedog's finder among them) is run
    (purelib / "zz_project_dependencies.pth").write_text(
        sysconfig.get_paths()["purelib"] + "\n", encoding="utf-8")
    _run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet",
          "--no-deps", "--no-index", str(wheel)], base, env)
    return fresh, wheel


@pytest.fixture
def user_env(tmp_path) -> tuple[Path, dict[str, str]]:
    """An empty working folder, and an environment whose HOME is another empty folder."""
    work, home = tmp_path / "work", tmp_path / "home"
    work.mkdir()
    home.mkdir()
    return work, {"PATH": os.environ.get("PATH", ""), "HOME": str(home), "LANG": "C.UTF-8"}


def test_the_wheel_carries_the_data_and_the_catalogues(installed):
    names = set(zipfile.ZipFile(installed[1]).namelist())
    for kind, example in DATA.items():
        assert f"app/data/{kind}/{example}" in names
    scenes = {n for n in names if n.startswith("app/data/scenes/")}
    assert len(scenes) == len(list((ROOT / "scenes").glob("*.yaml")))
    assert {"app/messages/en.yaml", "app/messages/es.yaml", "app/messages/nb.yaml"} <= names
    assert not any(n.startswith(("config/", "scenes/", "tests/")) for n in names)


def test_the_installed_package_is_the_wheel_not_the_checkout(installed, user_env):
    fresh, _ = installed
    work, env = user_env
    out = _run([str(fresh / "bin" / "python"), "-c",
                "import app, app.config as c; print(app.__file__); print(c.DEFAULT_CONFIG)"],
               work, env)
    package, default = (Path(line) for line in out.splitlines())
    assert package.is_relative_to(fresh) and default.is_relative_to(fresh)
    assert not default.is_symlink() and not default.parent.is_symlink()


def test_the_installed_command_runs_from_an_empty_folder(installed, user_env):
    fresh, _ = installed
    work, env = user_env
    guidedog = str(fresh / "bin" / "guidedog")
    assert _run([guidedog, "--version"], work, env).strip() == f"guidedog {__version__}"
    model = json.loads(_run([guidedog, "analyze", "office", "--json"], work, env))
    assert model["source"]["name"] == "cluttered office" and model["floor"]
    voices = _run([guidedog, "voices", "--speech", "none"], work, env).splitlines()
    assert [line.split(":")[0] for line in voices] == ["default", "fast", "slow"]
    scenes = _run([guidedog, "scenes"], work, env).splitlines()
    assert any(line.startswith("office: cluttered office.") for line in scenes)
    assert list(work.iterdir()) == []                # nothing written into the working folder


def test_the_installed_command_runs_a_bundled_trial_by_name_and_logs_under_home(installed,
                                                                               user_env):
    fresh, _ = installed
    work, env = user_env
    done = subprocess.run([str(fresh / "bin" / "guidedog"), "trial", "find_open_door",
                           "--quiet"], cwd=work, env=env, capture_output=True, text=True,
                          timeout=120)
    # 0 passed, 1 a step failed (the analysis's business); never 2: script and scene found
    assert done.returncode in (0, 1), done.stderr
    logs = list((Path(env["HOME"]) / ".local/state/guidedog/logs").glob("find_open_door-*"))
    assert len(logs) == 1 and done.stdout.count(str(logs[0])) == 1
    assert list(work.iterdir()) == []
