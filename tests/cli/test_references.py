"""``mtr-dyn references``: broken reference files, unknown robots, the default folder
and the help text (issue 10, items 5, 6 and 13).

Exit codes of ``references verify``: 0 nothing moved; 1 a value moved, a URDF changed,
or a reference file is damaged or does not match its robot; 2 bad input (an unknown
--robot, no reference files, no folder found, a file that is not a reference at all).
"""

from __future__ import annotations

import copy
import json
import shutil
from pathlib import Path
from typing import Any

import pytest
from helpers.paths import ROOT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mtr_dyn.cli.commands import main
from mtr_dyn.validation.references import dirs as reference_dirs
from mtr_dyn.validation.references import frozen as refs

REF_DIR = ROOT / "references"
SMALL = "double_pendulum_continuous"


def _doc(name: str = "ur5") -> dict[str, Any]:
    return json.loads((REF_DIR / f"{name}.json").read_text(encoding="utf-8"))


def _set(doc: Any, key: str, value: Any) -> Any:
    """``doc`` with the dotted ``key`` set to ``value`` (or deleted for ``...``)."""
    doc = copy.deepcopy(doc)
    *parents, last = key.split(".")
    node = doc
    for k in parents:
        node = node[int(k)] if isinstance(node, list) else node[k]
    if isinstance(node, list):
        last = int(last)
    if value is ...:
        del node[last]
    else:
        node[last] = value
    return doc


def _verify(capsys, *args: str) -> tuple[int, str, str]:
    code = main(["references", "verify", *args])
    out, err = capsys.readouterr()
    return code, out, err


def _fail_lines(out: str) -> list[str]:
    return [line for line in out.splitlines() if line.startswith("FAIL")]


# Damaged reference files: (id, mutation of ur5.json, key path named, exit code).
_UR5 = _doc("ur5")
DAMAGED = [
    ("values-missing", _set(_UR5, "values", ...), "values", 1),
    ("values-string", _set(_UR5, "values", "x"), "values", 1),
    ("engine-missing", _set(_UR5, "values.mujoco", ...), "values.mujoco", 1),
    ("engine-extra", _set(_UR5, "values.drake", {}), "values.drake", 1),
    ("quantity-missing", _set(_UR5, "values.mujoco.gravity", ...), "values.mujoco.gravity", 1),
    ("mass-matrix-shape", _set(_UR5, "values.pinocchio.mass_matrix", [[1.0]]),
     "values.pinocchio.mass_matrix", 1),
    ("jacobian-strings", _set(_UR5, "values.pinocchio.jacobian", [["a"]]),
     "values.pinocchio.jacobian", 1),
    ("gravity-nan", _set(_UR5, "values.mujoco.gravity.1.2", float("nan")),
     "values.mujoco.gravity: entry [1, 2] is nan, expected a finite number", 1),
    ("gravity-inf", _set(_UR5, "values.mujoco.gravity.0.0", float("inf")),
     "values.mujoco.gravity: entry [0, 0] is inf", 1),
    ("gravity-huge-int", _set(_UR5, "values.mujoco.gravity.0.0", 10**400),
     "values.mujoco.gravity", 1),
    ("q-string", _set(_UR5, "states.q", "x"), "states.q", 1),
    ("q-ragged", _set(_UR5, "states.q.1", [0.0]), "states.q", 1),
    ("q-bool", _set(_UR5, "states.q.1.0", True), "states.q", 1),
    ("v-missing", _set(_UR5, "states.v", ...), "states.v", 1),
    ("v-fewer-states", _set(_UR5, "states.v", _UR5["states"]["v"][:2]), "states.v", 1),
    ("nq-string", _set(_UR5, "layout.nq", "6"), "layout.nq", 1),
    ("nq-not-robot", _set(_set(_UR5, "layout.nq", 7), "states.q",
                          [row + [0.0] for row in _UR5["states"]["q"]]), "layout.nq", 1),
    ("links-fewer", _set(_UR5, "layout.jacobian_links", _UR5["layout"]["jacobian_links"][:-1]),
     "values.pinocchio.jacobian", 1),
    ("floating-base-flipped", _set(_UR5, "layout.floating_base", True),
     "layout.floating_base", 1),
    ("floating-base-string", _set(_UR5, "layout.floating_base", "no"),
     "layout.floating_base", 1),
    ("provenance-null", _set(_UR5, "provenance", None), "provenance", 1),
    ("sha-short", _set(_UR5, "provenance.urdf_sha256", "abc"), "provenance.urdf_sha256", 1),
    ("robot-number", _set(_UR5, "robot", 5), "robot", 1),
    # Not reference files at all: exit 2.
    ("top-level-list", [_UR5], "the top level is a list", 2),
    ("top-level-null", None, "the top level is null", 2),
    ("format-missing", _set(_UR5, "format", ...), "format", 2),
    # Formats 2 and 3 are the references of any model (test_user.py); 4 is unknown.
    ("format-4", _set(_UR5, "format", 4), "format", 2),
]


