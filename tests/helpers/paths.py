"""Where the tests' files are, whatever folder a test module sits in."""

from __future__ import annotations

from pathlib import Path

#: The tests/ folder (data/ and artifacts/ live here).
TESTS = Path(__file__).resolve().parents[1]
#: The repository root (README.md, references/, benchmarks/, examples/).
ROOT = TESTS.parent
