"""``mtr_dyn.check(...)``: the cross-check of ``mtr-dyn check`` as a Python call.

The engines are imported only when :func:`check` runs (``import mtr_dyn`` stays
numpy-only).
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mtr_dyn.errors import ModelError, StateError
from mtr_dyn.io.model_file import MJCF_SUFFIXES, model_format

if TYPE_CHECKING:
    from mtr_dyn.validation.implementations import Implementations
    from mtr_dyn.validation.results import Comparison, FindingRecord, RobotResult
    from mtr_dyn.validation.sources import RobotSource

#: Largest ``samples`` (as ``mtr-dyn check --samples``).
MAX_SAMPLES = 100_000
# CheckResult.status, least to most severe
_WORST = ("agree", "vacuous", "disagree", "invalid", "error")


@dataclass
class CheckResult:
    """What :func:`check` found, for one or several robots.

    Attributes:
        document: the results document (what ``mtr-dyn check --json`` writes).
        robots: one :class:`~mtr_dyn.validation.results.RobotResult` per robot.
    """

    document: dict[str, Any]
    robots: list[RobotResult] = field(default_factory=list)

    @property
    def status(self) -> str:
        """"agree" when every robot agrees, else the worst of error > invalid >
        disagree > vacuous among the robots."""
        return max((r.status for r in self.robots), key=_WORST.index, default="agree")

    @property
    def comparisons(self) -> list[Comparison]:
        """Every robot's comparisons (one per quantity and pair compared)."""
        return [c for r in self.robots for c in r.comparisons]

    @property
    def findings(self) -> list[FindingRecord]:
        """Every robot's findings, in words."""
        return [f for r in self.robots for f in r.findings]

    @property
    def exit_code(self) -> int:
        """What ``mtr-dyn check`` exits with by default: 1 when :func:`fails`, else 0."""
        return 1 if fails(self) else 0

    def to_json(self) -> dict[str, Any]:
        """The results document (a copy), as ``mtr-dyn check --json`` writes it."""
        return copy.deepcopy(self.document)

    def to_junit(self) -> str:
        """JUnit XML, one test case per robot x quantity x pair."""
        from mtr_dyn.formats.junit import to_junit

        return to_junit(self.document)

    def to_github(self, root: str | None = None) -> str:
        """GitHub workflow commands (``::error file=...,line=N::...``); file paths
        relative to ``root`` (default: the current folder)."""
        from mtr_dyn.formats.github import to_github

        return to_github(self.document, root)

    def to_markdown(self) -> str:
        """A Markdown summary table, one row per robot."""
        from mtr_dyn.formats.markdown import to_markdown

        return to_markdown(self.document)


def fails(result: CheckResult, fail_on: str | Iterable[str] | None = None) -> bool:
    """Whether ``result`` fails a run by ``fail_on``, as ``mtr-dyn check --fail-on``
    decides its exit status: ``"disagree,error,invalid,warning"``, ``"none"`` or those
    names (statuses: disagree, vacuous, error; severities of the model's findings:
    invalid for error, warning); None: the default, ``disagree,vacuous,error,invalid``
    (``mtr_dyn.validation.severities.DEFAULT_FAIL_ON``).

    Raises:
        ValueError: an unknown name in ``fail_on``.
    """
    from mtr_dyn.validation.severities import (
        DEFAULT_FAIL_ON,
        FAIL_ON_CHOICES,
        document_fails,
        parse_fail_on,
    )

    if fail_on is None:
        chosen = DEFAULT_FAIL_ON
    elif isinstance(fail_on, str):
        chosen = parse_fail_on(fail_on)
    else:
        chosen = frozenset(fail_on)
        bad = sorted(chosen - set(FAIL_ON_CHOICES))
        if bad:
            raise ValueError(f"{bad[0]!r}: choose from {', '.join(FAIL_ON_CHOICES)}")
    return document_fails({"robots": [r.to_json() for r in result.robots]}, chosen)


