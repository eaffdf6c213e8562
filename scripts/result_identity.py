#!/usr/bin/env python3
"""Checks that a change leaves every scenario's results as they were.

    scripts/result_identity.py snapshot CLI DIR   # targetkit run on every scenarios/*.yaml
    scripts/result_identity.py compare DIR_A DIR_B

`snapshot` runs `CLI run scenarios/NAME.yaml --out DIR/NAME --quiet` for each scenario (argument
vectors, no shell; a failing run is recorded, its files kept). `compare` compares every
result.json under the two directories (a sweep's points/ included) with the timing fields
removed (wall_time_s, runs_per_s, and the Monte Carlo message's "in 0.16 s (609 runs/s)":
they change from run to run), and trajectory.csv byte for byte; it prints each difference and exits 1 when there is one. Typical use: snapshot with the
build before a change, snapshot with the build after it, compare.
"""
import json
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
TIMING = {"wall_time_s", "runs_per_s"}
TIMING_TEXT = re.compile(r"in [0-9.]+ s \([0-9.]+ runs/s\)")


def snapshot(cli, out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    codes = {}
    for f in sorted((ROOT / "scenarios").glob("*.yaml")):
        # relative to the repository, so that result.json's scenario.path is the same each time
        rel = f.relative_to(ROOT)
        p = subprocess.run([cli, "run", str(rel), "--out", str(out.resolve() / f.stem), "--quiet"],
                           cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           check=False)
        codes[f.stem] = p.returncode
        print(f"{f.stem}: exit {p.returncode}", flush=True)
    (out / "exit_codes.json").write_text(json.dumps(codes, indent=1, sort_keys=True) + "\n")


def strip(j):
    if isinstance(j, dict):
        return {k: strip(v) for k, v in j.items() if k not in TIMING}
    if isinstance(j, list):
        return [strip(v) for v in j]
    if isinstance(j, str):
        return TIMING_TEXT.sub("in (time) s ((rate) runs/s)", j)
    return j


def differences(a, b, path=""):
    """The JSON paths where a and b differ (at most a few per document)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'B' if k not in a else 'A'}")
            else:
                out += differences(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} against {len(b)} entries"]
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out += differences(x, y, f"{path}[{i}]")
        return out
    return [] if a == b else [f"{path}: {a!r} against {b!r}"]


def compare(dir_a, dir_b):
    dir_a, dir_b = pathlib.Path(dir_a), pathlib.Path(dir_b)
    names = {p.relative_to(dir_a) for p in dir_a.rglob("*")
             if p.name in ("result.json", "trajectory.csv", "exit_codes.json")}
    names |= {p.relative_to(dir_b) for p in dir_b.rglob("*")
              if p.name in ("result.json", "trajectory.csv", "exit_codes.json")}
    bad = 0
    for rel in sorted(names):
        a, b = dir_a / rel, dir_b / rel
        if not a.exists() or not b.exists():
            print(f"{rel}: only in {'B' if not a.exists() else 'A'}")
            bad += 1
            continue
        if rel.suffix == ".json":
            d = differences(strip(json.loads(a.read_text())), strip(json.loads(b.read_text())))
            if d:
                bad += 1
                print(f"{rel}: {len(d)} differences")
                for line in d[:8]:
                    print(f"  {line}")
        elif a.read_bytes() != b.read_bytes():
            bad += 1
            print(f"{rel}: differs")
    print(f"{len(names)} files compared, {bad} differ")
    return 1 if bad else 0


def main(argv):
    if len(argv) == 4 and argv[1] == "snapshot":
        snapshot(argv[2], argv[3])
        return 0
    if len(argv) == 4 and argv[1] == "compare":
        return compare(argv[2], argv[3])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
