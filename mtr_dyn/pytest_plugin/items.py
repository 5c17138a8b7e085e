"""The test items of the pytest plugin (:mod:`mtr_dyn.pytest_plugin`), imported only
when an ``--mtr-dyn-*`` option asks for them.

Failures are grouped by cause (:mod:`mtr_dyn.validation.causes`): of the failed
comparisons a cause explains, the first (in item order) fails with the cause (its
element and line, the bodies, every failed quantity and pair it explains), the others
are ``xfail`` naming the cause and that item; a failed comparison no cause explains
fails on its own.

Node ids: ``<file>::<quantity>::<pair>`` for a comparison (``<file>`` the model file's
stem, ``-2``... where stems repeat; the row itself is named by the model, as
``mtr-dyn check`` names it), ``<file>::load`` for a model file that cannot be read,
``<file>::model`` for a model the reader finds invalid (a finding of severity error,
such as an inertia breaking the triangle inequality: it fails, naming each, as the
row is "invalid" in ``mtr-dyn check``), ``refs::<file>`` for a reference file (its stem). The
robots are checked once, together, in worker processes (:class:`RobotChecks`), when
the first of their items runs (so ``-k`` that deselects all of a robot's items skips
its check); each result is kept for all of its robot's items.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pytest

from mtr_dyn.errors import MtrDynError
from mtr_dyn.validation.causes import cause_block, group_failures
from mtr_dyn.validation.results import PAIRS, QUANTITIES, RobotResult, pairs_of
from mtr_dyn.validation.sources import RobotSource

#: Findings that name a body but are not the model differences the vote explains;
#: listed by kind and body only, so that a failure message stays a few lines.
_LISTED_KINDS_SKIP = frozenset({"quantity_disagrees", "body_model_differs", "loader_note"})


class CheckFailure(Exception):
    """A comparison that failed: its message is the finding in words (no traceback)."""


# ------------------------------------------------------------------ the check --
def _check_sources(
    sources: Sequence[RobotSource], samples: int, seed: int, engines: Sequence[str] | None
) -> list[RobotResult]:
    """The results of ``sources``, one per robot, from one run of the worker pool
    (:func:`mtr_dyn.validation.run_checks`, as ``mtr_dyn.check`` and the CLI): an
    engine that ends its process leaves its robot compared without it."""
    from mtr_dyn.check_api import robot_result
    from mtr_dyn.validation import run_checks

    rows = run_checks(sources, samples, seed, engines=engines)
    return [robot_result(r) for r in rows]


#: Where the session keeps its robots' checks (:class:`RobotChecks`).
ROBOT_CHECKS = pytest.StashKey["RobotChecks"]()


class RobotChecks:
    """The checks of a session's robots: one run for every robot that still has an
    item when the first of them is asked for (``-k`` may have deselected some), each
    result kept for all of the robot's items; a robot is never checked twice."""

    def __init__(self) -> None:
        self.robots: list[RobotCollector] = []
        self.results: dict[str, RobotResult] = {}
        #: How many runs of the pool the session made (one, unless ``-k`` left a
        #: robot out and a later item asked for it).
        self.runs = 0

    def result(self, robot: RobotCollector) -> RobotResult:
        if robot.nodeid not in self.results:
            parents = {id(item.parent) for item in robot.session.items}
            wanted = [r for r in self.robots
                      if r.nodeid not in self.results and id(r) in parents]
            if robot not in wanted:
                wanted.append(robot)
            opts = robot.options
            found = _check_sources([r.src for r in wanted], opts["samples"], 0, opts["engines"])
            self.runs += 1
            self.results.update(zip((r.nodeid for r in wanted), found, strict=True))
        return self.results[robot.nodeid]


def urdf_source(path: str | Path, floating_base: bool = False, name: str | None = None) -> Any:
    """The source of a URDF file, read now so that a broken one is reported as such;
    named ``name`` or, as ``mtr-dyn check`` names its row, by the model."""
    from mtr_dyn.io.urdf import load_urdf
    from mtr_dyn.validation.sources import URDF, file_source

    load_urdf(str(path), floating_base)
    return file_source(path, URDF, name=name, floating_base=floating_base)


