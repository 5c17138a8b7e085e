"""The vote over implementations (mtr_dyn.validation.vote), on hand-made comparisons.

Each implementation gets a value per quantity; a pair agrees when the two values are
within the tolerance, as the check's comparisons do. No engine is needed.
"""

from __future__ import annotations

import itertools

import pytest

from mtr_dyn.cli.console import summary_line, vote_summary
from mtr_dyn.validation.results import IMPLEMENTATIONS, PAIRS, QUANTITIES, Comparison, pairs_of
from mtr_dyn.validation.vote import VERDICTS, odd_bodies, vote, vote_cause, votes

#: The check's tolerance (validation.TOLERANCES): the hand-made errors sit far on
#: either side of it.
TOL = 1e-10
FIVE = IMPLEMENTATIONS


def comparisons(values: dict[str, float], quantity: str = "mass_matrix") -> list[Comparison]:
    """Every pair among ``values`` (in PAIRS order): relative error |x - y|."""
    out = []
    for a, b in itertools.combinations(values, 2):
        pair = f"{a}~{b}" if f"{a}~{b}" in PAIRS else f"{b}~{a}"
        rel = abs(values[a] - values[b])
        out.append(Comparison(quantity, pair, rel, rel, TOL, rel <= TOL, 0, [rel]))
    return out


def body_row(body: str, differs: list[str], **masses: float) -> dict:
    """A body-table row: mass per source (com and inertia alike), ``differs`` given."""
    def entry(m: float) -> dict:
        return {"mass": m, "com": [0.0, 0.0, 0.0], "inertia": [[m, 0, 0], [0, m, 0], [0, 0, m]]}

    return {"body": body, "differs": differs, **{k: entry(m) for k, m in masses.items()}}


def test_pairs_keep_the_old_names_first_and_pairs_of_filters() -> None:
    assert PAIRS[:2] == ("mtr_dyn~pinocchio", "mtr_dyn~mujoco")
    assert "pinocchio~mujoco" in PAIRS and len(PAIRS) == 10
    assert pairs_of(["mujoco", "mtr_dyn", "pinocchio"]) == (
        "mtr_dyn~pinocchio",
        "mtr_dyn~mujoco",
        "pinocchio~mujoco",
    )
    assert pairs_of(["drake"]) == ()


def test_five_agree() -> None:
    v = vote("mass_matrix", comparisons(dict.fromkeys(FIVE, 1.0)))
    assert v is not None
    assert v["verdict"] == "agree" and v["groups"] == [list(FIVE)]
    assert v["odd"] is None and v["minority"] == [] and v["amount"] is None
    assert v["text"].startswith("all five agree: mass_matrix")


def test_four_and_one_names_the_odd_engine_with_body_and_amount() -> None:
    values = dict.fromkeys(FIVE, 1.0) | {"drake": 1.0 + 6.1e-4}
    table = [
        body_row("torso", [], mtr_dyn=2.0, drake=2.0),
        body_row("leg_left_6_link", ["drake"], mtr_dyn=1.0, drake=1.1),
    ]
    v = vote("mass_matrix", comparisons(values), table)
    assert v is not None
    assert v["verdict"] == "odd_one_out" and v["odd"] == "drake" and v["minority"] == ["drake"]
    assert v["groups"] == [["mtr_dyn", "pinocchio", "mujoco", "idyntree"], ["drake"]]
    assert v["body"] == "leg_left_6_link"
    assert v["amount"] == pytest.approx(6.1e-4)
    assert v["worst_pair"] in {p for p in PAIRS if "drake" in p}
    assert v["text"] == (
        "drake differs from the other four: mass_matrix, body 'leg_left_6_link', 6.1e-04"
    )


def test_three_two_is_a_minority_not_an_odd_one() -> None:
    values = dict.fromkeys(FIVE, 1.0) | {"drake": 1.5, "idyntree": 1.5}
    v = vote("gravity", comparisons(values, "gravity"))
    assert v is not None
    assert v["verdict"] == "minority" and v["odd"] is None
    assert v["minority"] == ["drake", "idyntree"]
    assert v["groups"] == [["mtr_dyn", "pinocchio", "mujoco"], ["drake", "idyntree"]]
    assert v["text"] == "drake and idyntree differ from the other three: gravity, 5.0e-01"


def test_two_two_one_has_no_majority() -> None:
    values = {"mtr_dyn": 1.0, "pinocchio": 1.0, "mujoco": 2.0, "drake": 2.0, "idyntree": 3.0}
    v = vote("coriolis", comparisons(values, "coriolis"))
    assert v is not None
    assert v["verdict"] == "no_majority" and v["odd"] is None and v["minority"] == []
    assert [len(g) for g in v["groups"]] == [2, 2, 1]
    assert v["text"].startswith("no majority among five: coriolis")


