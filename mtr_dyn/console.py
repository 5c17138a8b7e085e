"""What the command line prints: one line per robot, the counts of a run, the
progress bar on a terminal, and a Ctrl-C message that says only what is true."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from .validation.results import PAIRS, QUANTITIES, STATUSES


def summary_line(r: dict[str, Any]) -> str:
    """One line per robot: status, worst relative error per pair, what was not compared.

    A pair shows ``(k/9)`` when only k of the 9 quantities were compared, and ``–``
    when none was: a worst error over nothing is not 0.
    """
    worst: dict[str, float] = {}
    count: dict[str, int] = {}
    for c in r["comparisons"]:
        worst[c["pair"]] = max(worst.get(c["pair"], 0.0), c["max_rel"])
        count[c["pair"]] = count.get(c["pair"], 0) + 1
    parts = []
    if r["status"] != "error" or r["comparisons"]:
        for p in PAIRS:
            n = count.get(p, 0)
            if not n:
                parts.append(f"{p}=–")
                continue
            frac = "" if n == len(QUANTITIES) else f"({n}/{len(QUANTITIES)})"
            parts.append(f"{p}={worst[p]:.1e}{frac}")
    # One line per robot: engine messages may span lines.
    tail = "  " + " ".join(str(r["error"]).split()) if r.get("error") else ""
    failed = sorted({c["quantity"] for c in r["comparisons"] if not c["passed"]})
    if failed:
        tail += "  failed: " + ",".join(failed)
    # Pairs with an engine missing already show "–"; list what two engines had but
    # could not be compared (non-finite, zero by construction).
    skipped = sorted(
        {n["quantity"] for n in r.get("not_compared", []) if "gave no values" not in n["reason"]}
    )
    if skipped and r["status"] != "vacuous" and r["comparisons"]:
        tail += "  not compared: " + ",".join(skipped)
    return f"{r['name']:28s} {r['status']:9s} {'  '.join(parts)}{tail}".rstrip()


def counts_text(doc: dict[str, Any]) -> str:
    counts = {s: sum(r["status"] == s for r in doc["robots"]) for s in STATUSES}
    return ", ".join(f"{n} {s}" for s, n in counts.items() if n or s != "vacuous")


def reporter(total: int, stream: Any) -> tuple[Callable[[dict[str, Any]], None], Callable]:
    """Prints one summary line per robot as it finishes; a tqdm bar on a terminal."""
    bar = None
    if sys.stderr.isatty():
        try:
            from tqdm import tqdm

            bar = tqdm(total=total, file=sys.stderr, unit="robot", leave=False)
        except ImportError:
            bar = None

    def step(row: dict[str, Any]) -> None:
        line = summary_line(row)
        if bar is not None and stream is sys.stderr:
            bar.write(line, file=sys.stderr)
        else:
            print(line, file=stream, flush=True)
        if bar is not None:
            bar.set_postfix_str(row["name"][:30])
            bar.update(1)

    return step, (bar.close if bar is not None else (lambda: None))


class WrittenOutputs:
    """What this run has written, for a Ctrl-C message that says only what is true."""

    def __init__(self) -> None:
        self.paths: list[str] = []
        self.writing: str | None = None  # an output being replaced (atomically)

    def message(self) -> str:
        head = "mtr-dyn: interrupted; "
        if self.writing:
            return head + (
                f"{self.writing} is either the previous one or the complete new one "
                "(each output is replaced atomically)"
            )
        if not self.paths:
            return head + "nothing was written (files of earlier runs are unchanged)"
        return head + "complete files written: " + ", ".join(self.paths)
