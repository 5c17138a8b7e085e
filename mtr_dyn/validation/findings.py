"""Findings: what the check noticed, in words (causes of disagreements, conventions,
engine messages, the Coriolis matrix, the worst sample)."""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.engines.base import AS_LOADED_ENGINE, ENGINES, MUJOCO
from mtr_dyn.model.robot import Robot
from mtr_dyn.validation.compare import (
    REL_FLOOR_FRACTION,
    STRUCTURAL_ZERO_RTOL,
    constant_mass_matrix,
)
from mtr_dyn.validation.results import TOLERANCES, FindingRecord, RobotResult
from mtr_dyn.validation.vote import vote_cause


def fmt(x: Any) -> str:
    return np.array2string(np.asarray(x, dtype=float), precision=5, separator=", ")


def engine_log_findings(res: RobotResult, messages: Any) -> None:
    """One ``engine_log`` finding per distinct engine message, with its count."""
    from mtr_dyn.engines.messages import message_counts, speaker

    for channel, text, count in message_counts(messages):
        who = speaker(channel)
        times = "once" if count == 1 else f"{count} times"
        res.findings.append(FindingRecord("engine_log", None, f"{who} {times}: {text}"))


def loading_log_findings(res: RobotResult, title: str, lines: Any) -> None:
    """One ``engine_log`` finding per distinct message engine ``title`` (its record's
    title) gave while loading: its adapter's own capture (``engine_messages``; Drake's
    ``parser_log``) and what it printed natively during its loader, counted
    (:func:`~mtr_dyn.engines.messages.loading_message_counts`)."""
    from mtr_dyn.engines.messages import loading_message_counts

    for text, count in loading_message_counts(tuple(lines)):
        times = "once" if count == 1 else f"{count} times"
        res.findings.append(
            FindingRecord("engine_log", None, f"{title} said while loading {times}: {text}")
        )


class _ListHandler(logging.Handler):
    def __init__(self, sink: list[str]) -> None:
        super().__init__(logging.INFO)
        self.sink = sink

    def emit(self, record: logging.LogRecord) -> None:
        # An adapter that collects the log itself while loading (Drake's parser
        # warnings go to its engine_messages) has its own handler on the logger then:
        # those records are its, not to be counted twice.
        if any(h is not self for h in logging.getLogger(record.name).handlers):
            return
        self.sink.append(f"{record.levelname.lower()}: {record.getMessage()}")


@contextlib.contextmanager
def captured_python_log(name: str) -> Iterator[list[str]]:
    """The records of Python logger ``name`` (Drake's C++ log is routed to the logger its
    record names, ``python_logger``), collected instead of printed (except those an
    adapter collects itself, see ``_ListHandler``); the logger's handlers and
    propagation restored."""
    logger = logging.getLogger(name)
    sink: list[str] = []
    handler = _ListHandler(sink)
    propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False  # not to the root logger (or Python's last-resort print)
    try:
        yield sink
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


def python_log_findings(res: RobotResult, who: str, records: list[str]) -> None:
    """One ``engine_log`` finding per distinct logged message, with its count."""
    from mtr_dyn.engines.messages import MAX_DISTINCT_MESSAGES, MAX_MESSAGE_CHARS

    counts: dict[str, int] = {}
    for text in records:
        key = " ".join(text.split())[:MAX_MESSAGE_CHARS]
        counts[key] = counts.get(key, 0) + 1
    ranked = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))[:MAX_DISTINCT_MESSAGES]
    for text, count in ranked:
        times = "once" if count == 1 else f"{count} times"
        res.findings.append(FindingRecord("engine_log", None, f"{who} logged {times}: {text}"))