@pytest.mark.parametrize(
    ("doc", "key", "code"), [d[1:] for d in DAMAGED], ids=[d[0] for d in DAMAGED]
)
def test_a_damaged_file_is_one_fail_line(tmp_path, capsys, doc, key, code):
    """No traceback: one FAIL line naming the file and the key path, and its exit code
    (only the structure is read, so this needs no engine)."""
    (tmp_path / "ur5.json").write_text(json.dumps(doc), encoding="utf-8")
    got, out, err = _verify(capsys, "--dir", str(tmp_path))
    fails = _fail_lines(out)
    assert got == code, out + err
    assert len(fails) == 1, out
    assert "ur5.json" in fails[0] and key in fails[0], fails[0]
    assert "Traceback" not in err


@pytest.mark.parametrize("text", ["{", "", "\xff\xfe", "[" * 100_000], ids=["truncated", "empty",
                                                                         "not-utf8", "deep"])
def test_a_file_that_is_not_json_is_exit_2(tmp_path, capsys, text):
    (tmp_path / "ur5.json").write_bytes(text.encode("latin-1"))
    code, out, err = _verify(capsys, "--dir", str(tmp_path))
    assert code == 2, out + err
    (fail,) = _fail_lines(out)
    assert "ur5.json" in fail and "not" in fail


def test_the_file_must_be_named_after_its_robot(tmp_path, capsys):
    """ur5's values stored as panda.json passed as "ok ur5"."""
    (tmp_path / "panda.json").write_text(json.dumps(_UR5), encoding="utf-8")
    code, out, _ = _verify(capsys, "--dir", str(tmp_path))
    (fail,) = _fail_lines(out)
    assert code == 1
    assert "panda.json" in fail and "'ur5'" in fail and "robot" in fail
    assert "ok" not in out.split()


def test_load_reference_names_file_key_and_expectation(tmp_path):
    path = tmp_path / "ur5.json"
    path.write_text(json.dumps(_set(_UR5, "values.pinocchio.mass_matrix", [[1.0]])))
    with pytest.raises(refs.ReferenceFileError) as info:
        refs.load_reference(path)
    err = info.value
    assert err.file == str(path) and err.key == "values.pinocchio.mass_matrix"
    assert "expected (4, 6, 6)" in str(err)


def test_the_committed_files_are_well_formed():
    for path in sorted(REF_DIR.glob("*.json")):
        refs.load_reference(path)


# ------------------------------------------------------------ needs the engines --
@pytest.mark.engines
def test_verify_goes_on_after_a_broken_file(tmp_path, capsys):
    shutil.copy(REF_DIR / f"{SMALL}.json", tmp_path)
    (tmp_path / "a_list.json").write_text("[]")
    (tmp_path / "ur5.json").write_text(json.dumps(_set(_UR5, "values", "x")))
    code, out, _ = _verify(capsys, "--dir", str(tmp_path))
    assert code == 2  # the worst of the files: a_list.json is not a reference
    assert f"ok   {SMALL}" in out
    assert len(_fail_lines(out)) == 2
    assert "3 reference files" in out and "2 with problems" in out


