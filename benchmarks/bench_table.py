"""The unified benchmark table: strongest peer per row, ratios, text and markdown.

Pure functions over rows (no timing, no engines), so that they can be unit tested.
A row is ``{"quantity", "robot", "nv", "B", "times": {label: µs per state or None}}``.
Labels: ``ours``, ``ours N thr`` (our ``threads=N``), and the peers (``native``,
``pin loop``, ``rneaInParallel 1 thr``, ``abaInParallel 2 thr``, ``MuJoCo loop``, ...).
A label ending in ``N thr`` ran on N threads; any other ran on one.
"""

from __future__ import annotations

import math
import re

import numpy as np

OURS = "ours"
#: A label with this prefix is reported (results.json, the native table) but is no
#: peer: e.g. crba's upper triangle alone, less than the full D that ours returns.
INFO = "info: "
_THREADS = re.compile(r"\s(\d+) thr$")
#: Peer columns of the table, in order (the InParallel ones are matched by prefix).
PEER_COLUMNS = ("native", "pin loop", "MuJoCo loop")


def threads_of(label: str) -> int:
    """Threads a label ran on: ``N`` for ``'... N thr'``, else 1."""
    m = _THREADS.search(label)
    return int(m.group(1)) if m else 1


def ours_label(threads: int) -> str:
    """The label of our run on ``threads`` threads (``ours`` for one)."""
    return OURS if threads == 1 else f"{OURS} {threads} thr"


def is_ours(label: str) -> bool:
    return label == OURS or label.startswith(OURS + " ")


def strongest(times: dict[str, float | None], max_threads: int) -> tuple[str, float] | None:
    """The fastest peer (not ours) on at most ``max_threads`` threads: (label, µs)."""
    peers = [
        (t, label)
        for label, t in times.items()
        if t is not None and not is_ours(label) and not label.startswith(INFO)
        and threads_of(label) <= max_threads
    ]
    if not peers:
        return None
    t, label = min(peers)
    return label, t


def ratio(a: float | None, b: float | None) -> float | None:
    """``a / b``, or None if either is missing."""
    if a is None or b is None or b <= 0:
        return None
    return a / b


def summarize(row: dict, threads: int) -> dict:
    """The derived figures of one row on 1 and on ``threads`` threads.

    ``ratio_1``: ours (1 thread) over the strongest single-threaded peer;
    ``ratio_n``: ours on ``threads`` threads over the strongest peer on at most that
    many threads (a single-threaded peer still counts on more cores).
    """
    times = row["times"]
    best1 = strongest(times, 1)
    bestn = strongest(times, threads)
    ours1 = times.get(OURS)
    oursn = times.get(ours_label(threads))
    return {
        "strongest_1": best1,
        "ratio_1": ratio(ours1, best1[1] if best1 else None),
        "strongest_n": bestn,
        "ratio_n": ratio(oursn, bestn[1] if bestn else None),
    }


def in_parallel(times: dict[str, float | None], threads: int) -> float | None:
    """The ``*InParallel`` peer's time on ``threads`` threads, if measured."""
    for label, t in times.items():
        if "InParallel" in label and threads_of(label) == threads:
            return t
    return None


def fmt_us(x: float | None) -> str:
    """µs with about three significant digits; '–' when not measured."""
    if x is None or not math.isfinite(x):
        return "–"
    if x < 10:
        return f"{x:.2f}"
    if x < 1000:
        return f"{x:.1f}"
    return f"{x:.0f}"


def fmt_ratio(x: float | None) -> str:
    return "–" if x is None else f"{x:.2f}"


def header(threads: int) -> list[str]:
    n = f"{threads} thr"
    return [
        "quantity", "robot", "B", "ours µs", f"ours {n}", "native", "pin loop",
        "InParallel 1 thr", f"InParallel {n}", "MuJoCo loop", "strongest, 1 thr", "µs",
        "ours/it", f"strongest, ≤ {n}", "µs", f"ours {n}/it",
    ]  # fmt: skip


def cells(row: dict, threads: int) -> list[str]:
    """One table line of a row."""
    times = row["times"]
    s = summarize(row, threads)
    best1, bestn = s["strongest_1"], s["strongest_n"]
    return [
        row["quantity"], row["robot"], str(row["B"]),
        fmt_us(times.get(OURS)) + ("*" if row.get("ours_states") else ""),
        fmt_us(times.get(ours_label(threads))),
        *(fmt_us(times.get(c)) for c in PEER_COLUMNS[:2]),
        fmt_us(in_parallel(times, 1)), fmt_us(in_parallel(times, threads)),
        fmt_us(times.get(PEER_COLUMNS[2])),
        best1[0] if best1 else "–", fmt_us(best1[1] if best1 else None),
        fmt_ratio(s["ratio_1"]),
        bestn[0] if bestn else "–", fmt_us(bestn[1] if bestn else None),
        fmt_ratio(s["ratio_n"]),
    ]  # fmt: skip


def markdown(rows: list[dict], threads: int) -> str:
    """The rows as a markdown table (numbers right-aligned)."""
    head = header(threads)
    align = ["---" if i < 2 or h.startswith("strongest") else "---:" for i, h in enumerate(head)]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(cells(r, threads)) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def text(rows: list[dict], threads: int) -> str:
    """The rows as a fixed-width text table (columns padded to their widest cell)."""
    table = [header(threads)] + [cells(r, threads) for r in rows]
    widths = [max(len(line[i]) for line in table) for i in range(len(table[0]))]
    out = []
    for line in table:
        out.append("  ".join(c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in
                             enumerate(zip(line, widths, strict=True))))  # fmt: skip
    return "\n".join(out) + "\n"


def native_markdown(rows: list[dict]) -> str:
    """The native loop's µs per state at each robot's largest B, one column per label."""
    rows = [r for r in rows if any("native" in k for k in r["times"])]
    if not rows:
        return "Native loop: not measured."
    top = {r["robot"]: max(x["B"] for x in rows if x["robot"] == r["robot"]) for r in rows}
    table: dict[str, dict[str, float | None]] = {name: {} for name in top}
    for r in rows:
        if r["B"] == top[r["robot"]]:
            for k, t in r["times"].items():
                if "native" in k:
                    table[r["robot"]][f"{r['quantity']}: {k.removeprefix(INFO)}"] = t
    cols = list(dict.fromkeys(c for e in table.values() for c in e))
    lines = ["Native loop (C++ over libpinocchio_default.so), µs per state:", "",
             "| robot | B | " + " | ".join(cols) + " |", "|---|---:|" + "---:|" * len(cols)]
    for name, e in table.items():
        lines.append(f"| {name} | {top[name]} | " + " | ".join(fmt_us(e.get(c)) for c in cols)
                     + " |")  # fmt: skip
    return "\n".join(lines) + "\n"


def exponent(n: list[int] | np.ndarray, t: list[float] | np.ndarray) -> float:
    """Least-squares slope of log t against log n: t ≈ c n^exponent."""
    return float(np.polyfit(np.log(np.asarray(n, float)), np.log(np.asarray(t, float)), 1)[0])
