"""Bit-level fingerprint of mtr_dyn's numerical outputs, through the public API only.

    python hash_outputs.py OUT.txt            # numba path (default)
    MTR_DYN_NO_NUMBA=1 python hash_outputs.py OUT.txt   # numpy path

Prints one line per output, ``name sha256``, and writes the same lines to OUT.txt
(first line: a ``#`` header naming the path taken, so files of different modes
never compare equal by accident). Every array is hashed as
``dtype.str + shape + bytes(np.ascontiguousarray(x))``, so a change of value
(any bit, -0.0 vs 0.0 included), shape or dtype changes its hash. A call that
raises is recorded as ``name ERROR:<ExceptionType>`` instead of stopping the run.

Run it from a directory outside the source trees so that ``import mtr_dyn`` is
whatever PYTHONPATH (or the installed package) points to: the tree being hashed.
Models: panda, talos, solo12 (``mtr_dyn.load``) and two MJCF models with ball joints
read from this checkout's tests/data, whichever tree is hashed
(mjcf/ball/ball_arm.xml: fixed base, two joints in one body;
derivatives/free_ball.xml: free base + ball + hinge + slide).
Batch sizes: 8 (everything), 2 (the nv^4 second derivatives), 37 (>= the 32-state
block of the compiled composite kernel, with a remainder), 520 (> the 512-state
numpy chunk), 0 (empty batch), single states; threads=2 variants where offered.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import sys
import time
from pathlib import Path

import numpy as np

import mtr_dyn

HERE = Path(__file__).resolve().parent
DATA = HERE.parent / "tests" / "data"
MODELS = {
    "panda": lambda: mtr_dyn.load("panda"),
    "talos": lambda: mtr_dyn.load("talos"),
    "solo12": lambda: mtr_dyn.load("solo12"),
    "ball_arm": lambda: mtr_dyn.load_mjcf(DATA / "mjcf" / "ball" / "ball_arm.xml"),
    "free_ball": lambda: mtr_dyn.load_mjcf(DATA / "derivatives" / "free_ball.xml"),
}

LINES: list[str] = []


# ------------------------------------------------------------------ hashing --
def _feed(h, x) -> None:
    """Feed a canonical, type-tagged byte encoding of ``x`` into hash ``h``."""
    if x is None:
        h.update(b"N;")
    elif isinstance(x, (bool, np.bool_)):
        h.update(b"b" + (b"1" if x else b"0") + b";")
    elif isinstance(x, str):
        b = x.encode()
        h.update(b"s%d:" % len(b) + b)
    elif isinstance(x, (int, float, complex, np.number, np.ndarray)):
        a = np.ascontiguousarray(x)
        if a.dtype == object:
            h.update(b"O%d:" % a.size)
            for e in a.ravel():
                _feed(h, e)
            return
        h.update(f"a{a.dtype.str}{a.shape}:".encode())
        h.update(a.tobytes())
    elif dataclasses.is_dataclass(x) and not isinstance(x, type):
        h.update(f"D{type(x).__name__}{{".encode())
        for f in dataclasses.fields(x):
            h.update(f.name.encode() + b"=")
            _feed(h, getattr(x, f.name))
        h.update(b"}")
    elif isinstance(x, dict):
        h.update(b"d%d{" % len(x))
        for k in sorted(x, key=str):
            _feed(h, str(k))
            _feed(h, x[k])
        h.update(b"}")
    elif isinstance(x, (tuple, list)):
        h.update(b"t%d(" % len(x))
        for e in x:
            _feed(h, e)
        h.update(b")")
    else:
        raise TypeError(f"cannot hash {type(x)!r}")


def digest(x) -> str:
    h = hashlib.sha256()
    _feed(h, x)
    return h.hexdigest()


def emit(name: str, value) -> None:
    """One line for ``value``; tuples and dataclasses also get one line per part."""
    LINES.append(f"{name} {digest(value)}")
    print(LINES[-1], flush=True)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            emit(f"{name}.{f.name}", getattr(value, f.name))
    elif isinstance(value, tuple) and value and not all(isinstance(e, str) for e in value):
        for i, e in enumerate(value):
            emit(f"{name}.{i}", e)


def run(name: str, fn, *args, **kwargs) -> None:
    try:
        value = fn(*args, **kwargs)
    except Exception as exc:  # recorded, so that before/after differ visibly
        LINES.append(f"{name} ERROR:{type(exc).__name__}")
        print(LINES[-1], "|", str(exc)[:200], flush=True)
        return
    emit(name, value)


# ------------------------------------------------------------------ outputs --
def states(robot, B: int, seed: int):
    rng = np.random.default_rng(seed)
    Q = mtr_dyn.random_configuration(robot, rng, size=B)
    V = rng.standard_normal((B, robot.nv))
    A = rng.standard_normal((B, robot.nv))
    TAU = rng.standard_normal((B, robot.nv)) * 5.0
    return Q, V, A, TAU


def cheap_batched(pre: str, r, Q, V, A, TAU, threads=None) -> None:
    """The functions with a batched fast path (and a ``threads`` argument)."""
    kw = {} if threads is None else {"threads": threads}
    run(f"{pre}/mass_matrix", mtr_dyn.mass_matrix, r, Q, **kw)
    run(f"{pre}/bias_forces", mtr_dyn.bias_forces, r, Q, V, **kw)
    run(f"{pre}/coriolis_forces", mtr_dyn.coriolis_forces, r, Q, V, **kw)
    run(f"{pre}/gravity_vector", mtr_dyn.gravity_vector, r, Q, **kw)
    run(f"{pre}/inverse_dynamics", mtr_dyn.inverse_dynamics, r, Q, V, A, **kw)
    run(f"{pre}/forward_dynamics", mtr_dyn.forward_dynamics, r, Q, V, TAU, **kw)
    run(f"{pre}/kinetic_energy", mtr_dyn.kinetic_energy, r, Q, V, **kw)
    run(f"{pre}/evaluate", mtr_dyn.evaluate, r, Q, V, A, TAU, **kw)
    run(f"{pre}/evaluate_noa", mtr_dyn.evaluate, r, Q, V, **kw)
    if threads is None:
        run(f"{pre}/newton_euler", mtr_dyn.newton_euler, r, Q, V, A)
        run(f"{pre}/newton_euler_nograv", mtr_dyn.newton_euler, r, Q, V, A, gravity=False)
        run(f"{pre}/potential_energy", mtr_dyn.potential_energy, r, Q)


def full(pre: str, r, q, v, a, tau) -> None:
    """Everything, for one state (1-d inputs) or a batch (2-d inputs)."""
    cheap_batched(pre, r, q, v, a, tau)
    run(f"{pre}/coriolis_matrix", mtr_dyn.coriolis_matrix, r, q, v)
    run(f"{pre}/mass_matrix_derivatives", mtr_dyn.mass_matrix_derivatives, r, q)
    run(f"{pre}/christoffel", mtr_dyn.christoffel, r, q)
    run(f"{pre}/mass_matrix_rate", mtr_dyn.mass_matrix_rate, r, q, v)
    run(f"{pre}/forward_kinematics", mtr_dyn.forward_kinematics, r, q)
    run(f"{pre}/com_positions", mtr_dyn.com_positions, r, q)
    run(f"{pre}/link_jacobians", mtr_dyn.link_jacobians, r, q)
    run(f"{pre}/link_jacobians_all", mtr_dyn.link_jacobians, r, q, list(r.link_names))
    for link in r.link_names:
        run(f"{pre}/geometric_jacobian[{link}]", mtr_dyn.geometric_jacobian, r, q, link)
        run(f"{pre}/link_pose[{link}]", mtr_dyn.link_pose, r, q, link)
    last = r.link_names[-1]
    point = np.array([0.1, -0.2, 0.3])
    run(f"{pre}/geometric_jacobian_point[{last}]", mtr_dyn.geometric_jacobian, r, q, last, point)
    run(f"{pre}/gravity_derivatives", mtr_dyn.gravity_derivatives, r, q)
    run(f"{pre}/inverse_dynamics_derivatives", mtr_dyn.inverse_dynamics_derivatives, r, q, v, a)
    run(
        f"{pre}/inverse_dynamics_derivative_terms",
        mtr_dyn.inverse_dynamics_derivative_terms,
        r,
        q,
        v,
        a,
    )
    run(f"{pre}/forward_dynamics_derivatives", mtr_dyn.forward_dynamics_derivatives, r, q, v, tau)
    run(f"{pre}/coriolis_force_derivatives", mtr_dyn.coriolis_force_derivatives, r, q, v)
    run(
        f"{pre}/coriolis_force_velocity_derivatives",
        mtr_dyn.coriolis_force_velocity_derivatives,
        r,
        q,
        v,
    )


def single_extras(pre: str, r, q) -> None:
    """Kinematics helpers on one state's end-link Jacobian."""
    last = r.link_names[-1]
    wrench = np.array([1.0, -2.0, 3.0, 0.4, -0.5, 0.6])
    run(f"{pre}/static_recursion[{last}]", mtr_dyn.static_recursion, r, q, last, wrench)
    run(
        f"{pre}/joint_torques_from_wrench[{last}]",
        mtr_dyn.joint_torques_from_wrench,
        r,
        q,
        last,
        wrench,
    )
    J = mtr_dyn.geometric_jacobian(r, q, last)
    run(f"{pre}/pinv", mtr_dyn.pinv, J)
    run(f"{pre}/damped_pinv", mtr_dyn.damped_pinv, J, 0.05)
    run(f"{pre}/manipulability", mtr_dyn.manipulability, J)
    run(f"{pre}/manipulability_nonzero", mtr_dyn.manipulability, J, "nonzero")
    run(f"{pre}/condition_number", mtr_dyn.condition_number, J)
    run(f"{pre}/singular_directions", mtr_dyn.singular_directions, J)


