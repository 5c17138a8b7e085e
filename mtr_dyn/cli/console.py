"""What the command line prints: one line per robot, the counts of a run, the
progress bar on a terminal, and a Ctrl-C message that says only what is true."""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Callable
from typing import Any

from mtr_dyn.validation.causes import cause_text
from mtr_dyn.validation.results import QUANTITIES, STATUSES, STRUCTURE_FINDINGS, pairs_of
from mtr_dyn.validation.vote import (
    REFERENCE_DECIDES,
    count_word,
    label,
    names_text,
    reference_words,
)


def shown_name(name: str) -> str:
    """A row name for a line of text: as it is when plain; quoted with its escapes
    (``repr``) when it holds a character that is not printable (a line break read from
    a ``<robot name>``) or starts like a CI workflow command (``::error``), so that a
    name taken from a file can neither split the line nor be run by a log reader."""
    if name.isprintable() and not name.lstrip().startswith("::"):
        return name
    return repr(name)


def one_line(text: str) -> str:
    """``text`` as one line a log reader cannot run: every character that is not
    printable (a line break in a file's path or name) shown as its escape (``\\n``), and
    a leading ``::`` (a CI workflow command) preceded by a space-free marker ``| ``.
    For the stderr lines that carry a user's text (errors, progress), in every format:
    a CI log is read line by line, whatever the ``--format``."""
    shown = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    return "| " + shown if shown.lstrip().startswith("::") else shown


def summary_line(r: dict[str, Any]) -> str:
    """One line per robot: status, the worst relative error over all pairs (the largest
    against its tolerance, and which pair), how many of the selected pairs were
    compared, the votes that name an odd engine or find no majority, the top cause
    (:mod:`mtr_dyn.validation.causes`) and how many more, what failed, the
    implementations without derivatives (``no derivatives: idyntree``) and what else
    was not compared.

    ``k/n pairs``: k pairs compared of the n among the selected implementations;
    ``(k/12)``: only k of the 12 quantities were compared; ``–`` when nothing was: a
    worst error over nothing is not 0.
    """
    comps = r["comparisons"]
    unavailable = r.get("quantities_unavailable") or {}
    # What the comparisons said, under an "invalid" model's status.
    compared = r.get("compared_status") or r["status"]
    parts = []
    if r["status"] != "error" or comps:
        selected = set(r.get("engines_loaded", [])) | set(r.get("engines_absent", {}))
        selected |= {n for c in comps for n in c["pair"].split("~")}  # a stored row
        n_sel = len(pairs_of(selected))
        if comps:
            # Largest against its own tolerance: a finite-difference pair's 1e-10 is
            # not worse than an exact pair's 1e-13.
            worst = max(comps, key=lambda c: c["max_rel"] / max(c["tolerance"], 1e-300))
            n_pairs = len({c["pair"] for c in comps})
            n_q = len({c["quantity"] for c in comps})
            frac = "" if n_q == len(QUANTITIES) else f" ({n_q}/{len(QUANTITIES)})"
            parts.append(
                f"worst {worst['max_rel']:.1e} ({worst['pair']}) {n_pairs}/{n_sel} pairs{frac}"
            )
        else:
            parts.append(f"– 0/{n_sel} pairs")
    # One line per robot: engine messages may span lines.
    tail = "  " + " ".join(str(r["error"]).split()) if r.get("error") else ""
    warned = warnings_text(r.get("findings", []))
    if warned:
        tail += "  warnings: " + warned
    said = vote_summary(r.get("votes", []), r.get("source"))
    if said:
        tail += "  vote: " + said
    found = r.get("causes") or []
    if found:
        # The top cause, on one line (names from the file are repr-quoted in the text).
        more = f" (and {count_word(len(found) - 1)} more)" if len(found) > 1 else ""
        tail += "  cause: " + " ".join(cause_text(found[0], quantities=False).split()) + more
    failed = sorted({c["quantity"] for c in comps if not c["passed"]}, key=QUANTITIES.index)
    if failed:
        tail += "  failed: " + ",".join(failed)
    elif compared == "disagree":  # the reason is a structure finding: say it here
        why = [f["detail"] for f in r.get("findings", []) if f["kind"] in STRUCTURE_FINDINGS]
        tail += "  disagree: " + " ".join((why[0] if why else "see the findings").split())
    absent = [
        n for n, why in r.get("engines_absent", {}).items() if not why.startswith("not installed")
    ]
    if absent and r["status"] != "error":
        tail += "  no values: " + ",".join(absent)
    loaded_names = r.get("engines_loaded", [])
    no_derivatives = [n for n in loaded_names if len(unavailable.get(n, {})) == 3]
    if no_derivatives and comps:
        tail += "  no derivatives: " + ",".join(no_derivatives)
    # Pairs with an implementation missing are counted above; list what two that gave
    # values could not compare (non-finite, zero by construction).
    loaded = set(r.get("engines_loaded", []))
    skipped = sorted(
        {
            n["quantity"]
            for n in r.get("not_compared", [])
            if set(n["pair"].split("~")) <= loaded
            and not any(n["quantity"] in unavailable.get(m, {}) for m in n["pair"].split("~"))
        },
        key=QUANTITIES.index,
    )
    if skipped and compared != "vacuous" and comps:
        tail += "  not compared: " + ",".join(skipped)
    return f"{shown_name(r['name']):28s} {r['status']:9s} {'  '.join(parts)}{tail}".rstrip()