def test_two_only_are_too_few_to_vote() -> None:
    agree = vote("jacobian", comparisons({"mtr_dyn": 1.0, "mujoco": 1.0}, "jacobian"))
    differ = vote("jacobian", comparisons({"mtr_dyn": 1.0, "mujoco": 2.0}, "jacobian"))
    assert agree is not None and differ is not None
    assert agree["verdict"] == differ["verdict"] == "too_few"
    assert agree["groups"] == [["mtr_dyn", "mujoco"]] and "which agree" in agree["text"]
    assert differ["groups"] == [["mtr_dyn"], ["mujoco"]]
    assert "cannot say which is wrong" in differ["text"] and differ["odd"] is None


def test_an_engine_that_lacks_a_quantity_does_not_vote_on_it() -> None:
    """MuJoCo gave no forward dynamics here: four vote, and the odd one is named
    against the other three, not four."""
    four = {"mtr_dyn": 1.0, "pinocchio": 1.0, "drake": 1.0, "idyntree": 2.0}
    comps = comparisons(four, "forward_dynamics") + comparisons(
        dict.fromkeys(FIVE, 1.0), "mass_matrix"
    )
    got = {v["quantity"]: v for v in votes(comps)}
    assert set(got) == {"mass_matrix", "forward_dynamics"}  # nothing for uncompared ones
    fd = got["forward_dynamics"]
    assert fd["verdict"] == "odd_one_out" and fd["odd"] == "idyntree"
    assert "mujoco" not in {n for g in fd["groups"] for n in g}
    assert fd["text"].startswith("idyntree differs from the other three: forward_dynamics")
    assert all(v["verdict"] in VERDICTS for v in got.values())


def test_three_with_a_broken_chain_has_no_majority() -> None:
    """a~b and b~c agree, a~c does not: two groups of two tie. (The three-engine rule
    the vote replaces named an odd one here, from whichever pair it looked at first.)"""
    values = {"mtr_dyn": 0.0, "pinocchio": 0.6 * TOL, "mujoco": 1.2 * TOL}
    v = vote("mass_matrix", comparisons(values))
    assert v is not None and v["verdict"] == "no_majority"


def test_ties_between_two_largest_groups_have_no_majority() -> None:
    """mtr_dyn and pinocchio agree with all; mujoco and drake not with each other:
    {mtr_dyn, pinocchio, mujoco} and {mtr_dyn, pinocchio, drake} tie."""
    comps = comparisons({"mtr_dyn": 1.0, "pinocchio": 1.0, "mujoco": 1.0, "drake": 1.0})
    comps = [
        Comparison(c.quantity, c.pair, 1.0, 1.0, TOL, False, 0, [1.0])
        if c.pair == "mujoco~drake"
        else c
        for c in comps
    ]
    v = vote("mass_matrix", comps)
    assert v is not None and v["verdict"] == "no_majority"


def test_ours_odd_is_explained_by_rows_where_every_engine_differs_from_ours() -> None:
    values = dict.fromkeys(FIVE, 1.0) | {"mtr_dyn": 2.0}
    table = [
        body_row("a", ["mujoco"], mtr_dyn=1.0, pinocchio=1.0, mujoco=1.5),
        body_row("b", ["pinocchio", "mujoco"], mtr_dyn=1.0, pinocchio=2.0, mujoco=2.0),
    ]
    v = vote("mass_matrix", comparisons(values), table)
    assert v is not None and v["odd"] == "mtr_dyn" and v["body"] == "b"
    assert odd_bodies(table, ["mujoco"], ["mtr_dyn", "pinocchio"]) == ["b", "a"]  # larger first


def test_an_alias_column_explains_the_loaders_model() -> None:
    """An as-loaded row's Pinocchio is the loader's model (column ``as_loaded``)."""
    table = [body_row("leg", ["as_loaded"], mtr_dyn=1.0, pinocchio=1.0, as_loaded=1.6)]
    assert odd_bodies(table, ["pinocchio"], ["mtr_dyn"], {"pinocchio": ("as_loaded",)}) == ["leg"]
    assert odd_bodies(table, ["pinocchio"], ["mtr_dyn"]) == []


