"""One engine on one model in a process of its own: its layout and values, and an
engine that ends its process (an abort, pydrake's SystemExit, a hang) said in words."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers.crashing_engines import abort_loader, crashing, exit_loader, hang_loader
from helpers.model_pairs import arm_urdf, write

from mtr_dyn.dynamics.terms import evaluate
from mtr_dyn.engines.base import ENGINES
from mtr_dyn.io.urdf import load_urdf
from mtr_dyn.validation.engine_process import EngineProcess
from mtr_dyn.validation.sampling import sample_states
from mtr_dyn.validation.sources import file_source

ENGINE = ENGINES[0].name
#: The engines agree with ours to float64 round-off on a 3-joint arm (~1e-15).
ROUND_OFF = 1e-12


def _arm(tmp_path: Path):
    path = write(tmp_path / "arm.urdf", arm_urdf())
    return file_source(path), load_urdf(path)


@pytest.mark.engines
def test_the_engine_gives_its_layout_and_the_values_at_the_states(tmp_path: Path) -> None:
    src, robot = _arm(tmp_path)
    q, v, a = sample_states(robot, 3, seed=1)
    tau = np.asarray(evaluate(robot, q, v, a).tau)
    with EngineProcess(ENGINE, src, robot) as proc:
        assert proc.absent is None and proc.layout is not None
        assert proc.layout.joint_names == ("j1", "j2", "j3")
        assert (proc.layout.nq, proc.layout.nv, proc.layout.floating_base) == (3, 3, False)
        values = proc.values(["l3"], q, v, a, tau)
        again = proc.values(["l3"], q[:1], v[:1], a[:1], tau[:1])  # asked twice: one load
    assert not isinstance(values, str) and not isinstance(again, str)
    ours = evaluate(robot, q, v, a)
    np.testing.assert_allclose(values["mass_matrix"], ours.D, rtol=ROUND_OFF, atol=ROUND_OFF)
    np.testing.assert_allclose(values["forward_dynamics"], a, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(again["mass_matrix"], ours.D[:1], rtol=ROUND_OFF,
                               atol=ROUND_OFF)


@pytest.mark.parametrize(
    ("loader", "said"),
    [(abort_loader, "ended the process (SIGABRT)"),
     (exit_loader, "failed: SystemExit: Failure at unit_inertia.h:104")],
)
def test_an_engine_that_ends_its_process_is_said_not_raised(
    tmp_path: Path, loader: object, said: str
) -> None:
    src, robot = _arm(tmp_path)
    with EngineProcess(ENGINE, src, robot, implementations=crashing(ENGINE, loader)) as proc:
        assert proc.layout is None and said in (proc.absent or "")
        q = np.zeros((1, 3))
        assert said in str(proc.values([], q, q, q, q))


def test_a_hanging_engine_is_stopped_at_its_time_limit(tmp_path: Path) -> None:
    src, robot = _arm(tmp_path)
    impl = crashing(ENGINE, hang_loader)
    with EngineProcess(ENGINE, src, robot, timeout=3.0, implementations=impl) as proc:
        assert proc.layout is None and proc.absent == f"{ENGINE} took more than 3 s (stopped)"