@pytest.mark.engines
def test_layout_is_checked_against_the_robot(tmp_path, capsys):
    """A flipped base that the stored URDF accepts (solo12 fixed: nq 12, not 19)."""
    doc = _set(_doc("solo12"), "layout.floating_base", False)
    (tmp_path / "solo12.json").write_text(json.dumps(doc))
    code, out, _ = _verify(capsys, "--dir", str(tmp_path))
    (fail,) = _fail_lines(out)
    assert code == 1
    assert "solo12.json" in fail and "layout.floating_base" in fail


@pytest.mark.engines
def test_counts_are_checked_against_the_robot(tmp_path):
    """nq = 7 with q of 7 columns is well formed, but ur5 has nq = 6."""
    doc = _set(_set(_UR5, "layout.nq", 7), "states.q", [r + [0.0] for r in _UR5["states"]["q"]])
    (tmp_path / "ur5.json").write_text(json.dumps(doc))
    with pytest.raises(refs.ReferenceFileError, match=r"layout\.nq: the file stores 7.* has 6"):
        refs.check_ours_against(tmp_path)


@pytest.mark.engines
def test_verify_an_unknown_robot_is_bad_input(capsys):
    code, out, err = _verify(capsys, "--dir", str(REF_DIR), "--robot", "nope")
    assert code == 2
    assert "with changes" not in out and "with problems" not in out
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "'nope'" in lines[0] and "ur5" in lines[0], err


@pytest.mark.engines
def test_verify_suggests_a_close_name(capsys):
    code, _, err = _verify(capsys, "--dir", str(REF_DIR), "--robot", "Panda")
    assert code == 2 and "did you mean 'panda'?" in err, err


@pytest.mark.engines
def test_verify_a_robot_without_a_file_says_how_to_make_one(tmp_path, capsys):
    shutil.copy(REF_DIR / f"{SMALL}.json", tmp_path)
    code, _, err = _verify(capsys, "--dir", str(tmp_path), "--robot", "ur5")
    assert code == 2 and SMALL in err and "references update" in err and "--robot ur5" in err


@pytest.mark.engines
def test_verify_a_robot_once(capsys):
    code, out, _ = _verify(capsys, "--dir", str(REF_DIR), "--robot", SMALL, "--robot", SMALL)
    assert code == 0 and out.count(f"ok   {SMALL}") == 1


@pytest.mark.engines
def test_update_an_unknown_robot_is_bad_input(tmp_path, capsys):
    code = main(["references", "update", "--dir", str(tmp_path), "--robot", "pandaa"])
    _, err = capsys.readouterr()
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "'pandaa'" in lines[0] and "did you mean 'panda'" in lines[0]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.engines
def test_update_into_a_missing_folder_fails_before_computing(tmp_path, capsys, monkeypatch):
    def never(*_a, **_k):
        raise AssertionError("computed before the folder was checked")

    monkeypatch.setattr(refs, "build_reference", never)
    target = tmp_path / "no" / "such"
    code = main(["references", "update", "--dir", str(target), "--robot", SMALL])
    _, err = capsys.readouterr()
    assert code == 2 and str(target.parent) in err
    assert not (tmp_path / "no").exists()


def test_verify_an_empty_folder_says_what_to_do(tmp_path, capsys):
    code, out, err = _verify(capsys, "--dir", str(tmp_path))
    assert code == 2
    assert str(tmp_path) in err and "references update --dir" in err


def test_verify_a_missing_folder_is_bad_input(tmp_path, capsys):
    code, _, err = _verify(capsys, "--dir", str(tmp_path / "nope"))
    assert code == 2 and "does not exist" in err


# ------------------------------------------------------------ the default folder --
def _site_packages(tmp_path: Path) -> Path:
    """A package laid out as a non-editable install leaves it."""
    pkg = tmp_path / "venv" / "lib" / "python3.11" / "site-packages" / "mtr_dyn"
    pkg.mkdir(parents=True)
    return pkg


def _checkout(tmp_path: Path, name: str = "mtr_dyn") -> Path:
    root = tmp_path / "checkout"
    (root / "mtr_dyn").mkdir(parents=True)
    (root / "references").mkdir()
    (root / "pyproject.toml").write_text(f'[project]\nname = "{name}"\nversion = "0"\n')
    return root