def test_an_as_loaded_rows_pinocchio_is_named_as_the_loaders_model() -> None:
    """In an as-loaded row the odd "pinocchio" is the model the robot's loader built:
    the vote's text and the console line say so; a plain row keeps the bare name."""
    comps = comparisons({"mtr_dyn": 0.0, "pinocchio": 1e-3, "mujoco": 0.0, "drake": 0.0})
    loaded = vote("mass_matrix", comps, source="as loaded")
    plain = vote("mass_matrix", comps, source="urdf")
    assert loaded is not None and plain is not None
    assert loaded["text"].startswith("pinocchio (the loader's model) differs from the other")
    assert plain["text"].startswith("pinocchio differs from the other three")
    said = vote_summary([loaded], "as loaded")
    assert said.startswith("pinocchio (the loader's model) differs from the other three")


def test_vote_cause_for_a_failed_pair() -> None:
    values = dict.fromkeys(FIVE, 1.0) | {"drake": 2.0}
    v = vote("mass_matrix", comparisons(values))
    assert vote_cause(v, "mtr_dyn~drake") == "drake differs from the other four, which agree"
    assert vote_cause(v, "mtr_dyn~pinocchio") is None
    assert vote_cause(None, "mtr_dyn~drake") is None


def _row(comps: list[Comparison], **kw) -> dict:
    from dataclasses import asdict

    loaded = sorted({n for c in comps for n in c.pair.split("~")}, key=FIVE.index)
    return {
        "name": "robot", "status": "disagree", "error": None,
        "comparisons": [asdict(c) for c in comps], "not_compared": [],
        "engines_loaded": loaded, "engines_absent": {}, "votes": votes(comps), **kw,
    }  # fmt: skip


def test_summary_line_names_the_odd_engine_and_counts_pairs() -> None:
    values = dict.fromkeys(FIVE, 1.0) | {"drake": 1.0 + 6.1e-4}
    comps = comparisons(values) + comparisons(dict.fromkeys(FIVE, 1.0), "gravity")
    line = summary_line(_row(comps))
    assert "\n" not in line
    assert f"worst 6.1e-04 (mtr_dyn~drake) 10/10 pairs (2/{len(QUANTITIES)})" in line
    assert "vote: drake differs from the other four: mass_matrix (6.1e-04)" in line
    assert "failed: mass_matrix" in line


def test_summary_line_counts_selected_pairs_that_were_not_compared() -> None:
    comps = comparisons({"mtr_dyn": 1.0, "pinocchio": 1.0, "mujoco": 1.0})
    row = _row(comps, status="agree", engines_absent={"drake": "drake refused: no"})
    line = summary_line(row)
    assert "3/6 pairs" in line and "no values: drake" in line and "vote" not in line


def test_vote_summary_groups_quantities_by_who_is_outvoted() -> None:
    values = dict.fromkeys(FIVE, 1.0) | {"idyntree": 2.0}
    tie = {"mtr_dyn": 1.0, "pinocchio": 1.0, "mujoco": 2.0, "drake": 2.0, "idyntree": 3.0}
    comps = comparisons(values) + comparisons(values, "gravity") + comparisons(tie, "coriolis")
    text = vote_summary(votes(comps))
    assert text == (
        "idyntree differs from the other four: mass_matrix,gravity (1.0e+00); "
        "no majority: coriolis"
    )


def test_a_parser_difference_finding_names_the_body_the_inertias_do_not() -> None:
    # Drake placed a joint elsewhere (an MJCF parser difference against MuJoCo): the
    # inertia table shows nothing, the finding names the body, and the vote uses it.
    from mtr_dyn.validation.results import Comparison
    from mtr_dyn.validation.vote import vote

    def comp(pair: str, ok: bool) -> Comparison:
        return Comparison("mass_matrix", pair, 0.1, 0.0 if ok else 0.1, 1e-10, ok, 0)

    comps = [
        comp("mtr_dyn~pinocchio", True), comp("mtr_dyn~mujoco", True),
        comp("pinocchio~mujoco", True), comp("mtr_dyn~drake", False),
        comp("pinocchio~drake", False), comp("mujoco~drake", False),
    ]
    plain = vote("mass_matrix", comps, [])
    assert plain["odd"] == "drake" and plain["body"] is None
    named = vote("mass_matrix", comps, [], named={"drake": ["lwaist"], "pinocchio": ["x"]})
    assert named["body"] == "lwaist" and "body 'lwaist'" in named["text"]


# ------------------------------------------------ MJCF: MuJoCo breaks a tie --
#: half_cheetah's split: ours and MuJoCo honour settotalmass, Pinocchio and Drake do not.
HALF_CHEETAH = {"mtr_dyn": 1.0, "pinocchio": 1.34, "mujoco": 1.0, "drake": 1.34}