def warnings_text(findings: list[dict[str, Any]]) -> str:
    """The model findings of severity warning, by kind: ``massless_moving_body x2``
    (the invalid ones, severity error, are in the row's ``error``)."""
    kinds = Counter(str(f["kind"]) for f in findings if f.get("severity") == "warning")
    return ", ".join(k if n == 1 else f"{k} x{n}" for k, n in kinds.items())


def vote_summary(votes: list[dict[str, Any]], source: str | None = None) -> str:
    """The votes that name an odd engine, a minority or no majority, grouped by who is
    outvoted: ``drake differs from the other four: mass_matrix,gravity (body 'x',
    6.1e-04)``; ``no majority: coriolis``; ``MuJoCo's compiler defines MJCF: pinocchio
    and drake differ from it: mass_matrix (body 'torso', 1.2e-01)``. Empty when every
    vote agrees or too few implementations compared a quantity to vote."""
    groups: dict[tuple[str, tuple[str, ...]], list[dict[str, Any]]] = {}
    for v in votes:
        if v["verdict"] in ("odd_one_out", "minority", "no_majority", REFERENCE_DECIDES):
            key = (v["verdict"], tuple(v["minority"]))
            groups.setdefault(key, []).append(v)
    out = []
    for (verdict, minority), vs in groups.items():
        quantities = ",".join(v["quantity"] for v in vs)
        if verdict == "no_majority":
            out.append(f"no majority: {quantities}")
            continue
        body = next((v["body"] for v in vs if v["body"]), None)
        amounts = [v["amount"] for v in vs if v["amount"] is not None]
        detail = ", ".join(
            ([f"body {body!r}"] if body else []) + ([f"{max(amounts):.1e}"] if amounts else [])
        )
        tail = f" ({detail})" if detail else ""
        if verdict == REFERENCE_DECIDES:  # a tie that MuJoCo's compiled model broke
            out.append(f"{reference_words(vs[0])}: {quantities}{tail}")
            continue
        voters = sum(len(g) for g in vs[0]["groups"])
        verb = "differs" if len(minority) == 1 else "differ"
        out.append(
            f"{names_text([label(m, source) for m in minority])} {verb} from the other "
            f"{count_word(voters - len(minority))}: {quantities}{tail}"
        )
    return "; ".join(out)


#: Statuses counted only when a robot has them.
_WHEN_PRESENT = ("vacuous", "invalid")


def counts_text(doc: dict[str, Any]) -> str:
    counts = {s: sum(r["status"] == s for r in doc["robots"]) for s in STATUSES}
    return ", ".join(f"{n} {s}" for s, n in counts.items() if n or s not in _WHEN_PRESENT)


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
        line = one_line(summary_line(row))
        if bar is not None and stream is sys.stderr:
            bar.write(line, file=sys.stderr)
        else:
            print(line, file=stream, flush=True)
        if bar is not None:
            bar.set_postfix_str(shown_name(row["name"])[:30])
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
