"""Where a robot model comes from: a URDF (+ SRDF), the standard sets, the textbook.

:func:`load_source_model` builds our model of a source; the check receives it in
:class:`~mtr_dyn.validation.implementations.Implementations` (a fault hands in another).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from mtr_dyn.io.urdf import load_urdf
from mtr_dyn.model.robot import Robot


@dataclass(frozen=True)
class RobotSource:
    """Where a robot comes from: one URDF (+ optional SRDF for armature)."""

    name: str
    urdf_path: str
    floating_base: bool = False
    srdf_path: str | None = None
    use_srdf_armature: bool = True
    source: str = "urdf"
    notes: tuple[str, ...] = ()
    #: The example-robot-data name (key of ``ROBOTS``) of an "as loaded" source.
    robot: str | None = None
    #: Package name -> folder, for the ``package://`` URIs of the model's meshes
    #: (``--package-path NAME=DIR``); left out of the hash (a dict is not hashable).
    package_paths: Mapping[str, Path] = field(default_factory=dict, hash=False)
    #: Whether ``name`` is the model file's own (its ``<robot name>``, ``<mujoco
    #: model>`` or stem), which :func:`unique_row_names` may lengthen when two rows of a
    #: run share it; False for the names the project gives (standard robots, standard
    #: MJCF models) and for a name the user gave (``--name``).
    named_by_file: bool = False


#: Source kind of a URDF file (also the standard robots and the textbook arms).
URDF = "urdf"
#: Source kind of an SDF file (cassie): ``urdf_path`` holds its path; only Drake reads
#: it (our reader reads URDF and MJCF).
SDF = "sdf"
#: Source kind of the Pinocchio model ``example_robot_data.load(name)`` returns.
AS_LOADED = "as loaded"
#: Source kind of an MJCF file: ours from :func:`mtr_dyn.io.mjcf.reader.load_mjcf`, MuJoCo
#: natively, Pinocchio through ``buildModelFromMJCF``.
MJCF = "mjcf"


# ------------------------------------------------------------------ the check --
def load_source_model(
    src: RobotSource, *, quat_to_matrix: Callable[[np.ndarray], np.ndarray] | None = None
) -> Robot:
    """Our model of a source (armature from the SRDF when the source says so; for an
    "as loaded" source, rebuilt the way its loader builds it). ``quat_to_matrix``: for
    an MJCF source, how its reader turns a ``quat`` into a rotation (None: MuJoCo's
    (w, x, y, z); fault injection hands in a mistaken one)."""
    if src.source == AS_LOADED and src.robot is not None:
        from mtr_dyn.io.registry import as_loaded_model

        return as_loaded_model(src.robot).replace(name=src.name)
    if src.source == SDF:
        from mtr_dyn.errors import ModelError

        raise ModelError(f"{src.urdf_path}: mtr_dyn reads URDF and MJCF, not SDF")
    # The MJCF reader weighs mesh geoms: package:// mesh files resolve through
    # src.package_paths (--package-path), then ROS_PACKAGE_PATH (mtr_dyn.io.package_paths).
    if src.source == MJCF:
        from mtr_dyn.io.mjcf.reader import load_mjcf

        robot = load_mjcf(src.urdf_path, quat_to_matrix=quat_to_matrix,
                          package_paths=src.package_paths or None)
        return robot.replace(name=src.name)
    armature = None
    if src.srdf_path and src.use_srdf_armature:
        from mtr_dyn.io.srdf import srdf_armature

        probe = load_urdf(src.urdf_path, src.floating_base)
        armature = {k: v for k, v in srdf_armature(src.srdf_path, probe.joint_names).items() if v}
    robot = load_urdf(src.urdf_path, src.floating_base, armature=armature)
    return robot.replace(name=src.name)


def standard_sources(names: Sequence[str] | None = None) -> list[RobotSource]:
    """Sources for robots of example-robot-data (all that have a URDF by default); a
    robot that ships only an SDF (cassie) gets an :data:`SDF` source."""
    from mtr_dyn.io.registry import robot_record, standard_robots

    records = [robot_record(n) for n in names] if names else list(standard_robots())
    out = []
    for r in records:
        if r.urdf_path is None:
            out.append(
                RobotSource(
                    r.name,
                    str(r.sdf_path),
                    r.free_flyer,
                    None,
                    False,
                    SDF,
                    ("SDF only: no URDF to read", *r.notes),
                    robot=r.name,
                )
            )
            continue
        out.append(
            RobotSource(
                r.name,
                str(r.urdf_path),
                r.free_flyer,
                str(r.srdf_path) if r.srdf_path else None,
                r.has_rotor_parameters,
                "example-robot-data",
                tuple(r.notes),
            )
        )
    return out


def textbook_sources(directory: str | Path) -> list[RobotSource]:
    """The textbook DH arms written out as URDF files in ``directory``."""
    from mtr_dyn.atomic import write_text_atomic
    from mtr_dyn.io.dh import to_urdf
    from mtr_dyn.io.textbook import textbook_arms

    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for name, robot in textbook_arms().items():
        path = d / f"{name}.urdf"
        write_text_atomic(path, to_urdf(robot))
        out.append(RobotSource(f"textbook/{name}", str(path), False, None, False, "textbook DH"))
    return out


def as_loaded_sources(names: Sequence[str] | None = None) -> list[RobotSource]:
    """One "as loaded" source per robot whose loader changes the model (a free flyer,
    armature, a root rotation, a reduction: :func:`mtr_dyn.io.registry.changes_model`);
    with ``names``, exactly those robots."""
    from mtr_dyn.io.registry import changes_model, loader_steps, robot_record, standard_robots

    records = [robot_record(n) for n in names] if names else list(standard_robots())
    out = []
    for r in records:
        if r.urdf_path is None or not (names or changes_model(r)):
            continue
        out.append(
            RobotSource(
                f"{r.name} (as loaded)",
                str(r.urdf_path),
                r.free_flyer,
                str(r.srdf_path) if r.srdf_path else None,
                r.has_rotor_parameters,
                AS_LOADED,
                tuple(f"the loader {step}" for step in loader_steps(r)),
                robot=r.name,
            )
        )
    return out


def mjcf_source(path: str | Path, name: str | None = None) -> RobotSource:
    """A source for one MJCF file (``urdf_path`` holds its path), named ``name`` or, by
    default, by the model itself (``<mujoco model>``, else the file's stem)."""
    return file_source(path, MJCF, name=name)


def file_source(
    path: str | Path,
    kind: str | None = None,
    *,
    name: str | None = None,
    floating_base: bool = False,
    srdf: str | Path | None = None,
    package_paths: Mapping[str, str | Path] | None = None,
) -> RobotSource:
    """The source of one model file, named by the model.

    Args:
        path: a URDF, MJCF or SDF file.
        kind: :data:`URDF`, :data:`MJCF` or :data:`SDF`, as the user said (``--urdf``,
            ``--mjcf``); None: told by the content (the root element, see
            :func:`mtr_dyn.io.model_file.model_root`).
        name: the row name; None: the model's own name (URDF ``<robot name>``, MJCF
            ``<mujoco model>``), else the file's stem (SDF: always the stem).
        floating_base, srdf: URDF only (a free-flyer root; armature from the SRDF).
        package_paths: package name -> folder for ``package://`` URIs.

    Raises:
        ModelError: ``kind`` None and the format cannot be told (naming the file and its
            root), or a URDF-only option with another format.
    """
    from mtr_dyn.errors import ModelError
    from mtr_dyn.io.model_file import model_root

    p = Path(path)
    own: str | None = None
    if kind is None:
        root = model_root(p)
        kind, own = root.format, root.name
    else:
        try:
            root = model_root(p)
            own = root.name if root.format == kind else None
        except ModelError:  # the reader, told the format, names what is wrong
            own = None
    if kind != URDF and (floating_base or srdf):
        option = "floating_base" if floating_base else "srdf"
        raise ModelError(f"{option} applies to URDF files; this is {kind.upper()}", file=str(p))
    return _file_row(p, kind, name or own or p.stem, floating_base, srdf, package_paths,
                     named_by_file=name is None)


def _file_row(
    p: Path,
    kind: str,
    row_name: str,
    floating_base: bool,
    srdf: str | Path | None,
    package_paths: Mapping[str, str | Path] | None,
    *,
    named_by_file: bool,
) -> RobotSource:
    """The RobotSource of model file ``p``, its paths resolved."""
    return RobotSource(
        row_name,
        str(p.resolve()),
        floating_base,
        str(Path(srdf).resolve()) if srdf else None,
        bool(srdf),
        kind,
        package_paths={k: Path(v) for k, v in (package_paths or {}).items()},
        named_by_file=named_by_file,
    )


def unreadable_file_source(
    path: str | Path,
    kind: str | None = None,
    *,
    name: str | None = None,
    floating_base: bool = False,
    srdf: str | Path | None = None,
    package_paths: Mapping[str, str | Path] | None = None,
) -> RobotSource:
    """The source of a model file the readers refuse (or that is gone), for the check to
    make its error row with the reader's reason, when it is one model among several.

    ``kind`` as the user said, else told by the suffix
    (:func:`~mtr_dyn.io.model_file.model_format`); named ``name``, else the model's own
    name where its root can still be read, else the file's stem.
    """
    from mtr_dyn.errors import ModelError
    from mtr_dyn.io.model_file import model_format

    p = Path(path)
    kind = kind or model_format(p)
    urdf = kind == URDF
    try:
        return file_source(p, kind, name=name, floating_base=floating_base and urdf,
                           srdf=srdf if urdf else None, package_paths=package_paths)
    except (ModelError, OSError):
        return _file_row(p, kind, name or p.stem, floating_base and urdf,
                         srdf if urdf else None, package_paths, named_by_file=name is None)


def unique_row_names(sources: Sequence[RobotSource]) -> list[RobotSource]:
    """``sources`` with one name per row: a source named by its file
    (``named_by_file``) whose name another row of the run shares is renamed to its
    parent folder and stem (``arm_a/model``), with further parents while still shared,
    and says so in a note (a loader note finding in the row). The project's names and
    names the user gave are kept. Equal sources (one file given twice) become one row.

    The name seeds the row's states (:func:`~mtr_dyn.validation.sampling.robot_seed`)
    and names its reference file, its report anchor and its test ids: only rows that
    would clash are renamed, so a name never depends on the files of another run
    unless it is shared in this one.
    """
    out = list(dict.fromkeys(sources))
    counts = Counter(s.name for s in out)
    clashing = [i for i, s in enumerate(out) if s.named_by_file and counts[s.name] > 1]
    fixed = {s.name for i, s in enumerate(out) if i not in clashing}
    depth = {i: 1 for i in clashing}
    while True:
        names = {i: _path_name(out[i].urdf_path, depth[i]) for i in clashing}
        shared = Counter(names.values())
        again = [
            i for i in clashing
            if (shared[names[i]] > 1 or names[i] in fixed) and depth[i] < _depth(out[i])
        ]
        if not again:
            break
        for i in again:
            depth[i] += 1
    for i in clashing:
        old, new = out[i].name, names[i]
        k = 2
        while new in fixed:  # the whole path is taken (the same file, other options)
            new, k = f"{names[i]} ({k})", k + 1
        fixed.add(new)
        note = (
            f"named {new!r} after its folder and file: {counts[old]} rows of this run "
            f"would be named {old!r}"
        )
        out[i] = replace(out[i], name=new, notes=(*out[i].notes, note))
    return out


def _path_name(path: str, depth: int) -> str:
    """The stem of ``path`` after its last ``depth`` parent folders (``a/b/stem``)."""
    p = Path(path)
    folders = [f for f in p.parent.parts if f != p.anchor][-depth:]
    return "/".join((*folders, p.stem))


def _depth(src: RobotSource) -> int:
    p = Path(src.urdf_path)
    return len([f for f in p.parent.parts if f != p.anchor])


#: MJCF models shipped with mtr_dyn (``mtr_dyn/data/mjcf``): ball joints, which no
#: model of gymnasium or dm_control has.
SHIPPED_MJCF = Path(__file__).resolve().parent.parent / "data" / "mjcf"


def mjcf_sources() -> list[RobotSource]:
    """The MJCF models shipped with mtr_dyn, then those of the installed gymnasium and
    dm_control (extra ``mjcf``)."""
    from mtr_dyn.io.mjcf.standard_models import standard_mjcf_models

    shipped = [
        RobotSource(f"mtr_dyn/{p.stem}", str(p), source=MJCF)
        for p in sorted(SHIPPED_MJCF.glob("*.xml"))
    ]
    return shipped + [
        RobotSource(m.name, str(m.path), source=MJCF, notes=tuple(m.notes))
        for m in standard_mjcf_models()
    ]


def sources_by_name(names: Sequence[str]) -> list[RobotSource]:
    """Sources of any kind by their row name: a standard robot (``panda``), an as-loaded
    row (``talos_legs (as loaded)``) or an MJCF model (``gymnasium/ant``)."""
    suffix = " (as loaded)"
    mjcf = {s.name: s for s in mjcf_sources()} if any("/" in n for n in names) else {}
    out = []
    for name in names:
        if name in mjcf:
            out.append(mjcf[name])
        elif name.endswith(suffix):
            out += as_loaded_sources([name[: -len(suffix)]])
        else:
            out += standard_sources([name])
    return out


def default_sources(
    work_dir: str | Path, engines: Sequence[str] | None = None
) -> list[RobotSource]:
    """The default set of ``mtr-dyn check`` and ``report``: every standard robot with a
    URDF, the SDF-only robots (cassie) when ``engines`` holds Drake (None: all
    installed), the textbook arms (written to ``work_dir/textbook``), the "as loaded"
    rows (each runs its loader, 0.1-5 s; the pool starts them first), and the MJCF
    models of gymnasium and dm_control when they are installed."""
    from mtr_dyn.engines.base import engine_names
    from mtr_dyn.validation.engine_selection import select_engines

    sdf_readers = engine_names(lambda rec: SDF in rec.formats)
    reads_sdf = any(e in sdf_readers for e in select_engines(engines))
    out = [s for s in standard_sources() if s.source != SDF or reads_sdf]
    out += textbook_sources(Path(work_dir) / "textbook")
    out += as_loaded_sources()
    out += mjcf_sources()
    return out
