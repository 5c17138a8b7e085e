"""The pytest plugin (``mtr_dyn.pytest_plugin``, entry point ``pytest11``), run in a
temporary project through ``pytester``: robots as test items, references as items,
the JUnit XML they give, and nothing at all without an ``--mtr-dyn-*`` option."""

from __future__ import annotations

import importlib.util
import json
import os
import shlex
import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from helpers.invalid_models import TRIANGLE_URDF

from mtr_dyn.validation.engine_selection import installed_engines
from mtr_dyn.validation.results import DERIVATIVE_QUANTITIES, QUANTITIES, pairs_of

pytest_plugins = ["pytester"]

#: States per robot in these runs: the items, not the statistics, are under test.
SAMPLES = "--mtr-dyn-samples=2"
#: The engines' SWIG bindings warn on import; not what these runs look at.
QUIET = ("-p", "no:cacheprovider", "-W", "ignore::DeprecationWarning")

#: A fixed-base two-link arm with valid inertias: every implementation agrees on it.
ARM_URDF = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0 0 0.2"/><mass value="2.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.1 0 0.15"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.003"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
</robot>
"""
#: The arm with a deliberate inertia error: a tool link of mass 0 but nonzero inertia,
#: fixed to 'fore'. Drake's parser makes it 1 kg and iDynTree drops its inertia, so
#: both differ from the other three on the lumped body 'fore' (the bolt robot's
#: FL_FOOT in example-robot-data is such a link).
BAD_ARM_URDF = ARM_URDF.replace('name="arm"', 'name="bad_arm"').replace(
    "</robot>",
    """  <link name="tool">
    <inertial><origin xyz="0 0 0.05"/><mass value="0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="tool_fixed" type="fixed"><parent link="fore"/><child link="tool"/>
    <origin xyz="0 0 0.3"/></joint>
</robot>
""",
)
#: A rotor with inertia but no mass: gravity and potential energy are zero by
#: construction, so those pairs are not compared (skipped items) with Pinocchio and
#: MuJoCo, which agree on the rest.
WHEEL_URDF = """<?xml version="1.0"?>
<robot name="wheel">
  <link name="base"/>
  <link name="rotor">
    <inertial><origin xyz="0 0 0"/><mass value="0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="spin" type="continuous"><parent link="base"/><child link="rotor"/>
    <axis xyz="0 0 1"/></joint>
</robot>
"""

ALL_PAIRS = pairs_of(("mtr_dyn", *installed_engines()))
needs_engines = pytest.mark.engines
needs_drake_idyntree = pytest.mark.skipif(
    not {"drake", "idyntree"} <= set(installed_engines()),
    reason="the inertia error shows as Drake's and iDynTree's reading of the tool link",
)


@pytest.fixture(scope="module", autouse=True)
def _engines_imported_once(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Imports every engine in this process before the in-process runs: ``pytester``
    restores ``sys.modules`` after each run, and an engine's native module imported
    inside a run cannot be imported a second time in the same process."""
    if not installed_engines():
        return
    from mtr_dyn.validation import RobotSource, check_robot

    path = tmp_path_factory.mktemp("warm") / "arm.urdf"
    path.write_text(ARM_URDF)
    with warnings.catch_warnings():  # the SWIG bindings' import-time warnings
        warnings.simplefilter("ignore", DeprecationWarning)
        check_robot(RobotSource("arm", str(path)), samples=1)


def _write(pytester: pytest.Pytester, name: str, text: str) -> str:
    path = pytester.path / name
    path.write_text(text)
    return str(path)


def _failure_texts(result: pytest.RunResult) -> dict[str, str]:
    """nodeid -> the longrepr text of each failed item."""
    reports = result.reprec.getreports("pytest_runtest_logreport")  # type: ignore[attr-defined]
    return {r.nodeid: str(r.longrepr) for r in reports if r.failed}


def test_without_options_the_plugin_adds_nothing(pytester: pytest.Pytester) -> None:
    pytester.makepyfile(test_plain="def test_one():\n    assert 1 + 1 == 2\n")
    result = pytester.runpytest(*QUIET)
    result.assert_outcomes(passed=1)
    help_text = pytester.runpytest("--help").stdout.str()
    assert "--mtr-dyn-urdf" in help_text and "--mtr-dyn-references" in help_text


