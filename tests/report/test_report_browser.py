"""The report as a user sees it: opened from disk in headless Chromium.

Checks the DOM after scripts ran (summary table, the disagreement, the finding text,
a ``<script>`` in a name shown as text and never run) and saves a screenshot to
``tests/artifacts/report.png``. Without /usr/bin/chromium the test is skipped with the
reason, except under ``CI=true``, where CI's script installs the package.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from helpers.paths import TESTS
from helpers.small_report import LINK_NAME, ROBOT_NAME, small_report_doc

CHROMIUM = "/usr/bin/chromium"
ARTIFACTS = TESTS / "artifacts"
ON_CI = os.environ.get("CI", "").lower() == "true"
TIMEOUT_S = 120

pytestmark = [pytest.mark.browser, pytest.mark.engines]


def _chromium() -> str:
    if Path(CHROMIUM).is_file() and os.access(CHROMIUM, os.X_OK):
        return CHROMIUM
    reason = f"{CHROMIUM} not found: install Debian's chromium package to run this test"
    if ON_CI:
        pytest.fail(f"CI=true but {reason}", pytrace=False)
    pytest.skip(reason)


def _run(browser: str, profile: Path, *args: str) -> subprocess.CompletedProcess[str]:
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={profile}",
    ]
    return subprocess.run(
        [browser, *flags, *args], capture_output=True, text=True, timeout=TIMEOUT_S, check=True
    )


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    from mtr_dyn.report import write_report

    browser = _chromium()
    tmp = tmp_path_factory.mktemp("browser")
    with pytest.MonkeyPatch.context() as mp:
        doc = small_report_doc(tmp, mp)
    index = write_report(doc, tmp / "report")
    url = index.absolute().as_uri()  # the public name: a link through .mtr_dyn-current
    dom = _run(browser, tmp / "profile-dom", "--dump-dom", url).stdout
    ARTIFACTS.mkdir(exist_ok=True)
    shot = tmp / "report.png"
    _run(browser, tmp / "profile-shot", f"--screenshot={shot}", "--window-size=1400,3000", url)
    shutil.copy(shot, ARTIFACTS / "report.png")
    return dom


def test_summary_table_is_there(page):
    assert 'id="summary-table"' in page
    assert page.count('class="row-') == 3


def test_disagreement_and_finding_are_shown(page):
    assert re.search(r'<section class="robot robot-disagree" id="robot-1">', page)
    assert "a body's model differs between engines" in page or "a body&#39;s" in page
    assert "MuJoCo refused the URDF" in page
    assert "mass_matrix (mtr_dyn~mujoco" in page


def test_injected_script_is_text_and_never_ran(page):
    title = re.search(r"<title>(.*?)</title>", page, re.S).group(1)
    assert "PWNED" not in title
    # The DOM serialiser writes text nodes escaped: the name is text, not an element.
    assert "&lt;script&gt;document.title='PWNED'&lt;/script&gt;" in page
    assert "<script>document.title" not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert LINK_NAME not in page and ROBOT_NAME not in page


def test_screenshot_saved(page):
    shot = ARTIFACTS / "report.png"
    assert shot.is_file() and shot.stat().st_size > 10_000
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
