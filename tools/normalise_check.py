"""Normalise the JSON of ``mtr-dyn check --json`` so that two runs of the same code
compare equal, then hash it or diff two of them.

    python normalise_check.py CHECK.json                 # prints "sha256  CHECK.json"
    python normalise_check.py CHECK.json --out NORM.json # also writes the canonical dump
    python normalise_check.py --diff A.json B.json [--max 30]
                                                         # first differing paths; exit 1 if any

What is removed / rewritten (found by diffing two runs of the default set on the same
tree: only robots[].seconds, date, command and the textbook arms' temporary
urdf_path differed; every number was identical):

* keys, at any depth: ``seconds``, ``date``, ``command`` and anything that looks like
  a timing (``*time*``, ``*duration*``, ``*elapsed*``, ``*wall*``, ``timestamp``...);
* ``versions.mtr_dyn`` (the version string of the run's own package);
* in every string (keys included): the run's temporary folder
  ``/tmp/mtr_dyn-XXXXXXXX`` -> ``<tmp>``, and the source-tree roots ``/work/base/`` and
  ``/work/main/`` -> ``<tree>/`` (the package's bundled MJCF files are read from the
  tree that is imported: /work/base before, /work/main after; the venv lives at
  /work/main/.venv in both cases, so it maps to ``<tree>/.venv`` in both).

The canonical dump is ``json.dumps(obj, sort_keys=True, separators=(",", ":"),
ensure_ascii=False)``; floats round-trip exactly, so any changed bit of any
reported number changes the hash.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import sys

DROP_KEYS = {"seconds", "date", "command"}
TIMING_KEY = re.compile(
    r"(^|_)(secs?|seconds|time|times|timing|timings|duration|durations|elapsed|wall|"
    r"walltime|timestamp|started|finished|date)($|_)",
    re.IGNORECASE,
)
TMP_DIR = re.compile(r"/tmp/mtr_dyn-[^/\s'\"]+")
TREES = re.compile(r"/work/(?:base|main)/")


def _string(s: str) -> str:
    return TREES.sub("<tree>/", TMP_DIR.sub("<tmp>", s))


def normalise(x, path: tuple = ()):
    if isinstance(x, dict):
        out = {}
        for k, v in x.items():
            if k in DROP_KEYS or TIMING_KEY.search(k):
                continue
            if path == ("versions",) and k == "mtr_dyn":
                continue
            out[_string(k)] = normalise(v, path + (k,))
        return out
    if isinstance(x, list):
        return [normalise(v, path + ("[]",)) for v in x]
    if isinstance(x, str):
        return _string(x)
    return x


def canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def load_normalised(path: str):
    with open(path, encoding="utf-8") as f:
        return normalise(json.load(f))


def _label(obj, i: int) -> str:
    """A list index, with the entry's name/quantity/pair when it has one (readable paths)."""
    if isinstance(obj, dict):
        tags = [str(obj[k]) for k in ("name", "quantity", "pair", "kind") if k in obj]
        if tags:
            return f"[{i}:{'|'.join(tags)}]"
    return f"[{i}]"


def diff(a, b, path: str, out: list, limit: int, count: list) -> None:
    if type(a) is not type(b):
        count[0] += 1
        if len(out) < limit:
            kinds = f"{type(a).__name__} != {type(b).__name__}"
            out.append(f"{path}: type {kinds}: {str(a)[:100]} | {str(b)[:100]}")
        return
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                count[0] += 1
                if len(out) < limit:
                    out.append(f"{path}/{k}: only in {'B' if k in b else 'A'}")
                continue
            diff(a[k], b[k], f"{path}/{k}", out, limit, count)
    elif isinstance(a, list):
        if len(a) != len(b):
            count[0] += 1
            if len(out) < limit:
                out.append(f"{path}: length {len(a)} != {len(b)}")
        # The common prefix; a length difference was counted above.
        for i, (u, v) in enumerate(zip(a, b, strict=False)):
            diff(u, v, path + _label(u, i), out, limit, count)
    elif a != b or (isinstance(a, float) and repr(a) != repr(b)):
        count[0] += 1
        if len(out) < limit:
            out.append(f"{path}: {a!r:.120} != {b!r:.120}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("file", nargs="?", help="a check JSON to normalise and hash")
    p.add_argument("--out", help="write the canonical normalised JSON here")
    p.add_argument(
        "--diff", nargs=2, metavar=("A", "B"), help="diff two check JSONs after normalising"
    )
    p.add_argument("--max", type=int, default=30, help="differences to print (default 30)")
    args = p.parse_args(argv)
    if args.diff:
        a, b = (load_normalised(f) for f in args.diff)
        ha, hb = (hashlib.sha256(canonical(x).encode()).hexdigest() for x in (a, b))
        print(f"A {ha}  {args.diff[0]}\nB {hb}  {args.diff[1]}")
        out, count = [], [0]
        diff(a, b, "", out, args.max, count)
        for line in out:
            print(line)
        print(
            f"{count[0]} differences" + (" (identical after normalising)" if not count[0] else "")
        )
        return 1 if count[0] else 0
    if not args.file:
        p.error("give a FILE or --diff A B")
    obj = load_normalised(args.file)
    text = canonical(obj)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(text)
    print(f"{hashlib.sha256(text.encode()).hexdigest()}  {args.file}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
