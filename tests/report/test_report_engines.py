"""The report with five implementations (issue 12): one summary row per robot and one
cell per quantity, coloured by the worst pair and naming the odd engine of the vote;
the engines block of the header; the votes and absent engines on a robot's page. On
hand-made documents of the contract (no engine needed); older documents still render."""

from __future__ import annotations

import html
import re

from helpers.report_docs import (
    DEFAULT_TOL,
    FIVE,
    TEN_PAIRS,
    WIDENED_TOL,
    all_agree,
    comparison,
    document,
    five_way,
    five_way_document,
    robot,
    vote,
)

from mtr_dyn.report import render
from mtr_dyn.report.plots import PAIR_SHORT, cell_style, distribution_svg
from mtr_dyn.validation import QUANTITIES

ODD_REL = 6.1e-4  # the odd engine's error in these documents (a wrong inertia's size)


def _rows(page: str) -> dict[str, list[tuple[str, str, str, str]]]:
    """Summary rows by robot name: their cells (class, style, title, inner HTML)."""
    table = page[page.index('id="summary-table"'):page.index("</table>", page.index(
        'id="summary-table"'))]
    out = {}
    for m in re.finditer(r'<tr class="row-\w+">(.*?)</tr>', table, re.S):
        name = html.unescape(re.search(r'<a href="#robot-\d+">(.*?)</a>', m.group(1)).group(1))
        out[name] = [
            (c.group(1), c.group(2), html.unescape(c.group(3)), c.group(4))
            for c in re.finditer(
                r'<td class="c([^"]*)" style="([^"]*)" title="([^"]*)">(.*?)</td>', m.group(1))
        ]
    return out


def _cell(page: str, name: str, quantity: str) -> tuple[str, str, str, str]:
    return _rows(page)[name][QUANTITIES.index(quantity)]


# ---------------------------------------------------------------- the matrix --
def test_one_row_per_robot_and_one_cell_per_quantity():
    page = render(five_way_document([five_way("a"), five_way("b", "drake", {"gravity": 1e-3})]))
    rows = _rows(page)
    assert sorted(rows) == ["a", "b"]
    for cells in rows.values():
        assert len(cells) == len(QUANTITIES)
    head = page[page.index('id="summary-table"'):page.index("</thead>")]
    assert head.count('<th class="q">') == len(QUANTITIES)
    assert 'class="p"' not in head  # no column per pair any more
    assert "ours~pin" not in head


def test_cell_names_the_odd_engine_and_shows_its_error():
    doc = five_way_document([five_way("talos", "drake", {"mass_matrix": ODD_REL})])
    cls, style, title, text = _cell(render(doc), "talos", "mass_matrix")
    assert text.startswith("6e-4")
    assert '<span class="vote">drake ✗</span>' in text
    assert "failed" in cls.split()
    assert style == cell_style(ODD_REL, DEFAULT_TOL)
    assert "worst pair mtr_dyn~drake 6.10e-04" in title
    assert "10 of 10 pairs compared" in title
    assert "vote: drake differs from the other 4: mass_matrix" in title
    # The other quantities agree: no engine named, green.
    cls, style, title, text = _cell(render(doc), "talos", "gravity")
    assert text == "1e-15" and "failed" not in cls.split() and "✗" not in text


def test_cell_coloured_by_the_worst_pair_relative_to_its_tolerance():
    """Worst = largest max_rel / tolerance, not largest max_rel: a widened pair with the
    larger error but far within its tolerance does not colour the cell."""
    fd = "forward_dynamics"
    comps = [comparison(fd, TEN_PAIRS[0], 1e-8, tol=WIDENED_TOL),  # 0.03 of its tolerance
             comparison(fd, TEN_PAIRS[1], 1e-9)]                   # 10 times its tolerance
    page = render(document([robot("r", "disagree", comps)]))
    cls, style, title, text = _cell(page, "r", fd)
    assert text == "1e-9"
    assert style == cell_style(1e-9, DEFAULT_TOL)
    assert title.startswith(f"{fd}: worst pair {TEN_PAIRS[1]} 1.00e-09")
    assert "failed" in cls.split() and "widened" not in cls.split()