def _engines(engines: str | Sequence[str] | None) -> tuple[str, ...] | None:
    """``"pinocchio,mujoco"`` or a sequence of names -> known names, no repeats."""
    from mtr_dyn.validation.results import REFERENCE_ENGINES

    if engines is None:
        return None
    names = [n.strip() for n in engines.split(",")] if isinstance(engines, str) else list(engines)
    bad = [n for n in names if n not in REFERENCE_ENGINES]
    if bad or not names:
        raise ModelError(
            f"{bad[0]!r} is not an engine; choose from {', '.join(REFERENCE_ENGINES)}"
            if bad
            else "no engine given",
            element="engines",
            value=engines,
        )
    return tuple(dict.fromkeys(names))


def _source(
    item: str | Path | RobotSource,
    floating_base: bool,
    srdf: str | Path | None,
) -> RobotSource:
    """One robot source: a RobotSource, a URDF or MJCF file, a standard MJCF model
    (``gymnasium/ant``) or a robot of example-robot-data (``panda``).

    A file is read now: one that is not there raises (bad usage, as an unknown robot
    name); one that is refused is returned all the same, and the check makes it an
    error row with the reader's reason, as ``mtr-dyn check`` does."""
    try:
        return _read_source(item, floating_base, srdf)
    except (ModelError, OSError):
        path = Path(str(item))
        if not _is_file(path) or not path.exists():
            raise
        from mtr_dyn.validation.sources import unreadable_file_source

        return unreadable_file_source(path, floating_base=floating_base, srdf=srdf)


def _read_source(
    item: str | Path | RobotSource, floating_base: bool, srdf: str | Path | None
) -> RobotSource:
    """:func:`_source`, raising for a file that cannot be read."""
    from mtr_dyn.validation.sources import RobotSource, mjcf_sources, standard_sources

    if isinstance(item, RobotSource):
        return item
    text = str(item)
    path = Path(text)
    is_file = _is_file(path)
    if not is_file and "/" in text:
        by_name = {s.name: s for s in mjcf_sources()}
        if text in by_name:
            return by_name[text]
    if is_file or isinstance(item, Path):
        from dataclasses import replace

        from mtr_dyn.validation.sources import MJCF, URDF, file_source

        # A file that is there: told by its content (as mtr-dyn check FILE); one that is
        # not: by its suffix, so that the reader names what is missing.
        told = None if path.is_file() else MJCF if model_format(path) == "mjcf" else URDF
        src = file_source(path, told)  # named by the model, as the check's row is
        if src.source == MJCF:
            from mtr_dyn.io.mjcf.reader import load_mjcf

            load_mjcf(path)  # a broken file raises here, naming itself
        elif src.source == URDF:
            from mtr_dyn.io.urdf import load_urdf

            robot = load_urdf(path, floating_base)
            if srdf is not None:
                from mtr_dyn.io.srdf import srdf_armature

                srdf_armature(srdf, robot.joint_names)
            src = replace(
                src,
                floating_base=floating_base,
                srdf_path=str(Path(srdf).resolve()) if srdf is not None else None,
                use_srdf_armature=srdf is not None,
            )
        return src
    return standard_sources([text])[0]  # an unknown name raises, listing the valid ones


def _is_file(path: Path) -> bool:
    """Whether an item names a model file (by its suffix, or an existing path), not a
    standard robot."""
    return path.suffix.lower() in (*MJCF_SUFFIXES, ".urdf") or path.exists()


def robot_result(row: dict[str, Any]) -> RobotResult:
    """A RobotResult back from its JSON dict (``RobotResult.to_json`` inverted)."""
    from mtr_dyn.validation.results import Comparison, FindingRecord, RobotResult

    return RobotResult(
        **{
            **row,
            "comparisons": [Comparison(**c) for c in row["comparisons"]],
            "findings": [FindingRecord(**f) for f in row["findings"]],
        }
    )