def mjcf_source(path: str | Path, name: str | None = None) -> Any:
    """The source of an MJCF file (read now), or of a standard model (``gymnasium/ant``)."""
    from mtr_dyn.io.mjcf.reader import load_mjcf
    from mtr_dyn.validation import sources

    if not Path(path).exists():
        by_name = {s.name: s for s in sources.mjcf_sources()}
        if str(path) in by_name:
            return by_name[str(path)]
    load_mjcf(str(path))
    return sources.mjcf_source(path, name)


def run_check(
    urdf: str | Path | Sequence[str | Path] | None = None,
    mjcf: str | Path | Sequence[str | Path] | None = None,
    samples: int = 10,
    engines: Sequence[str] | None = None,
    seed: int = 0,
    floating_base: bool = False,
) -> Any:
    """What the fixture ``mtr_dyn_check`` returns: :func:`mtr_dyn.check` of every file,
    a :class:`~mtr_dyn.check_api.CheckResult` (``.robots``: one result per robot, URDF
    files first; ``.status``, ``.to_json()``, ``.to_junit()``). A file that cannot be
    read raises its ModelError."""
    def many(x: Any) -> list[Any]:
        return [] if x is None else [x] if isinstance(x, (str, Path)) else list(x)

    srcs = [urdf_source(p, floating_base) for p in many(urdf)]
    srcs += [mjcf_source(p) for p in many(mjcf)]
    if not srcs:
        raise MtrDynError("mtr_dyn_check: give urdf= or mjcf= (a path or a list of paths)")
    from mtr_dyn import check

    return check(srcs, engines=engines, samples=samples, seed=seed)


# ------------------------------------------------------------------ messages --
def failure_text(res: RobotResult, quantity: str, pair: str) -> str:
    """The finding of a failed ``quantity``/``pair`` in words: the diagnosis, the vote,
    the model differences of the body the vote names, and other findings on bodies."""
    lines = [f"{res.name}: {quantity} {pair} disagrees"]
    head = f"{quantity} {pair}:"
    for f in res.findings:
        if f.kind == "quantity_disagrees" and f.detail.startswith(head):
            lines[0] = f"{res.name}: {f.detail}"
    vote = next((v for v in res.votes if v["quantity"] == quantity), None)
    if vote is not None:
        lines.append(f"vote: {vote['text']}")
        body = vote.get("body")
        lines += [
            f"  {f.detail}"
            for f in res.findings
            if f.kind == "body_model_differs" and f.body == body
        ]
    other = [
        f"{f.kind} ({f.body})"
        for f in res.findings
        if f.body and f.kind not in _LISTED_KINDS_SKIP
    ]
    if other:
        lines.append("findings on bodies: " + ", ".join(dict.fromkeys(other)))
    if res.urdf_path:
        lines.append(f"model file: {res.urdf_path}")
    return "\n".join(lines)


def cause_homes(res: RobotResult) -> tuple[dict[tuple[str, str], list[dict]], dict]:
    """Where each cause is reported: (failed comparison -> the causes it fails with,
    failed comparison -> the cause that explains it and where that one is reported).

    A cause's home is the first comparison it explains, in item order, that is not
    already another cause's home (two causes on one body share their first pairs)."""
    failed = sorted(
        ((c.quantity, c.pair) for c in res.comparisons if not c.passed),
        key=lambda f: (QUANTITIES.index(f[0]), PAIRS.index(f[1]) if f[1] in PAIRS else 99),
    )
    groups, _ = group_failures(res.causes, failed)
    homes: dict[tuple[str, str], list[dict]] = {}
    explained: dict[tuple[str, str], tuple[dict, tuple[str, str]]] = {}
    for cause, fs in groups:
        home = next((f for f in fs if f not in homes), fs[0])
        homes.setdefault(home, []).append(dict(cause, explained=fs))
        for f in fs:
            explained.setdefault(f, (dict(cause), home))
    return homes, explained


# ------------------------------------------------------------------ the nodes --
class RobotCollector(pytest.Collector):
    """One robot: its comparison items; runs the check once, when first asked."""

    def __init__(self, *, src: Any, options: dict[str, Any], **kw: Any) -> None:
        super().__init__(**kw)
        self.src = src
        self.options = options
        self.config.stash.setdefault(ROBOT_CHECKS, RobotChecks()).robots.append(self)

    def result(self) -> RobotResult:
        """This robot's check (run once, with the session's other robots)."""
        return self.config.stash[ROBOT_CHECKS].result(self)

    def collect(self) -> list[pytest.Item]:
        from mtr_dyn.validation.engine_selection import select_engines

        pairs = pairs_of(("mtr_dyn", *select_engines(self.options["engines"])))
        model: list[pytest.Item] = []
        if invalid_at_read(self.src):
            model.append(ModelItem.from_parent(self, name="model"))
        return model + [
            ComparisonItem.from_parent(self, name=f"{q}::{p}", quantity=q, pair=p)
            for q in QUANTITIES
            for p in pairs
        ]

    def reportinfo(self) -> tuple[Any, int | None, str]:
        return Path(self.src.urdf_path), None, self.name