def conventions_applied(robot: Robot, engines: Mapping[str, Any]) -> dict[str, Any]:
    """The convention maps this robot needed, in words and indices (``engines``: name
    -> the loaded adapter)."""
    out: dict[str, Any] = {
        "free_flyer": (
            "Pinocchio q [p, qx, qy, qz, qw], v [Rᵀṗ, ω_base] (as mtr_dyn); MuJoCo qpos "
            "[p, qw, qx, qy, qz], qvel [ṗ_world, ω_base]: v = S v_mj, S = blkdiag(Rᵀ, I, P), "
            "M_mj = Sᵀ M S, bias needs the velocity-product term v_lin × ω"
            if robot.floating_base
            else "none (fixed base)"
        ),
        "continuous_joints": [j.name for j in robot.joints if j.kind == "continuous"],
        "ball_joints": [j.name for j in robot.joints if j.kind == "ball"],
        "armature": {robot.dof_names[i]: float(x) for i, x in enumerate(robot.armature) if x},
        "mimic_joints_independent": [j.name for j in robot.joints if j.mimic is not None],
    }
    for name, engine in engines.items():
        layout = getattr(engine, "layout", None)
        if layout is None or not hasattr(layout, "v_index"):
            continue
        idx = [int(i) for i in layout.v_index]
        out[f"{name}_v_index"] = idx
        out[f"{name}_order_differs"] = idx != sorted(idx)
    return out


def diagnose(
    res: RobotResult,
    robot: Robot,
    values: dict[str, dict[str, np.ndarray]],
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
) -> None:
    """Name the cause of every failed comparison."""
    failed = [c for c in res.comparisons if not c.passed]
    if not failed:
        return
    differing = [row for row in res.body_table if row.get("differs")]
    for row in differing:
        for src in row["differs"]:
            o, t = row["mtr_dyn"], row[src]
            res.findings.append(
                FindingRecord(
                    "body_model_differs",
                    row["body"],
                    f"body {row['body']!r}: mtr_dyn mass {o['mass']:.6g} kg, com {fmt(o['com'])}, "
                    f"inertia diag {fmt(np.diag(o['inertia']))}; {src} mass {t['mass']:.6g} kg, "
                    f"com {fmt(t['com'])}, inertia diag {fmt(np.diag(t['inertia']))}",
                )
            )
    sameframe = [f.body for f in res.findings if f.kind == "mujoco_sameframe"]
    by_quantity = {v["quantity"]: v for v in res.votes}
    for c in failed:
        names = c.pair.split("~")
        if res.source == "as loaded" and AS_LOADED_ENGINE in names:
            names.append("as_loaded")  # the row's Pinocchio is the loader's model
        # Body rows compare every source with mtr_dyn: a row explains this pair when one
        # of the pair's sources differs from mtr_dyn (and mtr_dyn itself is the other,
        # or the two engines differ from it differently).
        bodies = sorted({r["body"] for r in differing if set(r["differs"]) & set(names)})
        causes = []
        the_vote = by_quantity.get(c.quantity)
        said = vote_cause(the_vote, c.pair)
        if said:
            causes.append(said)
        for r in ENGINES:  # a quirk of an engine's pinned version (its record's)
            for quantity, kind, why in r.quirks:
                if c.quantity == quantity and r.name in names and res.source == kind:
                    causes.append(why)
        if bodies:
            causes.append("bodies whose models differ: " + ", ".join(bodies))
        if MUJOCO.name in names and sameframe:
            causes.append(
                "MuJoCo drops the com offset or inertia rotation of 'sameframe' bodies: "
                + ", ".join(str(b) for b in sameframe)
            )
        odd_ours = the_vote is not None and the_vote["odd"] == "mtr_dyn"
        if odd_ours and not bodies and not (sameframe and MUJOCO.name in names):
            causes.append(
                "the body models agree and the engines agree with each other, "
                "so the difference is in mtr_dyn's formula"
            )
        elif not causes:
            causes.append("the body models agree; no model difference explains it")
        res.findings.append(
            FindingRecord(
                "quantity_disagrees",
                None,
                f"{c.quantity} {c.pair}: max relative error {c.max_rel:.3e} (tolerance "
                f"{c.tolerance:.0e}) at sample {c.worst_sample}; " + "; ".join(causes),
            )
        )