def test_installed_package_has_no_default_folder(tmp_path):
    cwd = tmp_path / "work"
    cwd.mkdir()
    with pytest.raises(refs.ReferenceFileError, match="pass --dir DIR"):
        refs.find_references_dir(cwd=cwd, package_dir=_site_packages(tmp_path))


def test_site_packages_is_never_the_default(tmp_path):
    """Even with a pyproject.toml and a references/ folder beside the package."""
    pkg = _site_packages(tmp_path)
    (pkg.parent / "pyproject.toml").write_text('[project]\nname = "mtr_dyn"\n')
    (pkg.parent / "references").mkdir()
    shutil.copy(REF_DIR / f"{SMALL}.json", pkg.parent / "references")
    with pytest.raises(refs.ReferenceFileError, match="no references folder found"):
        refs.find_references_dir(cwd=pkg.parent, package_dir=pkg)


def test_the_current_folder_comes_first(tmp_path):
    cwd = tmp_path / "work"
    (cwd / "references").mkdir(parents=True)
    shutil.copy(REF_DIR / f"{SMALL}.json", cwd / "references")
    root = _checkout(tmp_path)
    assert refs.find_references_dir(cwd=cwd, package_dir=root / "mtr_dyn") == cwd / "references"


def test_a_references_folder_without_reference_files_is_skipped(tmp_path):
    cwd = tmp_path / "work"
    (cwd / "references").mkdir(parents=True)
    (cwd / "references" / "other.json").write_text('{"something": "else"}')
    root = _checkout(tmp_path)
    got = refs.find_references_dir(cwd=cwd, package_dir=root / "mtr_dyn")
    assert got == root / "references"


def test_the_checkout_must_name_mtr_dyn(tmp_path):
    root = _checkout(tmp_path, name="other_project")
    with pytest.raises(refs.ReferenceFileError):
        refs.find_references_dir(cwd=tmp_path, package_dir=root / "mtr_dyn")


def test_this_checkout_is_found():
    assert refs.find_references_dir(cwd=Path("/")) == REF_DIR


def test_cli_installed_without_dir(tmp_path, capsys, monkeypatch):
    """The CLI's default no longer comes from the package's location: an installed
    package run outside a checkout asks for --dir, and update writes nothing."""
    pkg = _site_packages(tmp_path)
    monkeypatch.setattr(reference_dirs, "_package_dir", lambda: pkg)
    monkeypatch.chdir(tmp_path)
    for action in ("verify", "update"):
        code = main(["references", action, "--robot", SMALL])
        out, err = capsys.readouterr()
        assert code == 2, out + err
        assert err.count("\n") == 1 and "pass --dir DIR" in err
    assert [p.name for p in pkg.parent.iterdir()] == ["mtr_dyn"]


@pytest.mark.engines
def test_cli_installed_finds_the_current_folder(tmp_path, capsys, monkeypatch):
    pkg = _site_packages(tmp_path)
    (tmp_path / "references").mkdir()
    shutil.copy(REF_DIR / f"{SMALL}.json", tmp_path / "references")
    monkeypatch.setattr(reference_dirs, "_package_dir", lambda: pkg)
    monkeypatch.chdir(tmp_path)
    code, out, _ = _verify(capsys)
    assert code == 0
    assert f"in {tmp_path / 'references'}" in out


# ------------------------------------------------------------------ --help --
def test_help_explains_the_actions(capsys):
    assert main(["references", "--help"]) == 0
    text = capsys.readouterr().out
    for needle in ("verify", "update", "exit codes", "--dir", "./references", "site-packages",
                   f"{refs.ENGINE_RTOL:.0e}"):
        assert needle in text, needle
    for code in ("0 ", "1 ", "2 "):
        assert f"\n  {code}" in text, code
    assert "``" not in text and "`" not in text


# ------------------------------------------------------------ any damage at all --
def _container_paths(node: Any, prefix: str = "") -> list[str]:
    """Dotted paths of every key, and of the first item of every list (arrays are
    stood for by their first row, so that the draw is not all array entries)."""
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node[:1])
    for k, child in items:
        path = f"{prefix}.{k}" if prefix else str(k)
        out.append(path)
        if isinstance(child, (dict, list)):
            out += _container_paths(child, path)
    return out


