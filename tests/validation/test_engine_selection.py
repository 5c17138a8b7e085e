"""Five implementations end to end, with FAKE reference engines: ``--engines``, "not
installed", refusals, evaluation failures, the vote in the row, SDF sources, Drake's
log kept off the terminal, and the JSON document.

The fakes wrap the Pinocchio adapter and are put into the check through its seam,
``engine_loading.REFERENCE_LOADERS`` (source kind -> engine -> loader), with
``engine_loading.ENGINE_MODULES`` saying they are installed. Runs use ``--jobs 1``:
a spawned worker would not see the monkeypatch.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers.expected_pairs import unavailable_pairs

from mtr_dyn.cli.commands import main
from mtr_dyn.cli.console import summary_line
from mtr_dyn.engines import EngineRefused
from mtr_dyn.validation import check_robot, sources, standard_sources
from mtr_dyn.validation.loading import engines as engine_loading
from mtr_dyn.validation.results import QUANTITIES, REFERENCE_ENGINES, pairs_of

pytestmark = pytest.mark.engines

#: The fake Drake's mass matrix is off by this relative amount: far above the check's
#: tolerance (1e-10), far below anything that would break forward dynamics.
PERTURBATION = 6.1e-4
ALL = ("pinocchio", "mujoco", "drake", "idyntree")


class Wrapped:
    """A reference engine that is the Pinocchio adapter, with M scaled by 1 + ``rel``
    (Frobenius relative error exactly ``rel``) and optionally a failing call."""

    def __init__(self, inner: Any, rel: float = 0.0, fail: str | None = None) -> None:
        self._inner, self._rel, self._fail = inner, rel, fail

    def __getattr__(self, name: str) -> Any:
        if name == self._fail:
            raise RuntimeError(f"fake engine: {name} failed")
        return getattr(self._inner, name)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        if self._fail == "mass_matrix":
            raise RuntimeError("fake engine: mass_matrix failed")
        return self._inner.mass_matrix(q) * (1.0 + self._rel)


def _pinocchio(req: engine_loading.LoadRequest) -> Any:
    from mtr_dyn.engines import load_pinocchio

    return load_pinocchio(req.src.urdf_path, **engine_loading._urdf_kwargs(req))


def install_fake(monkeypatch, name: str, loader, kind: str = sources.URDF) -> None:
    monkeypatch.setitem(engine_loading.REFERENCE_LOADERS[kind], name, loader)
    monkeypatch.setitem(engine_loading.ENGINE_MODULES, name, ("numpy",))


@pytest.fixture
def five(monkeypatch):
    """Drake (M perturbed) and iDynTree (exact) as fakes: five implementations."""
    install_fake(monkeypatch, "drake", lambda req: Wrapped(_pinocchio(req), PERTURBATION))
    install_fake(monkeypatch, "idyntree", lambda req: Wrapped(_pinocchio(req)))


def _panda():
    return standard_sources(["panda"])[0]


def test_the_vote_names_the_perturbed_engine(five) -> None:
    res = check_robot(_panda(), 3, 0, engines=ALL)
    assert res.engines_loaded == ["mtr_dyn", *ALL] and res.engines_absent == {}
    assert {c.pair for c in res.comparisons} == set(pairs_of(res.engines_loaded))
    assert len({c.pair for c in res.comparisons}) == 10
    failed = {c.pair for c in res.comparisons if not c.passed}
    assert failed == {p for p in pairs_of(res.engines_loaded) if "drake" in p}
    by_q = {v["quantity"]: v for v in res.votes}
    mm = by_q["mass_matrix"]
    assert (mm["verdict"], mm["odd"]) == ("odd_one_out", "drake")
    # ‖(1 + r) M − M‖ / max(‖(1 + r) M‖, ‖M‖) = r / (1 + r), to round-off.
    assert mm["amount"] == pytest.approx(PERTURBATION / (1 + PERTURBATION), rel=1e-9)
    assert mm["text"].startswith("drake differs from the other four: mass_matrix")
    assert all(v["verdict"] == "agree" for q, v in by_q.items() if q != "mass_matrix")
    assert res.status == "disagree"
    causes = [f.detail for f in res.findings if f.kind == "quantity_disagrees"]
    assert len(causes) == 4
    assert all("drake differs from the other four, which agree" in d for d in causes)
    assert set(res.mass_matrix_delta) == set(pairs_of(res.engines_loaded))
    line = summary_line(res.to_json())
    assert "10/10 pairs" in line and "vote: drake differs from the other four: mass_matrix" in line


def test_engines_selects_the_references(five) -> None:
    res = check_robot(_panda(), 2, 0, engines=("mujoco",))
    assert res.engines_loaded == ["mtr_dyn", "mujoco"]
    assert {c.pair for c in res.comparisons} == {"mtr_dyn~mujoco"}
    # Engines that were not selected are not listed robot by robot.
    assert _skipped_but_unavailable(res) == [] and res.engines_absent == {}
    assert {v["verdict"] for v in res.votes} == {"too_few"}
    assert res.status == "agree"


def test_a_selected_engine_that_is_not_installed_is_listed_and_the_rest_runs(
    monkeypatch, tmp_path, capsys
) -> None:
    monkeypatch.setitem(engine_loading.ENGINE_MODULES, "idyntree", ("no_such_module_for_mtr",))
    monkeypatch.setitem(engine_loading.ENGINE_MODULES, "drake", ("no_such_module_for_mtr",))
    out = tmp_path / "r.json"
    args = ["check", "--robot", "panda", "--robot", "ur5", "--samples", "2", "--jobs", "1"]
    code = main([*args, "--engines", "pinocchio,mujoco,idyntree", "--json", str(out)])
    err = capsys.readouterr().err
    assert code == 0
    assert err.count("not installed") == 1 and "--engines idyntree" in err
    doc = json.loads(out.read_text())
    assert doc["implementations"] == ["mtr_dyn", "pinocchio", "mujoco"]
    block = doc["engines"]
    assert set(block) == set(REFERENCE_ENGINES)
    assert block["idyntree"]["selected"] and not block["idyntree"]["installed"]
    assert block["idyntree"]["message"].startswith("not installed")
    assert block["idyntree"]["version"] is None
    assert not block["drake"]["selected"]
    assert block["pinocchio"] == {
        "selected": True, "installed": True, "version": doc["versions"]["pinocchio"],
        "message": None,
    }  # fmt: skip
    for r in doc["robots"]:
        assert r["status"] == "agree"
        assert set(r["engines_absent"]) == {"idyntree"}
        assert r["engines_absent"]["idyntree"].startswith("not installed")
        skipped = _skipped_but_unavailable(r)
        missing = {(n["quantity"], n["pair"]) for n in skipped}
        assert {n["pair"] for n in skipped} == {
            "mtr_dyn~idyntree", "pinocchio~idyntree", "mujoco~idyntree",
        }  # fmt: skip
        assert len(missing) == 3 * len(QUANTITIES)
        assert all(n["reason"].startswith("not installed") for n in skipped)
        assert "3/6 pairs" in summary_line(r)


def _skipped_but_unavailable(row: Any) -> list[dict[str, str]]:
    """``not_compared`` without the derivatives an implementation cannot give."""
    left_out = set(unavailable_pairs(row))
    entries = row["not_compared"] if isinstance(row, dict) else row.not_compared
    return [n for n in entries if (n["quantity"], n["pair"]) not in left_out]


@pytest.mark.parametrize("value", ["pinocchio,bullet", "pinocchio,", "Drake"])
def test_unknown_engine_is_bad_input(value: str, capsys) -> None:
    code = main(["check", "--robot", "panda", "--engines", value])
    err = capsys.readouterr().err
    assert code == 2
    assert "--engines" in err and repr(value) in err
    assert "pinocchio, mujoco, drake, idyntree" in err


def test_report_takes_engines_too(monkeypatch, tmp_path) -> None:
    seen = {}

    def fake_run(args, stream=None):
        seen["engines"] = args.engines
        raise KeyboardInterrupt  # stop before the run

    monkeypatch.setattr("mtr_dyn.cli.commands.run_selected", fake_run)
    assert main(["report", "--out", str(tmp_path / "r"), "--engines", "drake,mujoco"]) == 130
    assert seen["engines"] == ("drake", "mujoco")


def test_a_refusing_new_reference_is_absent_and_named(monkeypatch) -> None:
    """Drake refuses (its adapter maps no ball joint, say): the robot is compared
    without it, the refusal is a finding and the reason, and the line counts 6/10."""

    def refuse(req):
        raise EngineRefused("drake", req.src.urdf_path, "Joint type (gearbox) not supported")

    install_fake(monkeypatch, "drake", refuse)
    res = check_robot(_panda(), 2, 0, engines=("pinocchio", "mujoco", "drake"))
    assert res.status == "agree" and res.error is None
    assert res.engines_absent["drake"].startswith("drake refused: Joint type (gearbox)")
    assert any(f.kind == "engine_refused" and "gearbox" in f.detail for f in res.findings)
    assert {c.pair for c in res.comparisons} == set(pairs_of(["mtr_dyn", "pinocchio", "mujoco"]))
    reasons = {n["reason"] for n in _skipped_but_unavailable(res)}
    assert reasons == {res.engines_absent["drake"]}
    line = summary_line(res.to_json())
    assert "3/6 pairs" in line and "no values: drake" in line


def test_a_refusing_pinocchio_is_still_an_error(monkeypatch) -> None:
    def refuse(req):
        raise EngineRefused("pinocchio", req.src.urdf_path, "not a valid model")

    install_fake(monkeypatch, "pinocchio", refuse)
    res = check_robot(_panda(), 2, 0, engines=("pinocchio", "mujoco"))
    assert res.status == "error" and res.error == "pinocchio: not a valid model"


def test_an_engine_failing_to_evaluate_is_an_error(monkeypatch) -> None:
    install_fake(monkeypatch, "drake", lambda req: Wrapped(_pinocchio(req), fail="mass_matrix"))
    res = check_robot(_panda(), 2, 0, engines=("pinocchio", "drake"))
    assert res.status == "error" and "drake: fake engine: mass_matrix failed" in res.error
    assert res.engines_absent["drake"].startswith("drake failed")
    assert res.engines_loaded == ["mtr_dyn", "pinocchio"]
    reasons = {n["reason"] for n in res.not_compared if "drake" in n["pair"]}
    assert reasons == {res.engines_absent["drake"]}


def test_an_engine_that_does_not_apply_is_absent_not_an_error(monkeypatch) -> None:
    def absent(req):
        raise engine_loading.EngineAbsent("the fake does not read this")

    install_fake(monkeypatch, "idyntree", absent)
    res = check_robot(_panda(), 2, 0, engines=("pinocchio", "mujoco", "idyntree"))
    assert res.status == "agree" and res.engines_absent == {
        "idyntree": "the fake does not read this"
    }


def test_drakes_log_is_a_finding_not_printed(monkeypatch, capfd) -> None:
    def chatty(req):
        logging.getLogger("drake").warning("Ignoring unsupported SDFormat element: plugin")
        return Wrapped(_pinocchio(req))

    install_fake(monkeypatch, "drake", chatty)
    res = check_robot(_panda(), 2, 0, engines=("pinocchio", "drake"))
    out, err = capfd.readouterr()
    assert "SDFormat" not in out + err
    logs = [f.detail for f in res.findings if f.kind == "engine_log"]
    assert logs == ["Drake logged once: warning: Ignoring unsupported SDFormat element: plugin"]
    assert logging.getLogger("drake").propagate  # restored


# ------------------------------------------------------------------ SDF --------
def _cassie():
    (src,) = standard_sources(["cassie"])
    return src


def test_cassie_is_an_sdf_source() -> None:
    src = _cassie()
    assert src.source == sources.SDF and src.urdf_path.endswith(".sdf")


def test_sdf_read_by_one_engine_only_is_vacuous_and_says_who_read_it(monkeypatch) -> None:
    panda = _panda()

    def drake_sdf(req):
        from mtr_dyn.engines import load_pinocchio

        return load_pinocchio(panda.urdf_path, floating_base=False)

    install_fake(monkeypatch, "drake", drake_sdf, sources.SDF)
    res = check_robot(_cassie(), 2, 0, engines=ALL)
    assert res.status == "vacuous"
    assert "only drake read cassie.sdf" in res.error
    assert res.engines_loaded == ["drake"] and (res.nq, res.nv) == (9, 9)
    assert set(res.engines_absent) == {"mtr_dyn", "pinocchio", "mujoco", "idyntree"}
    assert "not SDF" in res.engines_absent["mtr_dyn"]
    assert "SDFormat" in res.engines_absent["pinocchio"]
    assert res.comparisons == [] and res.votes == []


def test_sdf_refused_by_drake_is_an_error_with_drakes_message(monkeypatch) -> None:
    def refuse(req):
        raise EngineRefused("drake", req.src.urdf_path, "Joint type (gearbox) not supported")

    install_fake(monkeypatch, "drake", refuse, sources.SDF)
    res = check_robot(_cassie(), 2, 0, engines=ALL)
    assert res.status == "error" and "gearbox" in res.error
    line = summary_line(res.to_json())
    assert "\n" not in line and "gearbox" in line


def test_default_sources_hold_cassie_only_with_drake(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setitem(engine_loading.ENGINE_MODULES, "drake", ("numpy",))
    with_drake = {s.name for s in sources.default_sources(tmp_path, ("drake",))}
    without = {s.name for s in sources.default_sources(tmp_path, ("pinocchio", "mujoco"))}
    assert "cassie" in with_drake and "cassie" not in without


def test_json_on_stdout_carries_votes_and_engines(five, capsys) -> None:
    code = main(
        ["check", "--robot", "panda", "--samples", "2", "--jobs", "1", "--json", "-",
         "--engines", ",".join(ALL)]
    )  # fmt: skip
    out = capsys.readouterr().out
    doc = json.loads(out)
    assert code == 1
    assert doc["implementations"] == ["mtr_dyn", *ALL]
    (r,) = doc["robots"]
    assert r["engines_absent"] == {}
    mm = next(v for v in r["votes"] if v["quantity"] == "mass_matrix")
    assert mm["verdict"] == "odd_one_out" and mm["odd"] == "drake"
    assert set(mm) >= {"groups", "minority", "worst_pair", "worst_rel", "tolerance", "body",
                       "amount", "text"}


def test_as_loaded_reduction_is_handed_to_every_engine() -> None:
    """talos_legs' loader drops the joints above the legs: MuJoCo, Drake and iDynTree
    read that reduction as a URDF (on main they were left out: "reads the whole URDF"),
    so the loader's model is outvoted instead of "two cannot say which is wrong"."""
    for name in ALL:
        if engine_loading.engine_missing(name):
            pytest.skip(f"{name} is not installed")
    (src,) = sources.as_loaded_sources(["talos_legs"])
    res = check_robot(src, 2, 0, engines=ALL)
    assert res.engines_absent == {}
    assert res.engines_loaded == ["mtr_dyn", *ALL]
    assert any(f.kind == engine_loading.REDUCED_URDF for f in res.findings)