def coriolis_matrix_finding(
    res: RobotResult, robot: Robot, pin_robot: Any, q: np.ndarray, v: np.ndarray
) -> None:
    """Compare our Christoffel(+Hamel) C with Pinocchio's computeCoriolisMatrix.

    Relative figures are against the robot's scale (‖D‖·‖q̇‖ times the floor fraction,
    the scale of C and of Ḋ), never against a norm that may be round-off: where the
    structure makes C ≡ 0 (:func:`~.compare.constant_mass_matrix`), the matrices are
    not compared, and what each gives is said.
    """
    n = min(len(q), 3)
    C_ours = dyn.coriolis_matrix(robot, q[:n], v[:n])
    Ddot = dyn.mass_matrix_rate(robot, q[:n], v[:n])
    D = dyn.mass_matrix(robot, q[:n])
    C_pin = [np.asarray(pin_robot.coriolis_matrix(q[i], v[i])) for i in range(n)]
    # The natural scale of C (kg m²/s): ‖D‖ ‖q̇‖ per rad, at each sample.
    scales = [float(np.linalg.norm(D[i]) * np.linalg.norm(v[i])) for i in range(n)]
    structure = constant_mass_matrix(robot)
    if structure is not None:
        entries = [
            max(float(np.max(np.abs(C_ours[i]))), float(np.max(np.abs(C_pin[i]))))
            / max(scales[i], 1e-300)
            for i in range(n)
        ]
        largest = max(entries, default=0.0)
        said = (
            "both are zero to round-off"
            if largest <= STRUCTURAL_ZERO_RTOL
            else f"yet an entry reaches {largest:.1e} of ‖D‖·‖q̇‖, and C is not zero here"
        )
        res.findings.append(
            FindingRecord(
                "coriolis_matrix",
                None,
                "not compared with Pinocchio's computeCoriolisMatrix: C ≡ 0 by structure ("
                + structure.removeprefix("zero by structure: ")
                + f"); {said} (largest entry of ours and Pinocchio's over {n} samples)",
            )
        )
        return
    rel_c = skew_res = skew_pin = 0.0
    for i in range(n):
        Cp = C_pin[i]
        floor = max(REL_FLOOR_FRACTION * scales[i], 1e-300)
        scale = max(np.linalg.norm(Cp), np.linalg.norm(C_ours[i]), floor)
        rel_c = max(rel_c, float(np.linalg.norm(Cp - C_ours[i]) / scale))
        dscale = max(np.linalg.norm(Ddot[i]), floor)
        skew_res = max(skew_res, float(np.linalg.norm(Ddot[i] - C_ours[i] - C_ours[i].T) / dscale))
        skew_pin = max(skew_pin, float(np.linalg.norm(Ddot[i] - Cp - Cp.T) / dscale))
    same = rel_c <= TOLERANCES["coriolis"]
    res.findings.append(
        FindingRecord(
            "coriolis_matrix",
            None,
            ("equal to" if same else "differs from")
            + f" Pinocchio's computeCoriolisMatrix (max relative difference {rel_c:.2e} over {n} "
            f"samples); Ḋ = C + Cᵀ holds to {skew_res:.1e} for ours and {skew_pin:.1e} for "
            "Pinocchio's; C q̇ is unique and compared above"
            + (
                ""
                if same
                else " (the matrix is not unique: with quasi-velocities (a floating base's "
                "body-frame twist, a ball joint's child-frame ω) ours carries the "
                "Boltzmann-Hamel terms)"
                if robot.floating_base or any(j.kind == "ball" for j in robot.joints)
                else ""
            ),
        )
    )


def record_worst(
    res: RobotResult,
    values: dict[str, dict[str, np.ndarray]],
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
) -> None:
    for c in res.comparisons:
        key = c.quantity
        best = res.worst.get(key)
        if best is None or c.max_rel > best["max_rel"]:
            i = c.worst_sample
            res.worst[key] = {
                "pair": c.pair,
                "max_rel": c.max_rel,
                "sample": i,
                "q": q[i].tolist(),
                "v": v[i].tolist(),
                "a": a[i].tolist(),
            }
    for comp in res.comparisons:
        if comp.quantity != "mass_matrix":
            continue
        x_name, y_name = comp.pair.split("~")
        i = comp.worst_sample
        d = np.abs(values[x_name]["mass_matrix"][i] - values[y_name]["mass_matrix"][i])
        res.mass_matrix_delta[comp.pair] = d.tolist()