def test_importing_the_plugin_imports_no_engine() -> None:
    code = (
        "import sys, mtr_dyn.pytest_plugin; "
        "print(sorted(m for m in ('pinocchio', 'mujoco', 'pydrake', 'idyntree', "
        "'mtr_dyn.validation', 'mtr_dyn.pytest_plugin.items') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


@needs_engines
def test_passing_urdf_gives_one_passing_item_per_quantity_and_pair(
    pytester: pytest.Pytester,
) -> None:
    arm = _write(pytester, "arm.urdf", ARM_URDF)
    result = pytester.runpytest("--mtr-dyn-urdf", arm, SAMPLES, *QUIET)
    # One item per quantity and pair; only a derivative an engine cannot give is
    # skipped (iDynTree has none), never one of the dynamics.
    got = result.parseoutcomes()
    assert got["passed"] + got.get("skipped", 0) == len(QUANTITIES) * len(ALL_PAIRS)
    assert got.get("skipped", 0) <= len(DERIVATIVE_QUANTITIES) * len(ALL_PAIRS)
    assert "failed" not in got
    dynamics = pytester.runpytest("--mtr-dyn-urdf", arm, SAMPLES, "-k", "not derivatives", *QUIET)
    n_dynamics = (len(QUANTITIES) - len(DERIVATIVE_QUANTITIES)) * len(ALL_PAIRS)
    dynamics.assert_outcomes(passed=n_dynamics, deselected=len(QUANTITIES) * len(ALL_PAIRS)
                             - n_dynamics)
    ids = pytester.runpytest("--mtr-dyn-urdf", arm, "--collect-only", "-q", *QUIET)
    assert "arm::mass_matrix::mtr_dyn~pinocchio" in ids.stdout.str().splitlines()


@needs_engines
def test_k_selects_the_items_of_one_quantity(pytester: pytest.Pytester) -> None:
    arm = _write(pytester, "arm.urdf", ARM_URDF)
    result = pytester.runpytest("--mtr-dyn-urdf", arm, SAMPLES, "-k", "mass_matrix", *QUIET)
    n = len(ALL_PAIRS)
    result.assert_outcomes(passed=n, deselected=(len(QUANTITIES) - 1) * n)


@needs_engines
@needs_drake_idyntree
def test_inertia_error_fails_with_the_finding_naming_the_body(
    pytester: pytest.Pytester,
) -> None:
    bad = _write(pytester, "bad_arm.urdf", BAD_ARM_URDF)
    # -k takes no "~": "mtr_dyn and drake" is the pair mtr_dyn~drake
    only = "mass_matrix and mtr_dyn and drake"
    result = pytester.runpytest("--mtr-dyn-urdf", bad, SAMPLES, "-k", only, *QUIET)
    # deselected: the other comparisons and bad_arm::model (the tool link is invalid)
    result.assert_outcomes(failed=1, deselected=len(QUANTITIES) * len(ALL_PAIRS))
    (text,) = _failure_texts(result).values()
    assert text.startswith("bad_arm: mass_matrix mtr_dyn~drake: max relative error")
    assert "vote: drake and idyntree differ from the other three: mass_matrix, body 'fore'" in text
    assert "body 'fore': mtr_dyn mass 1 kg" in text and "drake mass 2 kg" in text
    assert "Traceback" not in text and "CheckFailure" not in text


@needs_engines
@needs_drake_idyntree
def test_failures_are_grouped_by_cause(pytester: pytest.Pytester) -> None:
    """The massless tool link with inertia is one cause per engine that reads it
    otherwise (Drake's 1 kg, iDynTree's dropped inertia): one failing item each, at the
    tool's line; every other failed comparison is an xfail naming its cause. The link
    is also the model's own defect: its ``bad_arm::model`` item fails on its own."""
    bad = _write(pytester, "bad_arm.urdf", BAD_ARM_URDF)
    result = pytester.runpytest("--mtr-dyn-urdf", bad, SAMPLES, *QUIET)
    texts = _failure_texts(result)
    model = texts.pop("bad_arm::model")
    assert model.startswith("bad_arm: invalid model: nonpositive_mass on 'tool'")
    assert len(texts) == 2, list(texts)
    line = next(i for i, s in enumerate(BAD_ARM_URDF.splitlines(), 1) if '<link name="tool">' in s)
    heads = sorted(t.split("cause: ", 1)[1].split(" ", 1)[0] for t in texts.values())
    assert heads == ["drake", "idyntree"]
    for text in texts.values():
        assert f"link 'tool' line {line}" in text and "bodies: tool, fore" in text
    outcomes = result.parseoutcomes()
    assert outcomes.get("xfailed", 0) > 0 and outcomes["failed"] == 3
    reports = result.reprec.getreports("pytest_runtest_logreport")  # type: ignore[attr-defined]
    reasons = {str(r.wasxfail) for r in reports if hasattr(r, "wasxfail")}
    assert all(r.startswith("explained by cause ") for r in reasons) and reasons


@needs_engines
@needs_drake_idyntree
def test_x_stops_at_the_first_failing_item(pytester: pytest.Pytester) -> None:
    arm = _write(pytester, "arm.urdf", ARM_URDF)
    bad = _write(pytester, "bad_arm.urdf", BAD_ARM_URDF)
    result = pytester.runpytest("--mtr-dyn-urdf", arm, "--mtr-dyn-urdf", bad, SAMPLES, "-x", *QUIET)
    outcomes = result.parseoutcomes()
    assert outcomes["failed"] == 1
    ran = outcomes["passed"] + outcomes.get("skipped", 0)
    assert ran >= len(QUANTITIES) * len(ALL_PAIRS)  # the whole good arm ran


def test_unreadable_model_is_one_failing_load_item(pytester: pytest.Pytester) -> None:
    broken = _write(pytester, "broken.urdf", "<robot name='broken'><link name=")
    result = pytester.runpytest("--mtr-dyn-urdf", broken, *QUIET)
    result.assert_outcomes(failed=1)
    (nodeid, text), = _failure_texts(result).items()
    assert nodeid == "broken::load"
    assert "broken.urdf" in text and "Traceback" not in text


def test_bad_engine_name_is_a_usage_error(pytester: pytest.Pytester) -> None:
    result = pytester.runpytest_subprocess("--mtr-dyn-urdf", "x.urdf", "--mtr-dyn-engines", "pin")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    assert "unknown engine 'pin'" in result.stderr.str()


def _reference_copy(pytester: pytest.Pytester, robot: str = "panda") -> Path:
    """A reference folder holding a copy of one of the checkout's reference files."""
    import mtr_dyn

    src = Path(mtr_dyn.__file__).resolve().parent.parent / "references" / f"{robot}.json"
    if not src.is_file():
        pytest.skip(f"no {src}: not a source checkout")
    refs = pytester.path / "refs"
    refs.mkdir()
    (refs / src.name).write_text(src.read_text())
    return refs


@needs_engines
def test_unchanged_reference_passes(pytester: pytest.Pytester) -> None:
    refs = _reference_copy(pytester)
    result = pytester.runpytest("--mtr-dyn-references", str(refs), *QUIET)
    result.assert_outcomes(passed=1)


@needs_engines
def test_drifted_reference_fails_with_the_drift_text(pytester: pytest.Pytester) -> None:
    refs = _reference_copy(pytester)
    doc = json.loads((refs / "panda.json").read_text())
    doc["values"]["pinocchio"]["mass_matrix"][0][0][0] *= 1.01  # one stored number, 1 %
    (refs / "panda.json").write_text(json.dumps(doc))
    result = pytester.runpytest("--mtr-dyn-references", str(refs), *QUIET)
    result.assert_outcomes(failed=1)
    (nodeid, text), = _failure_texts(result).items()
    assert nodeid == "refs::panda"
    assert "mass_matrix" in text and "pinocchio" in text and "moved" in text


@needs_engines
@needs_drake_idyntree
def test_junit_xml_has_one_testcase_per_item(pytester: pytest.Pytester) -> None:
    """In a subprocess: the entry point loads the plugin in a fresh interpreter."""
    arm = _write(pytester, "arm.urdf", ARM_URDF)
    bad = _write(pytester, "bad_arm.urdf", BAD_ARM_URDF)
    wheel = _write(pytester, "wheel.urdf", WHEEL_URDF)
    missing = str(pytester.path / "missing.urdf")
    xml_path = pytester.path / "junit.xml"
    args = ["--mtr-dyn-urdf", arm, "--mtr-dyn-urdf", bad, "--mtr-dyn-urdf", missing, SAMPLES]
    result = pytester.runpytest_subprocess(*args, f"--junitxml={xml_path}", *QUIET)
    assert result.ret == pytest.ExitCode.TESTS_FAILED
    cases = ET.parse(xml_path).getroot().findall(".//testcase")
    by_id = {f"{c.get('classname')}.{c.get('name')}": c for c in cases}
    per_robot = len(QUANTITIES) * len(ALL_PAIRS)
    assert len(cases) == 2 * per_robot + 1 + 1  # bad_arm's model item: its tool link
    assert by_id["bad_arm.model"].find("failure") is not None
    assert "arm.mass_matrix.mtr_dyn~pinocchio" in by_id
    # The good arm passes everything (a derivative an engine cannot give is skipped).
    assert not [k for k, c in by_id.items() if k.startswith("arm.") and len(c)
                and (c.find("skipped") is None or "derivatives" not in k)]
    failed = [k for k, c in by_id.items() if c.find("failure") is not None]
    assert "missing.load" in failed
    assert "bad_arm.mass_matrix.mtr_dyn~drake" in failed
    assert all(k.startswith(("bad_arm.", "missing.")) for k in failed)
    message = by_id["bad_arm.mass_matrix.mtr_dyn~drake"].find("failure").get("message")
    assert "body 'fore'" in message

    # Skipped items: Pinocchio and MuJoCo only, a massless rotor (gravity and potential
    # energy zero by construction: not compared, with the reason). Inertia without
    # mass is an invalid model: its one model item fails, the comparisons pass.
    xml2 = pytester.path / "wheel.xml"
    engines = "--mtr-dyn-engines=pinocchio,mujoco"
    result = pytester.runpytest_subprocess(
        "--mtr-dyn-urdf", wheel, engines, SAMPLES, f"--junitxml={xml2}", *QUIET
    )
    assert result.ret == pytest.ExitCode.TESTS_FAILED
    suite = ET.parse(xml2).getroot().find("testsuite")
    assert suite is not None
    pairs = pairs_of(("mtr_dyn", "pinocchio", "mujoco"))
    assert int(suite.get("tests")) == len(QUANTITIES) * len(pairs) + 1
    assert int(suite.get("failures")) == 1
    (model,) = [c for c in suite.findall("testcase") if c.find("failure") is not None]
    assert model.get("name") == "model" and "nonpositive_mass" in model.find("failure").text
    skips = {f"{c.get('classname')}.{c.get('name')}": c.find("skipped")
             for c in suite.findall("testcase")}
    reasons = {k: s.get("message") for k, s in skips.items() if s is not None}
    zero = "not compared: zero by construction: no moving mass"
    dynamics = {k: why for k, why in reasons.items() if "derivatives" not in k}
    # One revolute joint: D is constant, so C q̇ is zero by structure, not compared.
    coriolis = {k: why for k, why in dynamics.items() if ".coriolis." in f".{k}."}
    assert len(coriolis) == len(pairs)
    assert all(why.startswith("not compared: zero by structure: D is constant")
               for why in coriolis.values())
    gravitational = {k: why for k, why in dynamics.items() if k not in coriolis}
    assert set(gravitational.values()) == {zero} and len(gravitational) == 2 * len(pairs)
    # gravity_derivatives: zero by construction too, where the engine gives it.
    for k, why in reasons.items():
        if ".gravity_derivatives." in f".{k}" and why != zero:
            assert "gravity_derivatives" in why or "derivatives" in why, (k, why)


@needs_engines
def test_fixture_returns_the_results(pytester: pytest.Pytester) -> None:
    _write(pytester, "arm.urdf", ARM_URDF)
    pytester.makepyfile(
        test_mine="""
def test_arm(mtr_dyn_check):
    result = mtr_dyn_check(urdf="arm.urdf", samples=2, engines=["pinocchio"])
    assert result.status == "agree" and "<testsuite" in result.to_junit()
    (res,) = result.robots
    assert res.name == "arm" and res.status == "agree"
    assert {c.pair for c in res.comparisons} == {"mtr_dyn~pinocchio"}
"""
    )
    pytester.runpytest(*QUIET).assert_outcomes(passed=1)


def test_plugin_is_registered_by_the_entry_point() -> None:
    from importlib.metadata import entry_points

    (ep,) = [e for e in entry_points(group="pytest11") if e.name == "mtr_dyn"]
    assert ep.value == "mtr_dyn.pytest_plugin"
    assert importlib.util.find_spec(ep.value) is not None


@needs_engines
def test_mjcf_file_gives_items_named_by_its_stem(pytester: pytest.Pytester) -> None:
    import mtr_dyn

    model = Path(mtr_dyn.__file__).parent / "data" / "mjcf" / "spherical_pendulums.xml"
    engines = "--mtr-dyn-engines=pinocchio,mujoco"
    result = pytester.runpytest("--mtr-dyn-mjcf", str(model), engines, SAMPLES, *QUIET)
    outcomes = result.parseoutcomes()
    pairs = pairs_of(("mtr_dyn", "pinocchio", "mujoco"))
    assert outcomes.get("passed", 0) + outcomes.get("skipped", 0) == len(QUANTITIES) * len(pairs)
    assert "failed" not in outcomes
    ids = pytester.runpytest("--mtr-dyn-mjcf", str(model), engines, "--collect-only", "-q")
    assert "spherical_pendulums::mass_matrix::pinocchio~mujoco" in ids.stdout.str()


@needs_engines
def test_an_engine_that_crashes_leaves_its_pairs_out_and_the_session_whole(
    pytester: pytest.Pytester,
) -> None:
    """Drake's SystemExit on a massless welded body (issue 21): the robot's pairs
    without Drake pass, Drake's are skipped with the row's "compared without Drake",
    and the next robot is checked; every robot is checked once, in one run."""
    from helpers import crashing_engines as ce

    from mtr_dyn.pytest_plugin.items import ROBOT_CHECKS

    welded = _write(pytester, "welded.xml", ce.WELDED_MASSLESS_MJCF)
    small = _write(pytester, "small.xml", ce.SMALL_MJCF)
    engines = "--mtr-dyn-engines=mujoco,drake"
    result = pytester.runpytest(
        "--mtr-dyn-mjcf", welded, "--mtr-dyn-mjcf", small, engines, SAMPLES, "-rs", *QUIET
    )
    pairs = pairs_of(("mtr_dyn", "mujoco", "drake"))
    outcomes = result.parseoutcomes()
    assert "failed" not in outcomes and "error" not in outcomes, result.stdout.str()
    assert outcomes["passed"] + outcomes["skipped"] == 2 * len(QUANTITIES) * len(pairs)
    reports = result.reprec.getreports("pytest_runtest_logreport")  # type: ignore[attr-defined]
    calls = [r for r in reports if r.when == "call" or r.skipped]
    welded_drake = [r for r in calls if r.nodeid.startswith("welded::") and "drake" in r.nodeid]
    assert len(welded_drake) == len(QUANTITIES) * 2
    assert all(r.skipped and "compared without Drake" in str(r.longrepr) for r in welded_drake)
    session = result.reprec.getcall("pytest_sessionfinish").session  # type: ignore[attr-defined]
    checks = session.config.stash[ROBOT_CHECKS]
    assert set(checks.results) == {"welded", "small"}
    assert checks.runs == 1
def test_rows_are_named_by_their_models_as_the_check_names_them(
    pytester: pytest.Pytester,
) -> None:
    """Two packages that both ship model.urdf of one robot: the node ids stay the file
    stems (``model``, ``model-2``), and the rows, as in ``mtr-dyn check``, are named by
    folder and stem (their states are seeded by that name); a lone file's row is named
    by its <robot name>."""
    for folder in ("pkg_a", "pkg_b"):
        (pytester.path / folder).mkdir()
        _write(pytester, f"{folder}/model.urdf", ARM_URDF)
    _write(pytester, "wheel_file.urdf", WHEEL_URDF)
    pytester.makeconftest(
        "def pytest_collection_modifyitems(items):\n"
        "    for nodeid, row in dict.fromkeys((i.nodeid.split('::')[0], i.parent.src.name)\n"
        "                                     for i in items):\n"
        "        print('ROW', nodeid, row)\n"
    )
    args = [f"--mtr-dyn-urdf={pytester.path / p}"
            for p in ("pkg_a/model.urdf", "pkg_b/model.urdf", "wheel_file.urdf")]
    result = pytester.runpytest(*args, "--collect-only", "-q", "-s", *QUIET)
    rows = [line.split()[1:] for line in result.stdout.lines if line.startswith("ROW ")]
    assert rows == [["model", "pkg_a/model"], ["model-2", "pkg_b/model"],
                    ["wheel_file", "wheel"]]




@needs_engines
def test_an_invalid_model_is_one_failing_model_item_naming_the_line(
    pytester: pytest.Pytester,
) -> None:
    path = _write(pytester, "bad_rod.urdf", TRIANGLE_URDF)
    engines = "--mtr-dyn-engines=pinocchio,mujoco"
    result = pytester.runpytest("--mtr-dyn-urdf", path, engines, SAMPLES, *QUIET)
    outcomes = result.parseoutcomes()
    pairs = pairs_of(("mtr_dyn", "pinocchio", "mujoco"))
    assert outcomes["failed"] == 1
    assert outcomes["passed"] + outcomes.get("skipped", 0) == len(QUANTITIES) * len(pairs)
    ((nodeid, text),) = _failure_texts(result).items()
    line = next(i for i, ln in enumerate(TRIANGLE_URDF.splitlines(), 1)
                if '<link name="upper">' in ln)
    assert nodeid == "bad_rod::model"
    assert text.startswith("bad_rod: invalid model: inertia_triangle_inequality on 'upper'")
    assert f"({path}:{line})" in text and "Traceback" not in text


# ------------------------------------------------ the README's CI recipe, run --
def _ci_section() -> str:
    from helpers.paths import ROOT

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index("## Use it in your CI")
    return text[start : text.index("\n## ", start + 1)]


def _readme_command(prefix: str, must_hold: str = "") -> list[str]:
    """The README's CI line that starts with ``prefix`` (and holds ``must_hold``), as
    argv without its comment."""
    lines = [
        raw.split(" #", 1)[0].strip()
        for raw in _ci_section().splitlines()
        if raw.startswith(prefix) and must_hold in raw
    ]
    assert lines, f"the README's CI section has no line {prefix!r} ... {must_hold!r}"
    return shlex.split(lines[0])


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """``mtr-dyn ...`` or ``pytest ...`` as a subprocess in ``cwd``, with this
    checkout's mtr_dyn (the plugin comes in through its entry point)."""
    import mtr_dyn

    tool = {"mtr-dyn": [sys.executable, "-m", "mtr_dyn"], "pytest": [sys.executable, "-m",
                                                                     "pytest"]}
    package_root = str(Path(mtr_dyn.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": package_root}
    env.pop("PYTEST_ADDOPTS", None)
    return subprocess.run([*tool[argv[0]], *argv[1:]], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=900)


@needs_engines
def test_the_readme_ci_recipe_end_to_end(tmp_path: Path) -> None:
    """Issue 23: the plugin could not read the files ``references update`` writes. The
    README's own commands, in a fresh project: freeze, verify, pytest passes; an edited
    mass makes the reference item fail naming the robot and the body, in the JUnit."""
    update = _readme_command("mtr-dyn references update")
    verify = _readme_command("mtr-dyn references verify")
    run_pytest = _readme_command("pytest --mtr-dyn-urdf", "--mtr-dyn-references")
    urdf = tmp_path / update[update.index("--urdf") + 1]
    assert urdf.relative_to(tmp_path) == Path(run_pytest[run_pytest.index("--mtr-dyn-urdf")
                                                         + 1])
    urdf.parent.mkdir(parents=True)
    urdf.write_text(ARM_URDF.replace('name="arm"', 'name="my_robot"'))
    junit = tmp_path / next(a for a in run_pytest if a.startswith("--junitxml=")).split("=")[1]

    done = _run(update, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("wrote refs/my_robot.json")
    done = _run(verify, tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    done = _run(run_pytest, tmp_path)
    assert done.returncode == 0, done.stdout[-3000:]
    cases = ET.parse(junit).getroot().findall(".//testcase")
    refs_case = [c for c in cases if c.get("classname") == "refs"]
    assert [c.get("name") for c in refs_case] == ["my_robot"]
    assert refs_case[0].find("failure") is None and len(cases) > 1

    # The forearm 20 % heavier: the reference item fails, naming robot and body.
    text = urdf.read_text()
    assert text.count('<mass value="1.0"/>') == 1
    urdf.write_text(text.replace('<mass value="1.0"/>', '<mass value="1.2"/>'))
    assert _run(verify, tmp_path).returncode == 1
    done = _run(run_pytest, tmp_path)
    assert done.returncode == pytest.ExitCode.TESTS_FAILED, done.stdout[-3000:]
    cases = ET.parse(junit).getroot().findall(".//testcase")
    failed = {f"{c.get('classname')}::{c.get('name')}": c.find("failure") for c in cases
              if c.find("failure") is not None}
    assert list(failed) == ["refs::my_robot"]  # the engines still agree on the new arm
    failure = failed["refs::my_robot"]
    message = f"{failure.get('message')}\n{failure.text}"
    assert "my_robot" in message and "fore" in message and "mass" in message
    assert "refs::my_robot" in done.stdout and "FAILED" in done.stdout