def test_no_majority_and_minority_are_said():
    r = five_way("x", "drake", {"gravity": 1e-3, "jacobian": 1e-3})
    for v in r["votes"]:
        if v["quantity"] == "gravity":
            v.update(verdict="no_majority", odd=None, groups=[["mtr_dyn", "pinocchio"],
                     ["mujoco", "drake"], ["idyntree"]], text="no majority: three groups")
        if v["quantity"] == "jacobian":
            v.update(verdict="minority", odd=None, minority=["drake", "idyntree"],
                     groups=[["mtr_dyn", "pinocchio", "mujoco"], ["drake"], ["idyntree"]])
    page = render(five_way_document([r]))
    assert '<span class="vote">no majority</span>' in _cell(page, "x", "gravity")[3]
    assert '<span class="vote">drake, idyntree ✗</span>' in _cell(page, "x", "jacobian")[3]


def test_quantity_no_pair_compared_is_not_compared_with_the_reasons():
    r = five_way("y", absent={"drake": "drake refused: bad mesh", "idyntree": "not installed"})
    reason = "zero by construction: no gravity"
    r["comparisons"] = [c for c in r["comparisons"] if c["quantity"] != "potential_energy"]
    r["not_compared"] = [n for n in r["not_compared"] if n["quantity"] != "potential_energy"]
    r["not_compared"] += [{"quantity": "potential_energy", "pair": p, "reason": reason}
                          for p in TEN_PAIRS[:3]]
    page = render(five_way_document([r]))
    cls, style, title, text = _cell(page, "y", "potential_energy")
    assert text == "nc" and "nc" in cls.split() and style == ""
    assert title.startswith("potential_energy: not compared: ")
    assert reason in title and "mtr_dyn~pinocchio" in title
    # A quantity compared by some pairs only: coloured by those, the others in the title.
    cls, style, title, text = _cell(page, "y", "mass_matrix")
    assert text == "1e-15" and "3 of 10 pairs compared" in title
    assert "drake refused: bad mesh" in title and "not installed" in title
    # A robot with nothing at all compared (an error row): never agreement.
    page = render(document([robot("err", "error", [], error="cannot read")]))
    assert all(c[3] == "nc" for c in _rows(page)["err"])


def test_engines_column_counts_implementations_with_the_absent_in_its_tooltip():
    r = five_way("z", absent={"idyntree": "idyntree refused: <bad> joint"})
    page = render(five_way_document([r]))
    m = re.search(r'<td class="n" title="([^"]*)">(\d+)</td>', page)
    assert m.group(2) == "4"
    assert "idyntree: idyntree refused: <bad> joint" in html.unescape(m.group(1))
    assert "<bad>" not in page


# --------------------------------------------------------------- the header --
def test_header_lists_every_reference_engine_with_its_state():
    engines = {
        "pinocchio": {"selected": True, "installed": True, "version": "3.4.0", "message": None},
        "mujoco": {"selected": True, "installed": True, "version": "3.3.1", "message": None},
        "drake": {"selected": True, "installed": False, "version": None,
                  "message": "pip install 'drake==1.51.1'"},
        "idyntree": {"selected": False, "installed": True, "version": "15.1.0",
                     "message": None},
    }
    page = render(five_way_document([five_way("a")], engines=engines))
    start = page.index('id="engines"')
    block = html.unescape(page[start:page.index("</table>", start)])
    assert "<th>Pinocchio</th><td class=\"engine-installed\">3.4.0</td>" in block
    assert "<th>MuJoCo</th><td class=\"engine-installed\">3.3.1</td>" in block
    assert ("<th>Drake</th><td class=\"engine-not-installed\">not installed "
            "(pip install 'drake==1.51.1')</td>") in block
    assert "<th>iDynTree</th><td class=\"engine-not-selected\">not selected</td>" in block
    title = re.search(r"<h1>(.*?)</h1>", page).group(1)
    assert title == "mtr_dyn cross-check against Pinocchio and MuJoCo"


def test_header_of_an_older_document():
    """No engines block: Pinocchio and MuJoCo from ``versions``, the others said to be
    not recorded (never shown as installed)."""
    doc = document([all_agree("a")])
    doc["versions"] = {"mtr_dyn": "t", "pinocchio": "3.4.0", "mujoco": "not installed"}
    page = html.unescape(render(doc))
    assert '<th>Pinocchio</th><td class="engine-installed">3.4.0</td>' in page
    assert '<th>MuJoCo</th><td class="engine-not-installed">not installed</td>' in page
    assert '<th>Drake</th><td class="engine-not-recorded">not recorded' in page
    assert "mtr_dyn cross-check against Pinocchio</h1>" in page