_SMALL_DOC = _doc(SMALL)
_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=3), inner,
                                                                max_size=3),
    max_leaves=6,
)


@pytest.mark.engines
@settings(max_examples=40, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(_container_paths(_SMALL_DOC)), value=_JSON | st.just(...))
def test_any_damage_is_a_fail_line_or_harmless(key, value):
    """One node of a real file replaced by any JSON value (or deleted): verify prints
    lines and returns 0, 1 or 2; it never raises."""
    import contextlib
    import io
    import tempfile

    doc = _set(_SMALL_DOC, key, value)
    with tempfile.TemporaryDirectory() as d:
        Path(d, f"{SMALL}.json").write_text(json.dumps(doc), encoding="utf-8")
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            code = refs.verify(d)
    assert code in (0, 1, 2)
    assert ("FAIL" in buf.getvalue()) == (code != 0), buf.getvalue()


# ------------------------------------------------------ issue 23: the CLI's face --
#: A two-link arm of the user's (a URDF written here, by hand): its robot is 'arm'.
ARM_URDF = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 0.2"/><mass value="2.0"/>
    <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.004"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.1 0 0.15"/><mass value="1.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.003"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
</robot>
"""


def _arm(folder: Path, name: str = "arm", file: str | None = None) -> Path:
    path = folder / (file or f"{name}.urdf")
    path.write_text(ARM_URDF.replace('name="arm"', f'name="{name}"'), encoding="utf-8")
    return path


def _update(
    capsys, folder: Path, *models: str, extra: tuple[str, ...] = ()
) -> tuple[int, str, str]:
    capsys.readouterr()
    args = ["references", "update", "--dir", str(folder / "refs"), *extra]
    for m in models:
        args += ["--mjcf" if m.endswith(".xml") else "--urdf", m]
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.engines
def test_verify_json_dash_writes_only_json_to_stdout(tmp_path, capsys):
    """Issue 23: ``--json -`` mixed the text lines into stdout; now stdout parses as the
    report and the text lines go to stderr."""
    arm = _arm(tmp_path)
    assert _update(capsys, tmp_path, str(arm))[0] == 0
    code, out, err = _verify(capsys, "--dir", str(tmp_path / "refs"), "--json", "-")
    assert code == 0
    assert json.loads(out)["robots"] == ["arm"]
    assert "ok   arm" in err and "reference files verified" in err


@pytest.mark.parametrize("text", ["inf", "-inf", "nan", "0", "-1e-9", "1", "2", "x", ""])
def test_a_bad_rtol_is_refused_by_the_parser(tmp_path, capsys, text):
    """Issue 23: ``--rtol inf`` was accepted (every value within it); finite, in (0, 1)."""
    code, out, err = _verify(capsys, "--dir", str(tmp_path), f"--rtol={text}")
    assert code == 2 and out == ""
    last = err.strip().splitlines()[-1]  # after the usage, one error line
    assert last.startswith("mtr-dyn references verify: error: argument --rtol: ")
    assert "a finite number in (0, 1)" in last or "is not a number" in last


def test_a_good_rtol_is_parsed():
    from mtr_dyn.cli.references import relative_tolerance

    assert relative_tolerance("1e-9") == 1e-9
    assert relative_tolerance("0.5") == 0.5


def test_each_action_has_its_own_help(capsys):
    """Issue 23: ``update --help`` and ``verify --help`` printed the generic help."""
    assert main(["references", "verify", "--help"]) == 0
    verify = capsys.readouterr().out
    assert main(["references", "update", "--help"]) == 0
    update = capsys.readouterr().out
    assert main(["references", "--help"]) == 0
    general = capsys.readouterr().out
    assert len({verify, update, general}) == 3
    assert verify.startswith("usage: mtr-dyn references verify")
    assert update.startswith("usage: mtr-dyn references update")
    for needle in ("--rtol", "--json", "exit codes", "stdout", "stderr"):
        assert needle in verify, needle
    for needle in ("--urdf", "--mjcf", "--force", "--name", "--srdf", "exit codes",
                   "leaf links"):
        assert needle in update, needle
    assert "--urdf" not in verify and "--rtol" not in update
    for text in (verify, update):
        for code in ("0 ", "1 ", "2 "):
            assert f"\n  {code}" in text, code


@pytest.mark.engines
def test_repeated_urdf_freezes_every_model(tmp_path, capsys):
    """Issue 23: ``update --urdf a --urdf b`` kept only the last; each is frozen now,
    one report each."""
    a, b = _arm(tmp_path, "left"), _arm(tmp_path, "right")
    code, out, _ = _update(capsys, tmp_path, str(a), str(b))
    assert code == 0
    refs_dir = tmp_path / "refs"
    assert sorted(p.name for p in refs_dir.iterdir()) == ["left.json", "right.json"]
    assert [line.split()[0] for line in out.splitlines()] == ["wrote", "wrote"]
    for name in ("left", "right"):
        assert json.loads((refs_dir / f"{name}.json").read_text())["robot"] == name
    code, out, _ = _update(capsys, tmp_path, str(a), str(b))
    assert code == 0 and out.split() == [
        "unchanged", str(refs_dir / "left.json"), "unchanged", str(refs_dir / "right.json")
    ]


@pytest.mark.engines
def test_repeated_models_exit_the_worst_and_go_on(tmp_path, capsys):
    """A model that cannot be read is one error line; the others are still frozen."""
    good = _arm(tmp_path, "good")
    missing = tmp_path / "missing.urdf"
    code, out, err = _update(capsys, tmp_path, str(missing), str(good))
    assert code == 2
    assert "missing.urdf" in err and out.startswith("wrote")
    assert (tmp_path / "refs" / "good.json").is_file()


@pytest.mark.engines
def test_two_models_of_one_robot_are_refused_naming_both(tmp_path, capsys):
    first, second = _arm(tmp_path, "arm", "a.urdf"), _arm(tmp_path, "arm", "b.urdf")
    code, out, err = _update(capsys, tmp_path, str(first), str(second))
    assert code == 2 and out.startswith("wrote")
    assert "b.urdf" in err and "a.urdf" in err and "--name" in err


def test_name_with_several_models_is_bad_usage(tmp_path, capsys):
    a, b = _arm(tmp_path, "left"), _arm(tmp_path, "right")
    code, out, err = _update(capsys, tmp_path, str(a), str(b), extra=("--name", "x"))
    assert code == 2 and out == ""
    assert "--name names one model file; 2 were given" in err
    assert not (tmp_path / "refs").exists()


@pytest.mark.engines
def test_two_files_of_one_robot_name_both_files(tmp_path, capsys):
    """Issue 23: two files of one robot printed "FAIL arm" without naming the file."""
    arm = _arm(tmp_path)
    assert _update(capsys, tmp_path, str(arm))[0] == 0
    refs_dir = tmp_path / "refs"
    shutil.copy(refs_dir / "arm.json", refs_dir / "arm_copy.json")
    code, out, _ = _verify(capsys, "--dir", str(refs_dir))
    assert code == 2
    (line,) = [x for x in _fail_lines(out) if "arm_copy.json" in x]
    assert str(refs_dir / "arm.json") in line and "'arm'" in line


def test_robot_with_model_files_is_bad_usage(tmp_path, capsys):
    """``--robot`` (the standard robots) beside ``--urdf`` was silently ignored."""
    arm = _arm(tmp_path)
    code, out, err = _update(capsys, tmp_path, str(arm), extra=("--robot", "ur5"))
    assert code == 2 and out == "" and "--robot" in err
    assert not (tmp_path / "refs").exists()


def test_an_empty_json_path_is_bad_input(tmp_path, capsys):
    code, out, err = _verify(capsys, "--dir", str(tmp_path), "--json", " ")
    assert code == 2 and out == "" and "--json: empty path" in err


def test_files_of_any_model_are_told_by_a_format_of_2_or_later(tmp_path):
    """A folder with a format-2 file (or the coming 3) goes to the drift report."""
    from mtr_dyn.cli.references import holds_user_references

    for fmt, expected in ((1, False), (True, False), ("2", False), (2, True), (3, True)):
        (tmp_path / "a.json").write_text(json.dumps({"format": fmt}))
        assert holds_user_references(tmp_path) is expected, fmt
