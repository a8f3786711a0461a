#!/usr/bin/env python3
"""The golden check of a behaviour-preserving change (CONTRIBUTING.md, "Refactors"): every shipped scenario
(scenarios/*.json) for seeds 1-3 with two builds, their log.csv and summary.json compared bit for bit, timing
columns and keys excluded (names ending in _us, wall_time_s, realtime_factor).

  scripts/golden.py record DIR [--jetsim build/jetsim] [--jobs 2] [--seeds 1,2,3]
  scripts/golden.py compare DIR_A DIR_B
  scripts/golden.py check [REV]      # builds REV (default HEAD) in build-golden/, records both, compares

Exit 0 when identical, 1 when anything differs (each difference is listed), 2 on bad use.
"""
import argparse
import concurrent.futures
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def timing(name):
    return name.endswith("_us") or name in ("wall_time_s", "realtime_factor")


def scenarios():
    d = os.path.join(ROOT, "scenarios")
    return sorted(f[:-5] for f in os.listdir(d) if f.endswith(".json"))


def record(out, jetsim, jobs, seeds):
    os.makedirs(out, exist_ok=True)
    runs = [(s, seed) for s in scenarios() for seed in seeds]
    # run.mcap is not compared; a build that writes it is told not to (about 16 MB a run)
    helptext = subprocess.run([jetsim, "help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).stdout
    no_mcap = ["--no-mcap"] if "--no-mcap" in helptext else []

    def one(run):
        name, seed = run
        target = os.path.join(out, f"{name}-seed{seed}")
        path = os.path.join(ROOT, "scenarios", name + ".json")
        cmd = [jetsim, "run", path, "--seed", str(seed), "--out", target] + no_mcap
        with open(path) as f:
            if json.load(f).get("duration_s") is None:  # open-ended (the service's default): 30 s of it
                cmd += ["--set", "duration_s=30"]
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if p.returncode not in (0, 4):  # 4: the robot fell, still a result to compare
            return f"{name} seed {seed}: jetsim run exited {p.returncode}: {p.stderr.strip()[-300:]}"
        return None

    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        errors = [e for e in pool.map(one, runs) if e]
    for e in errors:
        print(e, file=sys.stderr)
    print(f"recorded {len(runs) - len(errors)} of {len(runs)} runs in {out}")
    return 0 if not errors else 1


def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if not timing(k)}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def compare_logs(a, b):
    with open(a, newline="") as fa, open(b, newline="") as fb:
        ra, rb = list(csv.reader(fa)), list(csv.reader(fb))
    if not ra or not rb:
        return ["an empty log"]
    # a column only one build writes is reported (by the caller) and not compared
    common = [name for name in ra[0] if name in rb[0] and not timing(name)]
    ia = [ra[0].index(name) for name in common]
    ib = [rb[0].index(name) for name in common]
    if len(ra) != len(rb):
        return [f"{len(ra) - 1} rows against {len(rb) - 1}"]
    for row, (x, y) in enumerate(zip(ra[1:], rb[1:]), start=1):
        for name, i, j in zip(common, ia, ib):
            if x[i] != y[j]:
                return [f"row {row} (t = {x[0]}) column {name}: {x[i]} != {y[j]}"]
    return []


def header(path):
    with open(path, newline="") as f:
        return next(csv.reader(f), [])


def common_part(a, b):
    """The keys both summaries have, recursively (a key only one build writes is not compared)."""
    if isinstance(a, dict) and isinstance(b, dict):
        keys = [k for k in a if k in b]
        return {k: common_part(a[k], b[k])[0] for k in keys}, {k: common_part(a[k], b[k])[1] for k in keys}
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        pairs = [common_part(x, y) for x, y in zip(a, b)]
        return [p[0] for p in pairs], [p[1] for p in pairs]
    return a, b


def added_keys(a, b, prefix=""):
    """Keys of b that a lacks, as dotted paths (list elements share one path)."""
    out = set()
    if isinstance(a, dict) and isinstance(b, dict):
        for k, v in b.items():
            path = f"{prefix}{k}"
            if k not in a:
                out.add(path)
            else:
                out |= added_keys(a[k], v, path + ".")
    elif isinstance(a, list) and isinstance(b, list):
        for x, y in zip(a, b):
            out |= added_keys(x, y, prefix)
    return out


def compare(a, b):
    names = sorted(set(os.listdir(a)) | set(os.listdir(b)))
    differences = 0
    for name in names:
        da, db = os.path.join(a, name), os.path.join(b, name)
        if not (os.path.isdir(da) and os.path.isdir(db)):
            print(f"{name}: only in {'one' if os.path.isdir(da) or os.path.isdir(db) else 'neither'} record")
            differences += 1
            continue
        found = compare_logs(os.path.join(da, "log.csv"), os.path.join(db, "log.csv"))
        with open(os.path.join(da, "summary.json")) as fa, open(os.path.join(db, "summary.json")) as fb:
            sa, sb = strip(json.load(fa)), strip(json.load(fb))
        ca, cb = header(os.path.join(da, "log.csv")), header(os.path.join(db, "log.csv"))
        new = sorted(set(cb) - set(ca)) + sorted(added_keys(sa, sb))
        gone = sorted(set(ca) - set(cb)) + sorted(added_keys(sb, sa))
        if new or gone:
            note = f"{name}: not compared: written by the second build only {new}, by the first only {gone}"
            if note.split(": ", 1)[1] != getattr(compare, "last_note", None):
                print(note)
                compare.last_note = note.split(": ", 1)[1]
        sa, sb = common_part(sa, sb)
        if sa != sb:
            keys = sorted(k for k in set(sa) | set(sb) if sa.get(k) != sb.get(k))
            found.append(f"summary.json differs in {keys}")
        for f in found:
            print(f"{name}: {f}")
        differences += 1 if found else 0
    print(f"{len(names) - differences} of {len(names)} runs identical (timing excluded)")
    return 0 if differences == 0 else 1


def check(rev, jobs, seeds):
    base = os.path.join(ROOT, "build-golden")
    src, build = os.path.join(base, "src"), os.path.join(base, "build")
    if os.path.isdir(src):
        subprocess.run(["git", "-C", ROOT, "worktree", "remove", "--force", src], check=False)
    subprocess.run(["git", "-C", ROOT, "worktree", "prune"], check=True)
    subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", src, rev], check=True)
    subprocess.run(["cmake", "-S", src, "-B", build, "-DCMAKE_BUILD_TYPE=Release"], check=True,
                   stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", build, "-j", str(os.cpu_count() or 2), "--target", "jetsim"], check=True)
    current = os.path.join(ROOT, "build", "jetsim")
    if not os.path.exists(current):
        print("build/jetsim is missing: build the working tree first (./test.sh or scripts/setup.sh)", file=sys.stderr)
        return 2
    ref_out, new_out = os.path.join(base, "reference"), os.path.join(base, "current")
    status = record(ref_out, os.path.join(build, "jetsim"), jobs, seeds) | record(new_out, current, jobs, seeds)
    return compare(ref_out, new_out) or status


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("record")
    r.add_argument("out")
    r.add_argument("--jetsim", default=os.path.join(ROOT, "build", "jetsim"))
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    k = sub.add_parser("check")
    k.add_argument("rev", nargs="?", default="HEAD")
    for s in (r, k):
        s.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
        s.add_argument("--seeds", default="1,2,3")
    a = p.parse_args()
    if a.command == "compare":
        return compare(a.a, a.b)
    seeds = [int(s) for s in a.seeds.split(",")]
    if a.command == "record":
        return record(a.out, a.jetsim, a.jobs, seeds)
    return check(a.rev, a.jobs, seeds)


if __name__ == "__main__":
    sys.exit(main())
