"""What ``mtr-dyn robots`` prints: the standard robots, one line each, with what
mtr_dyn and every installed engine make of them (``nq/nv``, or why not)."""

from __future__ import annotations

from typing import Any

from mtr_dyn.engines.base import ENGINES, engine_record
from mtr_dyn.errors import MtrDynError


def engine_view(src: Any) -> dict[str, str]:
    """What mtr_dyn and each installed engine make of one robot: ``nq/nv`` or why not
    (Pinocchio and MuJoCo: their own model's sizes; Drake and iDynTree: the adapter's,
    which are Drake's own and, for iDynTree's always free-floating model, its joints
    plus the base when the robot has one)."""
    from mtr_dyn import engines
    from mtr_dyn.engines.messages import captured_engine_messages
    from mtr_dyn.validation import load_source_model
    from mtr_dyn.validation.engine_selection import installed_engines

    out: dict[str, str] = {}
    names = None
    try:
        robot = load_source_model(src)
        names = robot.joint_names
        out["mtr_dyn"] = f"{robot.nq}/{robot.nv}"
    except MtrDynError as exc:
        out["mtr_dyn"] = f"refused: {exc.args[0].split(': ', 1)[-1][:70]}"
    srdf = src.srdf_path if src.use_srdf_armature else None
    for engine in installed_engines():
        try:
            with captured_engine_messages():
                m = getattr(engines, f"load_{engine}")(
                    src.urdf_path,
                    floating_base=src.floating_base,
                    srdf_path=srdf,
                    joint_names=names,
                )
            if engine_record(engine).sizes_from_model:
                out[engine] = f"{m.model.nq}/{m.model.nv}"
            else:
                out[engine] = f"{m.nq}/{m.nv}"
        except (engines.EngineError, RuntimeError, ValueError, KeyError) as exc:
            msg = getattr(exc, "engine_message", str(exc)).splitlines()[0]
            out[engine] = f"refused: {msg[:70]}"
    return out


def sdf_view(sdf_path: Any) -> str:
    """What Drake (the one reader of SDF here) makes of an SDF file: ``nq/nv`` or why not."""
    from mtr_dyn.engines import EngineError
    from mtr_dyn.engines.drake.adapter import load_drake_sdf
    from mtr_dyn.engines.messages import captured_engine_messages

    try:
        with captured_engine_messages():
            m = load_drake_sdf(sdf_path)
    except (EngineError, RuntimeError, ValueError, KeyError, OSError) as exc:
        msg = " ".join(str(getattr(exc, "engine_message", exc)).split())
        return f"drake=refused: {msg.split('error: ')[-1][:90]}"
    return f"drake={m.nq}/{m.nv}"


def print_robots(names_only: bool = False, engines: bool = True) -> None:
    """Prints the standard robots, one line each (``names_only``: the names alone), with
    what each engine makes of them unless ``engines`` is False."""
    from mtr_dyn.io.registry import robot_data_version, standard_robots
    from mtr_dyn.io.textbook import textbook_arms
    from mtr_dyn.validation import standard_sources

    records = standard_robots()
    if names_only:
        for record in records:
            print(record.name)
        return
    from mtr_dyn.validation.engine_selection import installed_engines
    from mtr_dyn.validation.sources import as_loaded_sources, mjcf_sources

    with_urdf = sum(r.urdf_path is not None for r in records)
    sdf_readers = [r.name for r in ENGINES if "sdf" in r.formats]
    reads_sdf = any(e in sdf_readers for e in installed_engines())
    n_sdf = (len(records) - with_urdf) if reads_sdf else 0
    n_textbook = len(textbook_arms())
    n_loaded, n_mjcf = len(as_loaded_sources()), len(mjcf_sources())
    sdf = f", the {n_sdf} with only an SDF through Drake" if n_sdf else ""
    print(
        f"# example-robot-data {robot_data_version()}: {len(records)} robots, {with_urdf} with "
        f"a URDF; `mtr-dyn check` checks those {with_urdf}{sdf}, the {n_textbook} textbook "
        f"arms, {n_loaded} robots as their loaders return them and {n_mjcf} MJCF models "
        f"({with_urdf + n_sdf + n_textbook + n_loaded + n_mjcf} robots). Engine columns: "
        "nq/nv of the model each builds from the URDF, or why it refused"
    )
    sources = {s.name: s for s in standard_sources()}
    for r in records:
        flags = [
            "free-flyer" if r.free_flyer else "fixed-base",
            *(["armature"] if r.has_rotor_parameters else []),
            *(["mimic"] if r.has_mimic else []),
        ]
        dof = f"rev={r.n_revolute} cont={r.n_continuous} pris={r.n_prismatic}"
        line = f"{r.name:28s} {dof:24s} {','.join(flags):28s}"
        if r.urdf_path is None:
            how = "checked through Drake alone" if reads_sdf else "not checked (needs Drake)"
            seen = f"  {sdf_view(r.sdf_path)}" if reads_sdf and engines and r.sdf_path else ""
            print(f"{line} SDF only (no URDF): {how}{seen}")
            continue
        if engines:
            view = engine_view(sources[r.name])
            line += " " + "  ".join(f"{k}={v}" for k, v in view.items())
        print(line.rstrip())
