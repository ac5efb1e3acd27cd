#!/usr/bin/env python3
"""mutate: plants one known fault in a copy of the RTL (the mutation check, ctest -L mutation).

  scripts/mutate.py --list                       the mutants of tests/mutation/mutants.json, one per
                                                 line as name:kernel:config
  scripts/mutate.py NAME --out DIR FILE.sv ...   copies each FILE.sv into DIR with NAME's fault planted

The fault is a textual replacement whose `from` must occur exactly once in its file, so a
mutant that no longer applies (the RTL changed under it) fails loudly instead of testing nothing.
"""
import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MUTANTS = ROOT / "tests/mutation/mutants.json"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("name", nargs="?", help="the mutant to plant")
    ap.add_argument("files", nargs="*", help="the RTL sources to copy")
    ap.add_argument("--out", help="the folder receiving the copies")
    ap.add_argument("--list", action="store_true", help="print the mutants' names")
    a = ap.parse_intermixed_args()
    try:
        mutants = {m["name"]: m for m in json.loads(MUTANTS.read_text())["mutants"]}
    except (OSError, ValueError, KeyError) as e:
        print(f"mutate: {MUTANTS}: {e}", file=sys.stderr)
        return 2
    if a.list:
        for name, m in mutants.items():
            print(f"{name}:{m['kernel']}:{m.get('config', 'fast')}")
        return 0
    if not a.name or not a.out or not a.files:
        ap.error("give a mutant name (--list), --out DIR and the RTL files")
    if a.name not in mutants:
        ap.error(f"no mutant '{a.name}' in {MUTANTS.relative_to(ROOT)} (--list names them)")
    m = mutants[a.name]
    if m.get("config", "fast") not in ("fast", "lowarea"):
        print(f"mutate: {a.name}: unknown config '{m['config']}' (fast or lowarea)", file=sys.stderr)
        return 1
    target = (ROOT / m["file"]).resolve()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    planted = False
    for f in map(Path, a.files):
        text = f.read_text()
        if f.resolve() == target:
            count = text.count(m["from"])
            if count != 1:
                print(f"mutate: {a.name}: '{m['from']}' occurs {count} times in {m['file']}, not once", file=sys.stderr)
                return 1
            text = text.replace(m["from"], m["to"])
            planted = True
        dst = out / f.name  # rewritten only when it changes: the mutant core rebuilds only then
        if not dst.exists() or dst.read_text() != text:
            dst.write_text(text)
    if not planted:
        print(f"mutate: {a.name}: {m['file']} is not among the files given", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