def model_fingerprint(name: str, r) -> None:
    emit(f"{name}/model/dims", (int(r.nq), int(r.nv), bool(r.floating_base)))
    emit(f"{name}/model/names", (tuple(r.link_names), tuple(r.joint_names), tuple(r.dof_names)))
    emit(f"{name}/model/bodies", r.bodies)
    emit(f"{name}/model/joints", r.joints)
    emit(f"{name}/model/frames", r.frames)
    emit(f"{name}/model/findings", r.findings)
    emit(f"{name}/model/gravity_armature_mass", (r.gravity, r.armature, float(r.mass)))
    emit(f"{name}/neutral", mtr_dyn.neutral(r))
    emit(f"{name}/neutral3", mtr_dyn.neutral(r, size=3))
    rng = np.random.default_rng(0)
    emit(f"{name}/random_configuration_single", mtr_dyn.random_configuration(r, rng))


def robot_outputs(name: str) -> None:
    t0 = time.perf_counter()
    r = MODELS[name]()
    model_fingerprint(name, r)
    Q, V, A, TAU = states(r, 8, 0)
    emit(f"{name}/inputs_b8", (Q, V, A, TAU))
    full(f"{name}/b8", r, Q, V, A, TAU)
    full(f"{name}/single", r, Q[0], V[0], A[0], TAU[0])
    single_extras(f"{name}/single", r, Q[0])
    # The nv^4 route: a small batch and one state.
    run(
        f"{name}/b2/mass_matrix_second_derivatives",
        mtr_dyn.mass_matrix_second_derivatives,
        r,
        Q[:2],
    )
    run(
        f"{name}/single/mass_matrix_second_derivatives",
        mtr_dyn.mass_matrix_second_derivatives,
        r,
        Q[0],
    )
    # Block path of the compiled composite kernel (>= 32 states, with a remainder).
    Q, V, A, TAU = states(r, 37, 1)
    emit(f"{name}/inputs_b37", (Q, V, A, TAU))
    cheap_batched(f"{name}/b37", r, Q, V, A, TAU)
    cheap_batched(f"{name}/b37t2", r, Q, V, A, TAU, threads=2)
    run(f"{name}/b37/link_jacobians", mtr_dyn.link_jacobians, r, Q)
    run(f"{name}/b37/forward_kinematics", mtr_dyn.forward_kinematics, r, Q)
    # More states than a numpy chunk (512).
    Q, V, A, TAU = states(r, 520, 2)
    emit(f"{name}/inputs_b520", (Q, V, A, TAU))
    cheap_batched(f"{name}/b520", r, Q, V, A, TAU)
    cheap_batched(f"{name}/b520t2", r, Q, V, A, TAU, threads=2)
    # Empty batch.
    Q, V, A, TAU = states(r, 0, 3)
    cheap_batched(f"{name}/b0", r, Q, V, A, TAU)
    print(f"# {name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = Path(sys.argv[1])
    mode = os.environ.get("MTR_DYN_NO_NUMBA", "")
    LINES.append(
        f"# mtr_dyn {mtr_dyn.__version__} MTR_DYN_NO_NUMBA={mode!r} numpy {np.__version__}"
    )
    print(f"# mtr_dyn from {mtr_dyn.__file__}", file=sys.stderr)
    t0 = time.perf_counter()
    for name in MODELS:
        robot_outputs(name)
    out.write_text("\n".join(LINES) + "\n")
    n_err = sum("ERROR:" in line for line in LINES)
    print(
        f"# {len(LINES) - 1} hashes ({n_err} errors) -> {out} in {time.perf_counter() - t0:.1f} s",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