def test_header_names_the_five_implementations():
    page = render(five_way_document([five_way("a")]))
    assert "<h1>mtr_dyn cross-check against Pinocchio, MuJoCo, Drake and iDynTree</h1>" in page


# ------------------------------------------------------------ a robot's page --
def test_robot_page_shows_votes_and_absent_engines():
    hostile = "<script>alert('b')</script>"
    r = five_way("leg", "drake", {"mass_matrix": ODD_REL},
                 absent={"mujoco": "MuJoCo does not read SDF"})
    for v in r["votes"]:
        if v["quantity"] == "mass_matrix":
            v["text"] = f"drake differs from the other three: mass_matrix, body {hostile!r}"
    page = render(five_way_document([r]))
    section = page[page.index('id="robot-0"'):]
    assert "<strong>Engines absent:</strong>" in section
    assert "mujoco: MuJoCo does not read SDF" in section
    start = section.index('<table class="votes">')
    votes = section[start:section.index("</table>", start)]
    rows = re.findall(r'<tr class="verdict-(\w+)( flagged)?">(.*?)</tr>', votes, re.S)
    assert [v for v, _, _ in rows] == ["odd_one_out"] + ["agree"] * (len(QUANTITIES) - 1)
    first = html.unescape(rows[0][2])
    assert rows[0][1] == " flagged" and "drake differs from all the others" in first
    assert "[mtr_dyn = pinocchio = idyntree] | [drake]" in first
    assert "mtr_dyn~drake 6.10e-04" in first
    assert "<script>alert" not in page and "&lt;script&gt;alert(" in section
    assert '<details class="votes" open>' in section  # a flagged vote opens the section


def test_older_robot_result_has_no_vote_section():
    page = render(document([all_agree("old")]))
    assert '<table class="votes">' not in page and "Engines absent" not in page


def test_not_compared_grouped_by_reason_and_pair():
    r = five_way("g", absent={"drake": "drake refused: no <inertial>"})
    page = html.unescape(render(five_way_document([r])))
    line = re.search(r"<strong>Not compared:</strong>(.*?)</p>", page, re.S).group(1)
    assert line.count("drake refused: no <inertial>") == 1
    assert "mtr_dyn~drake (every quantity)" in line and "drake~idyntree (every quantity)" in line


# ----------------------------------------------------------------- the plots --
def test_distribution_plot_tells_ten_pairs_apart():
    comps = [comparison(q, p, 1e-15) for q in QUANTITIES[:2] for p in TEN_PAIRS]
    svg = str(distribution_svg(comps, list(QUANTITIES[:2]), "t"))
    for p in TEN_PAIRS:
        assert PAIR_SHORT[p] in svg, p
    assert len(set(PAIR_SHORT.values())) == len(TEN_PAIRS) == 10
    assert set(PAIR_SHORT) == set(TEN_PAIRS)


def test_fixture_documents_follow_the_contract():
    """The hand-made five-way documents have the contract's keys (guards the helpers)."""
    r = five_way("c", "idyntree", {"gravity": 1e-3})
    assert {v["quantity"] for v in r["votes"]} == set(QUANTITIES)
    g = next(v for v in r["votes"] if v["quantity"] == "gravity")
    assert g["odd"] == "idyntree" and g["minority"] == ["idyntree"]
    assert r["engines_loaded"] == list(FIVE)
    assert vote("gravity", "agree", [list(FIVE)])["minority"] == []


