"""The per-body table: mass, com and inertia of every body from every source (the raw
URDF, mtr_dyn, Pinocchio, MuJoCo, Drake, iDynTree, the as-loaded model)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from mtr_dyn.engines.base import ENGINES, PER_BODY, PER_LINK
from mtr_dyn.model.robot import Robot

# Per-body model comparison: masses/inertias read from the same text agree to
# round-off; anything above this relative difference is a modelling difference.
BODY_RTOL = 1e-9


# ------------------------------------------------------------ model comparison --
def _combine_into_body(robot: Robot, b: int, per_link: dict[str, tuple[float, Any, Any]]):
    """Mass, com and inertia of our body ``b`` from per-link (mass, com, I) in link frames."""
    from mtr_dyn.model.inertia import combine, rotate_inertia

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


#: The engines of the per-body table, in column order, and how each reports inertias
#: (its record's ``body_inertias``): Pinocchio per joint body (fixed links merged, joint
#: frame); the others per URDF link in the link frame, combined here into our bodies.
BODY_ENGINES: tuple[str, ...] = tuple(rec.name for rec in ENGINES)
PER_BODY_ENGINES: tuple[str, ...] = tuple(r.name for r in ENGINES if r.body_inertias == PER_BODY)
PER_LINK_ENGINES: tuple[str, ...] = tuple(r.name for r in ENGINES if r.body_inertias == PER_LINK)


def body_table(
    robot: Robot,
    engines: Mapping[str, Any],
    urdf_path: str | None,
    *,
    loaded: Any = None,
) -> list[dict[str, Any]]:
    """Per body: mass (kg), com (m) and inertia about the com (kg m²) in the body frame,
    from the raw URDF, our model, each engine of ``engines`` and, for an "as loaded"
    row, the model ``example_robot_data.load`` returned (key ``as_loaded``).

    Args:
        engines: engine name (of BODY_ENGINES) -> adapter or None. Pinocchio's
            ``body_inertias()`` are per joint body (matched by our body's name); the
            others' per URDF link in the link frame, combined into our bodies as they
            parsed them.
        urdf_path: the URDF of the raw column (None or unreadable: no such column).
        loaded: the as-loaded Pinocchio model (per joint body, like Pinocchio).

    Every row's ``differs`` lists the sources that differ from mtr_dyn beyond BODY_RTOL.
    """
    unknown = sorted(set(engines) - set(BODY_ENGINES))
    if unknown:
        raise ValueError(f"body_table: unknown engine {unknown[0]!r}; expected one of "
                         f"{', '.join(BODY_ENGINES)}")
    raw = _raw_inertials(urdf_path)
    per_body = {k: _by_link(engines.get(k)) for k in PER_BODY_ENGINES}
    loaded_by_body = _by_link(loaded)
    per_link = {
        k: {bi.link_name: (bi.mass, bi.com_body, bi.inertia_com_body)
            for bi in engines[k].body_inertias()}
        for k in PER_LINK_ENGINES if engines.get(k) is not None
    }
    rows = []
    for b, body in enumerate(robot.bodies):
        if b == 0 and not robot.floating_base:
            continue
        entries = {"mtr_dyn": (body.mass, body.com, body.inertia)}
        if raw:
            entries["urdf"] = _combine_into_body(robot, b, raw)
        for k in BODY_ENGINES:
            if k in per_body and body.name in per_body[k]:
                entries[k] = _entry(per_body[k][body.name])
            elif k in per_link:
                entries[k] = _combine_into_body(robot, b, per_link[k])
        if body.name in loaded_by_body:
            entries["as_loaded"] = _entry(loaded_by_body[body.name])
        row: dict[str, Any] = {"body": body.name, "links": list(body.links)}
        for k, (m, c, I_) in entries.items():
            row[k] = {
                "mass": float(m),
                "com": [float(x) for x in np.asarray(c)],
                "inertia": [[float(x) for x in r] for r in np.asarray(I_)],
            }
        row["differs"] = _differs(entries)
        rows.append(row)
    return rows


def _raw_inertials(urdf_path: str | None) -> dict[str, tuple[float, Any, Any]]:
    """Per URDF link: (mass, com, inertia about the com) in the link frame, as written
    ({} without a readable URDF: the column is optional)."""
    if not urdf_path:
        return {}
    try:
        from mtr_dyn.engines.mujoco.adapter import urdf_inertials

        return {
            k: (u.mass, u.com_link, u.inertia_com_link)
            for k, u in urdf_inertials(urdf_path).items()
        }
    except Exception:  # noqa: BLE001 - the URDF column is optional
        return {}


def _entry(bi: Any) -> tuple[float, Any, Any]:
    return bi.mass, bi.com_body, bi.inertia_com_body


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
