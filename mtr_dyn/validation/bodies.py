"""The per-body table: mass, com and inertia of every body from every source."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model import Robot

# Per-body model comparison: masses/inertias read from the same text agree to
# round-off; anything above this relative difference is a modelling difference.
BODY_RTOL = 1e-9


# ------------------------------------------------------------ model comparison --
def _combine_into_body(robot: Robot, b: int, per_link: dict[str, tuple[float, Any, Any]]):
    """Mass, com and inertia of our body ``b`` from per-link (mass, com, I) in link frames."""
    from ..inertia import combine, rotate_inertia

    parts = []
    for f in robot.frames:
        if f.body != b or f.name not in per_link:
            continue
        m, c, I_ = per_link[f.name]
        R, p = f.placement[:3, :3], f.placement[:3, 3]
        parts.append((m, R @ np.asarray(c) + p, rotate_inertia(R, np.asarray(I_))))
    if not parts:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    return combine(parts)


def body_table(
    robot: Robot, pin_robot: Any, mj_robot: Any, urdf_path: str, loaded: Any = None
) -> list[dict[str, Any]]:
    """Per body: mass, com and inertia about the com in the body frame, from the raw
    URDF, our model, Pinocchio's model, MuJoCo's compiled model and, for an "as loaded"
    row, the model ``example_robot_data.load`` returned (key ``as_loaded``)."""
    rows = []
    raw: dict[str, tuple[float, Any, Any]] = {}
    try:
        from ..engines.mujoco_engine import urdf_inertials

        raw = {
            k: (u.mass, u.com_link, u.inertia_com_link)
            for k, u in urdf_inertials(urdf_path).items()
        }
    except Exception:  # noqa: BLE001 - the URDF column is optional
        raw = {}
    pin_by_link: dict[str, Any] = {}
    if pin_robot is not None:
        for bi in pin_robot.body_inertias():
            pin_by_link[bi.link_name] = bi
    loaded_by_link = _by_link(loaded)
    mj_links: dict[str, tuple[float, Any, Any]] = {}
    if mj_robot is not None:
        for bi in mj_robot.body_inertias():
            mj_links[bi.link_name] = (bi.mass, bi.com_body, bi.inertia_com_body)
    for b, body in enumerate(robot.bodies):
        if b == 0 and not robot.floating_base:
            continue
        row: dict[str, Any] = {"body": body.name, "links": list(body.links)}
        entries = {"mtr_dyn": (body.mass, body.com, body.inertia)}
        if raw:
            entries["urdf"] = _combine_into_body(robot, b, raw)
        if body.name in pin_by_link:
            bi = pin_by_link[body.name]
            entries["pinocchio"] = (bi.mass, bi.com_body, bi.inertia_com_body)
        if mj_links:
            entries["mujoco"] = _combine_into_body(robot, b, mj_links)
        if body.name in loaded_by_link:
            bi = loaded_by_link[body.name]
            entries["as_loaded"] = (bi.mass, bi.com_body, bi.inertia_com_body)
        for k, (m, c, I_) in entries.items():
            row[k] = {
                "mass": float(m),
                "com": [float(x) for x in np.asarray(c)],
                "inertia": [[float(x) for x in r] for r in np.asarray(I_)],
            }
        row["differs"] = _differs(entries)
        rows.append(row)
    return rows


def _by_link(engine: Any) -> dict[str, Any]:
    """An engine's body inertias by link name ({} without an engine)."""
    return {} if engine is None else {bi.link_name: bi for bi in engine.body_inertias()}


def _differs(entries: dict[str, tuple[float, Any, Any]]) -> list[str]:
    """Which sources differ from ours, beyond ``BODY_RTOL``."""
    m0, c0, I0 = entries["mtr_dyn"]
    out = []
    for k, (m, c, I_) in entries.items():
        if k == "mtr_dyn":
            continue
        scale_m = max(abs(m0), abs(m), 1e-300)
        scale_I = max(float(np.max(np.abs(I0))), float(np.max(np.abs(I_))), 1e-300)
        scale_c = max(float(np.max(np.abs(c0))), float(np.max(np.abs(c))), 1e-3)
        if (
            abs(m - m0) > BODY_RTOL * scale_m
            or np.max(np.abs(np.asarray(I_) - I0)) > BODY_RTOL * scale_I
            or (max(m, m0) > 0 and np.max(np.abs(np.asarray(c) - c0)) > BODY_RTOL * scale_c)
        ):
            out.append(k)
    return out