def invalid_at_read(src: Any) -> bool:
    """Whether our reader finds a finding of severity error in a source's model (read
    again: cheap next to the check), so that its ``model`` item is collected."""
    from mtr_dyn.validation.implementations import DEFAULT
    from mtr_dyn.validation.severities import severity_of

    try:
        robot = DEFAULT.load_source_model(src)
    except (MtrDynError, OSError):
        return False  # the check makes it an error row, with the reason
    return any(severity_of(f.kind) == "error" for f in robot.findings)


class _CheckItem(pytest.Item):
    """An item whose CheckFailure is shown as its text (no traceback)."""

    def repr_failure(self, excinfo: Any, style: Any = None) -> Any:
        if isinstance(excinfo.value, CheckFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo, style)


class _RobotItem(_CheckItem):
    """An item of one robot's collector, at the robot's model file."""

    def reportinfo(self) -> tuple[Any, int | None, str]:
        assert isinstance(self.parent, RobotCollector)
        return Path(self.parent.src.urdf_path), None, self.nodeid


class ModelItem(_RobotItem):
    """A model with findings of severity error: fails, one line per finding (kind,
    body, file and line, detail), whatever the engines said."""

    def runtest(self) -> None:
        from mtr_dyn.formats import model_finding_text
        from mtr_dyn.validation.severities import findings_of, invalid_text

        assert isinstance(self.parent, RobotCollector)
        res = self.parent.result()
        errors = findings_of(res.findings, "error")
        if errors:
            lines = [f"{res.name}: {invalid_text(errors)}"]
            lines += [f"  {model_finding_text(asdict(f))}" for f in errors]
            raise CheckFailure("\n".join(lines))


class ComparisonItem(_RobotItem):
    """One quantity compared for one pair on one robot."""

    def __init__(self, *, quantity: str, pair: str, **kw: Any) -> None:
        super().__init__(**kw)
        self.quantity = quantity
        self.pair = pair

    def runtest(self) -> None:
        assert isinstance(self.parent, RobotCollector)
        res = self.parent.result()
        for c in res.comparisons:
            if (c.quantity, c.pair) == (self.quantity, self.pair):
                if c.passed:
                    return
                key = (self.quantity, self.pair)
                homes, explained = cause_homes(res)
                text = failure_text(res, self.quantity, self.pair)
                if key in homes:
                    blocks = ["cause: " + cause_block(h, h["explained"]) for h in homes[key]]
                    raise CheckFailure(text + "\n" + "\n".join(blocks))
                if key in explained:
                    cause, (q, p) = explained[key]
                    pytest.xfail(f"explained by cause {cause['id']}, reported at "
                                 f"{self.parent.name}::{q}::{p}")
                raise CheckFailure(text)
        for n in res.not_compared:
            if (n["quantity"], n["pair"]) == (self.quantity, self.pair):
                pytest.skip(f"not compared: {n['reason']}")
        if res.error:
            raise CheckFailure(f"{res.name}: could not be checked: {res.error}")
        pytest.skip(f"not compared ({res.name} status {res.status})")


class LoadItem(_CheckItem):
    """A model file that could not be read: fails with the reader's error."""

    def __init__(self, *, error: str, model: str, **kw: Any) -> None:
        super().__init__(**kw)
        self.error = error
        self.model = model

    def runtest(self) -> None:
        raise CheckFailure(self.error)

    def reportinfo(self) -> tuple[Any, int | None, str]:
        return Path(self.model), None, self.nodeid