def check(
    robot_or_path: str | Path | RobotSource | Sequence[str | Path | RobotSource],
    *,
    engines: str | Sequence[str] | None = None,
    samples: int = 10,
    seed: int = 0,
    floating_base: bool = False,
    srdf: str | Path | None = None,
    fix_inertias: bool = True,
    jobs: int = 1,
    implementations: Implementations | None = None,
    time_limit: float | None = None,
) -> CheckResult:
    """Cross-check mtr_dyn against the reference engines on one or several robots.

    Args:
        robot_or_path: a robot of example-robot-data (``"panda"``), a model file (URDF,
            MJCF or SDF, told by its root element), a standard MJCF model
            (``"gymnasium/ant"``), or a list of them. A file's row is named by its
            model (``<robot name>``, ``<mujoco model>``), by folder and stem where two
            rows would share a name, as ``mtr-dyn check`` names it.
        engines: reference engines (names or ``"pinocchio,mujoco"``; None: all installed).
        samples: random states per robot (1..100,000); seed: the seed (>= 0).
        floating_base, srdf: for URDF files, as ``--floating-base`` / ``--srdf``.
        fix_inertias: as ``--fix-inertias`` (MuJoCo's refused inertias written back).
        jobs: worker processes (1: one, forked from this process).
        implementations: what is compared (our loading and evaluation, the engines'
            loaders; see :mod:`mtr_dyn.validation.implementations`); None: the real ones.
        time_limit: seconds one robot's check may take before its worker is taken as
            hung and the robot is checked without the engine it was in (None: 900).

    Returns:
        a :class:`CheckResult`; ``to_json()`` is the document of ``mtr-dyn check --json``.

    Every robot is checked in a worker process (see :func:`mtr_dyn.validation.run_checks`):
    an engine that aborts, segfaults, raises SystemExit or hangs on a robot leaves
    that robot's row "compared without" it, and the others are checked. A model file
    that is refused is an error row, as in ``mtr-dyn check``.

    Raises:
        ModelError: a model file that does not exist, an unknown robot or engine name
            (a file that is there but refused is an error row, with the reason).
        StateError: samples or seed out of range.
    """
    from mtr_dyn.validation import results_document, run_checks
    from mtr_dyn.validation.implementations import DEFAULT

    for arg, value, lo, hi in (("samples", samples, 1, MAX_SAMPLES), ("seed", seed, 0, 2**63 - 1)):
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise StateError(f"{arg}={value!r}: expected an integer in [{lo}, {hi:,}]")
    if time_limit is not None and (
        isinstance(time_limit, bool) or not isinstance(time_limit, int | float)
        or not 0 < time_limit < float("inf")
    ):
        raise StateError(f"time_limit={time_limit!r}: expected a number of seconds > 0")
    chosen = _engines(engines)
    many = not isinstance(robot_or_path, str | Path) and isinstance(robot_or_path, Sequence)
    items = list(robot_or_path) if many else [robot_or_path]  # type: ignore[list-item]
    if not items:
        raise ModelError("no robot given", element="robot_or_path", value=robot_or_path)
    from mtr_dyn.validation.sources import unique_row_names

    sources = unique_row_names([_source(i, floating_base, srdf) for i in items])
    if srdf is not None and not any(s.source == "urdf" for s in sources):
        raise ModelError("srdf applies to a URDF file; none was given", element="srdf", value=srdf)
    limit = {} if time_limit is None else {"time_limit": float(time_limit)}
    rows = run_checks(
        sources, samples, seed, jobs=jobs, fix_inertias=fix_inertias, engines=chosen,
        implementations=DEFAULT if implementations is None else implementations, **limit,
    )
    command = f"mtr_dyn.check({robot_or_path!r}, samples={samples}, seed={seed})"
    doc = results_document(rows, seed, samples, command, chosen)
    return CheckResult(doc, [robot_result(r) for r in rows])
