"""Shared fixtures: the robots the tests run on (real Pinocchio models, loaded once)."""

from __future__ import annotations

import os
import signal
import sys

# Before anything heavy is imported: cache bytecode even where PYTHONDONTWRITEBYTECODE is set
# (as on some CI machines and this project's). Without it every run and every xdist worker
# compiled redundo's and the tests' sources again and pytest rewrote the asserts of the test
# files and of hypothesis (whose whole package it rewrites as a plugin's): two thirds of the
# collection's time; the subprocesses the tests start read the cached bytecode too.
sys.dont_write_bytecode = False

# A suite started in the background (`bash .ci/run &`, nohup) has SIGINT ignored, and so would
# every command the tests start and then interrupt as a user's Ctrl-C does: the command would
# ignore it (Python keeps an inherited SIG_IGN) and run to its end. Handled here, it is reset
# to the default at each command's exec.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

from redundo.model.biped import BipedParameters, write_biped  # noqa: E402
from redundo.model.robot import URDF_DIR, Robot, load_robot  # noqa: E402

# On CI the property tests draw the same examples every run (a failure there is then
# reproducible, not a roll of the dice); elsewhere they explore new ones each time.
settings.register_profile("ci", derandomize=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture(scope="session")
def biped() -> Robot:
    """The paper's planar biped shipped in ``urdf/`` (three links per leg)."""
    return load_robot()


@pytest.fixture(scope="session")
def four_link_biped(tmp_path_factory: pytest.TempPathFactory) -> Robot:
    """A generated variant of the planar biped with four links per leg."""
    urdf_path, _ = write_biped(BipedParameters(links_per_leg=4), tmp_path_factory.mktemp("four_link"))
    return load_robot(urdf_path)


@pytest.fixture(scope="session")
def solo12() -> Robot:
    """Solo-12 from example-robot-data, on a free-flyer base."""
    return load_robot(spec=URDF_DIR / "solo12.toml")


@pytest.fixture(scope="session")
def talos() -> Robot:
    """TALOS's legs from example-robot-data (upper body locked), on a free-flyer base."""
    return load_robot(spec=URDF_DIR / "talos_legs.toml")


@pytest.hookimpl(tryfirst=True)
def pytest_cmdline_main(config: pytest.Config) -> None:
    """With pytest-xdist's ``-n N`` and no ``--dist``: each test file whole on one worker
    (``loadfile``), not its tests spread one by one (``load``), so that a file's module-scoped
    scenario runs are made once and its tests keep their order."""
    if getattr(config.option, "numprocesses", None) and getattr(config.option, "dist", None) == "no":
        config.option.dist = "loadfile"