def _verify(directory: str, stem: str) -> tuple[int, str]:
    """(exit code, report lines) of verifying one reference file, ``directory/<stem>.json``,
    through :func:`mtr_dyn.references.verify`, which reads every format ``references
    update`` writes (a standard robot's file prints its own lines while verified: they
    are kept, before the report's)."""
    from mtr_dyn import references

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        report = references.verify(directory, robots=[stem])
    printed = out.getvalue().rstrip()
    text = report.text()
    return int(report.exit_code), f"{printed}\n{text}" if printed else text


class ReferenceItem(_CheckItem):
    """One reference file: fails with the drift report when anything moved."""

    def __init__(self, *, directory: str, robot: str, **kw: Any) -> None:
        super().__init__(**kw)
        self.directory = directory
        self.robot = robot

    def runtest(self) -> None:
        try:
            code, text = _verify(self.directory, self.robot)
        except MtrDynError as exc:
            raise CheckFailure(f"refs {self.robot}: {exc}") from None
        if code != 0:
            head = f"refs {self.robot}: {Path(self.directory) / (self.robot + '.json')}"
            raise CheckFailure(f"{head}: exit code {code}\n{text.rstrip()}")

    def reportinfo(self) -> tuple[Any, int | None, str]:
        return Path(self.directory) / f"{self.robot}.json", None, self.nodeid


class RefsCollector(pytest.Collector):
    """The reference files of one folder (``refs``)."""

    def __init__(self, *, directory: str, **kw: Any) -> None:
        super().__init__(**kw)
        self.directory = directory

    def collect(self) -> list[pytest.Item]:
        from mtr_dyn.validation.references.dirs import reference_files

        try:
            files = reference_files(self.directory)
        except MtrDynError as exc:
            return [LoadItem.from_parent(self, name="load", error=str(exc), model=self.directory)]
        return [
            ReferenceItem.from_parent(self, name=p.stem, directory=self.directory, robot=p.stem)
            for p in files
        ]


# ------------------------------------------------------------------ collection --
def _unique_name(name: str, taken: set[str]) -> str:
    """``name``, or ``name-2``, ``name-3`` ... when two files share a stem."""
    out, k = name, 2
    while out in taken or out == "refs":
        out, k = f"{name}-{k}", k + 1
    taken.add(out)
    return out


def collect_items(session: pytest.Session, config: pytest.Config) -> list[pytest.Item]:
    """The items the ``--mtr-dyn-*`` options ask for, in option order."""
    floating = bool(config.getoption("mtr_dyn_floating_base"))
    text = config.getoption("mtr_dyn_engines")
    options = {
        "samples": int(config.getoption("mtr_dyn_samples")),
        "engines": None if text is None else tuple(n.strip() for n in text.split(",")),
    }
    wanted = [(p, "urdf") for p in dict.fromkeys(config.getoption("mtr_dyn_urdf"))]
    wanted += [(p, "mjcf") for p in dict.fromkeys(config.getoption("mtr_dyn_mjcf"))]
    taken: set[str] = set()
    items: list[pytest.Item] = []
    # Node ids by file stem (unique, as pytest can select them); the rows by the model,
    # unique across the session as mtr-dyn check makes them (one seed per name).
    read: list[tuple[str, Any]] = []
    for path, kind in wanted:
        name = _unique_name(Path(path).stem, taken)
        try:
            src = urdf_source(path, floating) if kind == "urdf" else mjcf_source(path)
        except (MtrDynError, OSError) as exc:
            text = str(exc) if str(path) in str(exc) else f"{path}: {exc}"
            items.append(_load_item(session, name, text, path))
            continue
        if all(src != s for _, s in read):  # one file given twice: one robot
            read.append((name, src))
    from mtr_dyn.validation.sources import unique_row_names

    for (name, _), src in zip(read, unique_row_names([s for _, s in read]), strict=True):
        robot = RobotCollector.from_parent(
            session, name=name, nodeid=name, src=src, options=options
        )
        items += robot.collect()
    directory = config.getoption("mtr_dyn_references")
    if directory:
        items += RefsCollector.from_parent(
            session, name="refs", nodeid="refs", directory=directory
        ).collect()
    return items


class _ModelCollector(pytest.Collector):
    """The parent of a ``<robot>::load`` item (a file that cannot be read)."""

    def collect(self) -> list[pytest.Item]:
        return []


def _load_item(session: pytest.Session, name: str, error: str, path: str) -> pytest.Item:
    parent = _ModelCollector.from_parent(session, name=name, nodeid=name)
    return LoadItem.from_parent(parent, name="load", error=error, model=path)