def test_an_mjcf_tie_is_broken_by_mujoco_and_names_who_differs_from_it() -> None:
    table = [body_row("torso", ["pinocchio", "drake"], mtr_dyn=1.0, pinocchio=1.34,
                      mujoco=1.0, drake=1.34)]
    v = vote("mass_matrix", comparisons(HALF_CHEETAH), table, source="mjcf")
    assert v is not None
    assert v["verdict"] == "reference_decides" and v["verdict"] in VERDICTS
    assert v["reference"] == "mujoco" and v["odd"] is None
    assert v["minority"] == ["pinocchio", "drake"]
    assert v["groups"] == [["mtr_dyn", "mujoco"], ["pinocchio", "drake"]]
    assert v["body"] == "torso" and v["amount"] == pytest.approx(0.34)
    assert v["text"] == (
        "MuJoCo's compiler defines MJCF: pinocchio and drake differ from it: mass_matrix, "
        "body 'torso', 3.4e-01 (no majority among four: mtr_dyn+mujoco | pinocchio+drake)"
    )
    assert vote_cause(v, "mtr_dyn~drake").startswith(
        "MuJoCo's compiler defines MJCF: pinocchio and drake differ from it")
    assert vote_cause(v, "mtr_dyn~mujoco") is None


def test_a_urdf_tie_keeps_no_majority() -> None:
    for source in (None, "urdf", "example-robot-data", "as loaded"):
        v = vote("mass_matrix", comparisons(HALF_CHEETAH), source=source)
        assert v is not None and v["verdict"] == "no_majority", source
        assert v["minority"] == [] and v["reference"] is None
        assert v["text"].startswith("no majority among four: mass_matrix")


def test_mujoco_names_everyone_it_differs_from_even_alone() -> None:
    """1 + 1 + 1 + 1: no two agree; MuJoCo's model still defines the file."""
    values = {"mtr_dyn": 1.0, "pinocchio": 2.0, "mujoco": 3.0, "drake": 4.0}
    v = vote("gravity", comparisons(values, "gravity"), source="mjcf")
    assert v is not None and v["verdict"] == "reference_decides"
    assert v["minority"] == ["mtr_dyn", "pinocchio", "drake"]
    assert v["amount"] == pytest.approx(1.0)  # the closest to MuJoCo: 2 and 4 against 3


def test_an_mjcf_majority_is_not_overruled_by_mujoco() -> None:
    """Only a tie is MuJoCo's to break: three against MuJoCo stay a majority."""
    values = {"mtr_dyn": 1.0, "pinocchio": 1.0, "mujoco": 2.0, "drake": 1.0}
    v = vote("mass_matrix", comparisons(values), source="mjcf")
    assert v is not None and v["verdict"] == "odd_one_out" and v["odd"] == "mujoco"


def test_an_mjcf_tie_without_mujoco_keeps_no_majority() -> None:
    values = {"mtr_dyn": 1.0, "pinocchio": 1.0, "drake": 2.0, "idyntree": 2.0}
    v = vote("mass_matrix", comparisons(values), source="mjcf")
    assert v is not None and v["verdict"] == "no_majority"


def test_a_broken_chain_that_all_match_mujoco_names_no_one() -> None:
    """a~b fails, both agree with MuJoCo: MuJoCo cannot say who differs from it."""
    values = {"mtr_dyn": 0.0, "mujoco": 0.6 * TOL, "pinocchio": 1.2 * TOL}
    v = vote("mass_matrix", comparisons(values), source="mjcf")
    assert v is not None and v["verdict"] == "no_majority"


def test_the_outputs_say_mujoco_decided() -> None:
    from mtr_dyn.formats.markdown import robot_row
    from mtr_dyn.report.summary import vote_mark, vote_rows

    comps = comparisons(HALF_CHEETAH) + comparisons(HALF_CHEETAH, "gravity")
    vs = votes(comps, source="mjcf")
    assert vote_summary(vs) == (
        "MuJoCo's compiler defines MJCF: pinocchio and drake differ from it: "
        "mass_matrix,gravity (3.4e-01)"
    )
    assert vote_mark(vs[0]) == "pinocchio, drake ✗"
    row = vote_rows({"votes": vs}, ["mass_matrix", "gravity"])[0]
    assert row["flagged"] and row["words"] == (
        "no majority; MuJoCo's compiler defines MJCF: pinocchio, drake differ from it")
    md = robot_row({"name": "half_cheetah", "status": "disagree", "comparisons": [],
                    "votes": vs})
    assert "pinocchio, drake (differ from mujoco, which defines MJCF)" in md
    assert "no majority" not in vote_summary(vs)
