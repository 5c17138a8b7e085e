"""Random robots through iDynTree: ours, Pinocchio and iDynTree on the same URDF text.

The trees of ``strategies.random_urdf`` (1 to 10 bodies; revolute, continuous,
prismatic and fixed joints with random axes and origins; masses log-uniform over six
decades; fixed or floating base) are written to a temporary file and loaded by our
parser, Pinocchio and iDynTree. Every quantity of iDynTree must agree with ours and
with Pinocchio's within ``_tolerances.algorithm_rtol`` (three algorithms that sum
different terms), norm-wise, against the scale of the summed terms (``Scale`` of
tests/helpers/scale.py). Forward dynamics is judged by its backward error, as in
tests/dynamics/test_properties.py: q̈ itself is only as accurate as κ(M) allows.
"""

from __future__ import annotations

import os
import tempfile

import numpy as np
import pytest
from helpers.record import record
from helpers.scale import Scale
from helpers.strategies import RandomRobot, random_urdf
from helpers.tolerances import algorithm_rtol, rel_err
from hypothesis import HealthCheck, given, settings

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.io.urdf import robot_from_urdf_text
from mtr_dyn.kinematics.jacobian import link_jacobians
from mtr_dyn.validation.evaluate import jacobian_links
from mtr_dyn.validation.sampling import sample_states

pytestmark = pytest.mark.engines
if os.environ.get("CI", "").lower() != "true":  # CI installs the engines extra: no skip
    pytest.importorskip("idyntree.bindings", reason="needs idyntree (the engines extra)")

SAMPLES = 2
SEED = 11
MAX_BODIES = 10
MIN_MASS, MAX_MASS = 1e-3, 1e3
# Two engine loads and a few calls per example (~20 ms): 25 examples take a second or so.
MAX_EXAMPLES = 25


def _values(e, robot, q, v, a, tau) -> dict[str, np.ndarray]:
    links = jacobian_links(robot)
    return {
        "mass_matrix": e.mass_matrix(q),
        "bias_forces": e.bias_forces(q, v),
        "gravity": e.gravity(q),
        "coriolis": e.coriolis(q, v),
        "inverse_dynamics": e.inverse_dynamics(q, v, a),
        "jacobian": np.concatenate(e.jacobians(q, links)) if links else np.zeros((0, len(v))),
        "kinetic_energy": np.array(e.kinetic_energy(q, v)),
        "potential_energy": np.array(e.potential_energy(q)),
    }


def _ours(robot, q, v, a) -> dict[str, np.ndarray]:
    links = jacobian_links(robot)
    J = link_jacobians(robot, q[None], links)[0].reshape(-1, robot.nv) if links else None
    return {
        "mass_matrix": dyn.mass_matrix(robot, q),
        "bias_forces": dyn.coriolis_forces(robot, q, v) + dyn.gravity_vector(robot, q),
        "gravity": dyn.gravity_vector(robot, q),
        "coriolis": dyn.coriolis_forces(robot, q, v),
        "inverse_dynamics": dyn.inverse_dynamics(robot, q, v, a),
        "jacobian": J if links else np.zeros((0, robot.nv)),
        "kinetic_energy": np.array(dyn.kinetic_energy(robot, q, v)),
        "potential_energy": np.array(dyn.potential_energy(robot, q)),
    }


def _floors(sc: Scale, v: np.ndarray) -> dict[str, float]:
    """The size of the terms each quantity sums (the floor of rel_err)."""
    W2 = sc.inertia * sc.W**2
    return {
        "mass_matrix": 0.0,  # sums of PSD terms: no cancellation on the diagonal
        "bias_forces": sc.force,
        "gravity": sc.M * sc.L * sc.g,
        "coriolis": W2,
        "inverse_dynamics": sc.force,
        "jacobian": max(sc.L, 1.0),
        "kinetic_energy": W2,
        "potential_energy": sc.M * sc.L * sc.g,
    }


@settings(
    max_examples=MAX_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(random_urdf(max_bodies=MAX_BODIES, min_mass=MIN_MASS, max_mass=MAX_MASS))
def test_random_robot_idyntree_agrees(rr: RandomRobot) -> None:
    from mtr_dyn.engines.idyntree.adapter import load_idyntree
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio

    robot = robot_from_urdf_text(rr.urdf, rr.floating_base, file="random.urdf")
    with tempfile.TemporaryDirectory(prefix="mtr_dyn_idt_") as tmp:
        path = os.path.join(tmp, "random.urdf")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(rr.urdf)
        idt = load_idyntree(path, floating_base=rr.floating_base, joint_names=robot.joint_names)
        pin = load_pinocchio(path, floating_base=rr.floating_base, joint_names=robot.joint_names)
    assert idt.engine_messages == ()
    tol = algorithm_rtol(len(robot.bodies))
    qs, vs, as_ = sample_states(robot, SAMPLES, SEED)
    for q, v, a in zip(qs, vs, as_, strict=True):
        sc = Scale(robot, q, v, a)
        floors = _floors(sc, v)
        mine, ref_p, ref_o = (
            _values(idt, robot, q, v, a, None),
            _values(pin, robot, q, v, a, None),
            _ours(robot, q, v, a),
        )
        for name, x in mine.items():
            for pair, ref in (("pinocchio", ref_p[name]), ("mtr_dyn", ref_o[name])):
                err = rel_err(x, ref, floors[name])
                record(f"idyntree/random/{name}~{pair}", err, tol)
                assert err <= tol, (name, pair, err, tol)
        # Forward dynamics: backward error against our own τ(q, v, q̈).
        tau = dyn.inverse_dynamics(robot, q, v, a)
        a_fd = idt.forward_dynamics(q, v, tau)
        M = dyn.mass_matrix(robot, q)
        floor = sc.force + float(np.linalg.norm(M) * np.linalg.norm(a_fd))
        err = rel_err(dyn.inverse_dynamics(robot, q, v, a_fd), tau, floor)
        record("idyntree/random/forward_dynamics residual", err, tol)
        assert err <= tol, ("forward_dynamics", err, tol)