# ------------------------------------------------------------ the fault table --
def test_fault_table_has_one_column_per_reference():
    caught = {"state": "caught", "pair": "mtr_dyn~pinocchio", "quantity": "gravity",
              "max_rel": 0.2, "tolerance": 1e-10, "orders_above_tolerance": 9.3}
    missed = {"state": "missed", "pair": "mtr_dyn~mujoco", "quantity": "bias_forces",
              "max_rel": 1e-15, "tolerance": 1e-10, "orders_above_tolerance": -5.0}
    absent = {"state": "not compared", "pair": "mtr_dyn~drake",
              "reason": "drake refused: <mesh> missing"}
    rows = [{"fault": "gravity_sign", "description": "gravity +9.81 ẑ", "robot": "panda",
             "caught": True, "caught_by_quantity": "gravity",
             "caught_by_pair": "mtr_dyn~pinocchio", "orders_above_tolerance": 9.3,
             "by_reference": {"pinocchio": caught, "mujoco": missed, "drake": absent}},
            {"fault": "old_row", "robot": "ur5", "caught": True}]  # written before the columns
    doc = five_way_document([five_way("panda")])
    doc["fault_injection"] = rows
    page = render(doc)
    table = page[page.index('id="fault-table"'):]
    table = table[:table.index("</table>")]
    heads = re.findall(r'<th class="ref">(.*?)</th>', table)
    assert heads == ["pinocchio", "mujoco", "drake", "idyntree"]
    assert "caught by the pair mtr_dyn~engine" in table
    trs = re.findall(r"<tr><td>.*?</tr>", table, re.S)
    cells = [re.findall(r'<td class="(\w+)" title="([^"]*)">(.*?)</td>', tr) for tr in trs]
    first = [(c, t) for c, _, t in cells[0]]
    assert first == [("caught", "yes, 9.3"), ("missed", "no"), ("nc", "not compared"),
                     ("nr", "–")]
    assert "drake refused: <mesh> missing" in html.unescape(cells[0][2][1])
    assert "<mesh>" not in page
    assert [t for _, _, t in cells[1]] == ["–"] * 4


def test_disagreements_grouped_by_quantity():
    """Ten pairs: the robot's "Disagrees in" line names each quantity once, with its
    failing pairs, instead of one entry per (quantity, pair)."""
    r = five_way("bolt", "drake", {"mass_matrix": ODD_REL, "gravity": 2e-3})
    page = html.unescape(render(five_way_document([r])))
    line = re.search(r"<strong>Disagrees in:</strong>(.*?)</p>", page, re.S).group(1)
    assert line.count("mass_matrix") == 1 and line.count("gravity") == 1
    assert "mass_matrix (mtr_dyn~drake, 6.10e-04; pinocchio~drake, 6.10e-04;" in line
    assert line.count("drake") == 2 * 4  # four failing pairs per quantity


def test_many_per_pair_findings_are_collapsed():
    from mtr_dyn.report import OPEN_PER_PAIR_FINDINGS

    r = five_way("bolt", "drake", {"mass_matrix": ODD_REL})
    per_pair = [{"kind": "quantity_disagrees", "body": None,
                 "detail": f"mass_matrix {p}: max relative error 6.1e-04 <i>"}
                for p in TEN_PAIRS if "drake" in p]
    r["findings"] = [{"kind": "body_model_differs", "body": "leg", "detail": "drake mass"}]
    few = render(five_way_document([{**r, "findings": r["findings"] + per_pair}]))
    assert len(per_pair) <= OPEN_PER_PAIR_FINDINGS and 'class="per-pair"' not in few
    many = per_pair * 3
    page = render(five_way_document([{**r, "findings": r["findings"] + many}]))
    collapsed = page[page.index('<details class="per-pair">'):]
    collapsed = collapsed[:collapsed.index("</details>")]
    assert f"with its cause ({len(many)})" in collapsed
    assert collapsed.count("<li>") == len(many) and "&lt;i&gt;" in collapsed
    assert "a body&#39;s model differs between engines" in page


def test_snippet_says_when_the_worst_pair_is_not_reproduced():
    from mtr_dyn.report.snippet import snippet

    w = {"pair": "mtr_dyn~drake", "max_rel": ODD_REL, "sample": 0, "q": [0.1, 0.2],
         "v": [0.0, 0.0], "a": [0.0, 0.0]}
    r = five_way("arm")
    assert "# drake: not reproduced here" in snippet(r, "mass_matrix", w)
    w["pair"] = "mtr_dyn~mujoco"
    assert "not reproduced" not in snippet(r, "mass_matrix", w)


def test_model_file_named_by_its_kind():
    sdf = five_way("cassie")
    sdf.update(source="sdf", urdf_path="cassie.sdf")
    page = render(five_way_document([sdf, five_way("panda")]))
    assert "SDF <code>cassie.sdf</code>" in page and "URDF <code>panda.urdf</code>" in page
