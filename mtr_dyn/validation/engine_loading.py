"""Loading the engines for a check: MuJoCo with its inertia fallback, refusals in words."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model import Robot
from .findings import fmt
from .results import FindingRecord, RobotResult
from .sources import RobotSource


def load_mujoco_model(
    src: RobotSource, robot: Robot, res: RobotResult, fix_inertias: bool, errors: list[str]
) -> Any:
    """MuJoCo's model of ``src``, or None; a refusal becomes a finding with MuJoCo's
    message, and with ``fix_inertias`` the model is compiled again with bounds and
    the raw URDF inertias written back (what the importer changed: more findings)."""
    from ..engines import EngineError, load_mujoco

    srdf = src.srdf_path if src.use_srdf_armature else None
    kwargs = {
        "floating_base": src.floating_base,
        "srdf_path": srdf,
        "joint_names": robot.joint_names,
    }
    try:
        return load_mujoco(src.urdf_path, **kwargs)
    except EngineError as exc:
        msg = getattr(exc, "engine_message", str(exc))
        body = body_in_message(robot, msg)
        res.findings.append(
            FindingRecord(
                "mujoco_refused",
                body,
                f"MuJoCo refused the URDF: {' '.join(msg.split())}{urdf_values(src, body)}",
            )
        )
        if not fix_inertias:
            errors.append(
                f"mujoco: {msg} [with --fix-inertias (the default) mtr-dyn compiles it with "
                "bounds and compares the raw URDF inertias]"
            )
            return None
    except (ValueError, KeyError, RuntimeError) as exc:
        errors.append(f"mujoco: {exc}")
        res.findings.append(FindingRecord("engine_refused", None, f"mujoco: {exc}"))
        return None
    try:
        mj_robot = load_mujoco(src.urdf_path, fix_inertias=True, **kwargs)
    except (EngineError, ValueError) as exc:
        errors.append(f"mujoco (bounded): {exc}")
        return None
    res.findings.append(
        FindingRecord(
            "mujoco_raw_inertias",
            None,
            "compiled with mass/inertia bounds (and a placeholder for tensors that are not "
            "positive definite), then the raw URDF inertias were written back into the "
            "compiled model, so the engines compare the same inertias",
        )
    )
    for link, change in mj_robot.importer_changes.items():
        res.findings.append(
            FindingRecord("mujoco_importer_changed", link, describe_change(change))
        )
    return mj_robot


def urdf_values(src: RobotSource, link: str | None) -> str:
    """``; URDF <inertial> of 'link': mass .., com .., principal moments ..`` or ''."""
    if link is None:
        return ""
    from ..engines.mujoco_engine import urdf_inertials

    try:
        raw = urdf_inertials(src.urdf_path).get(link)
    except (OSError, ValueError):
        return ""
    if raw is None:
        return ""
    moments = np.linalg.eigvalsh((raw.inertia_com_link + raw.inertia_com_link.T) / 2)
    return (
        f"; URDF <inertial> of {link!r}: mass {raw.mass:.6g} kg, com {fmt(raw.com_link)} m, "
        f"principal moments {fmt(moments)} kg m²"
    )


def body_in_message(robot: Robot, msg: str) -> str | None:
    """The link MuJoCo's compiler error names (``Element name 'X', id N``), if ours."""
    import re

    m = re.search(r"Element name '([^']*)'", msg)
    return m.group(1) if m and m.group(1) in robot.link_names else None


def describe_change(change: dict[str, Any]) -> str:
    parts = []
    for key, d in change.items():
        u, c = np.asarray(d["urdf"]), np.asarray(d["compiled"])
        parts.append(
            f"{key}: URDF {np.array2string(u, precision=4)} -> MuJoCo "
            f"{np.array2string(c, precision=4)}"
        )
    return "; ".join(parts)
