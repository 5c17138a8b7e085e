"""Findings: what the check noticed, in words (causes of disagreements, conventions,
engine messages, the Coriolis matrix, the worst sample)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import dynamics as dyn
from ..model import Robot
from .results import PAIRS, TOLERANCES, FindingRecord, RobotResult


def fmt(x: Any) -> str:
    return np.array2string(np.asarray(x, dtype=float), precision=5, separator=", ")


def engine_log_findings(res: RobotResult, messages: Any) -> None:
    """One ``engine_log`` finding per distinct engine message, with its count."""
    from ..engines.messages import message_counts

    for channel, text, count in message_counts(messages):
        who = "MuJoCo warned" if channel == "mujoco" else "an engine printed"
        times = "once" if count == 1 else f"{count} times"
        res.findings.append(FindingRecord("engine_log", None, f"{who} {times}: {text}"))


def conventions_applied(robot: Robot, pin_robot: Any, mj_robot: Any) -> dict[str, Any]:
    """The convention maps this robot needed, in words and indices."""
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
    if pin_robot is not None:
        idx = [int(i) for i in pin_robot.layout.v_index]
        out["pinocchio_v_index"] = idx
        out["pinocchio_order_differs"] = idx != sorted(idx)
    if mj_robot is not None:
        idx = [int(i) for i in mj_robot.layout.v_index]
        out["mujoco_v_index"] = idx
        out["mujoco_order_differs"] = idx != sorted(idx)
    return out


def _odd_one_out(quantity: str, pair: str, passed: set[tuple[str, str]]) -> str | None:
    """The implementation of a failed ``pair`` that also fails with the third one, when
    the other two agree: the odd one out of three."""
    names = pair.split("~")
    others = [p for p in PAIRS if p != pair]
    for odd in names:
        keep = [n for n in names if n != odd][0]
        third = [p for p in others if odd not in p.split("~") and keep in p.split("~")]
        if third and (quantity, third[0]) in passed:
            return odd
    return None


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
    passed = {(c.quantity, c.pair) for c in res.comparisons if c.passed}
    for c in failed:
        names = c.pair.split("~")
        if res.source == "as loaded" and "pinocchio" in names:
            names.append("as_loaded")  # the row's Pinocchio is the loader's model
        # Body rows compare every source with mtr_dyn: a row explains this pair when one
        # of the pair's sources differs from mtr_dyn (and mtr_dyn itself is the other,
        # or the two engines differ from it differently).
        bodies = sorted({r["body"] for r in differing if set(r["differs"]) & set(names)})
        causes = []
        odd = _odd_one_out(c.quantity, c.pair, passed)
        if odd:
            causes.append(f"{odd} differs from the other two, which agree")
        if c.quantity == "kinetic_energy" and "pinocchio" in names and res.source == "mjcf":
            causes.append(
                "pin 4.1.0's computeKineticEnergy leaves out the armature of "
                "JointModelRevoluteUnaligned joints (crba, rnea and aba keep it)"
            )
        if bodies:
            causes.append("bodies whose models differ: " + ", ".join(bodies))
        if "mujoco" in names and sameframe:
            causes.append(
                "MuJoCo drops the com offset of 'sameframe' bodies: "
                + ", ".join(str(b) for b in sameframe)
            )
        if not causes:
            if "mtr_dyn" in names and (c.quantity, "pinocchio~mujoco") in passed:
                causes.append(
                    "the body models agree and the engines agree with each other, "
                    "so the difference is in mtr_dyn's formula"
                )
            else:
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
    """Compare our Christoffel(+Hamel) C with Pinocchio's computeCoriolisMatrix."""
    n = min(len(q), 3)
    C_ours = dyn.coriolis_matrix(robot, q[:n], v[:n])
    Ddot = dyn.mass_matrix_rate(robot, q[:n], v[:n])
    rel_c = skew_res = skew_pin = 0.0
    for i in range(n):
        Cp = pin_robot.coriolis_matrix(q[i], v[i])
        scale = max(np.linalg.norm(Cp), np.linalg.norm(C_ours[i]), 1e-300)
        rel_c = max(rel_c, float(np.linalg.norm(Cp - C_ours[i]) / scale))
        dscale = max(np.linalg.norm(Ddot[i]), 1e-300)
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
    for pair in PAIRS:
        x_name, y_name = pair.split("~")
        if x_name in values and y_name in values:
            comp = next(
                (c for c in res.comparisons if c.pair == pair and c.quantity == "mass_matrix"), None
            )
            if comp is None:
                continue
            i = comp.worst_sample
            d = np.abs(values[x_name]["mass_matrix"][i] - values[y_name]["mass_matrix"][i])
            res.mass_matrix_delta[pair] = d.tolist()
