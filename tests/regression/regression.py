#!/usr/bin/env python3
"""Regression tier (docs/testing.md): short runs compared with stored summaries.

Each case of tests/regression/cases.toml is run as `partflow run` with one
thread in a temporary directory; every field of its summary.json (except
timing, provenance and paths) is compared with tests/regression/stored/NAME.json.

    regression.py check BINARY NAME            # one case; exit 1 on a difference (CTest regression.NAME)
    regression.py regenerate BINARY --reason "why the results changed" [NAME ...]

Tolerance. A deterministic build on the same machine reproduces a run to the
last bit (docs/reliability.md), but another compiler, -march or libm changes
round-off, and the shear dynamics amplify round-off (a chaotic system). The
cases are short enough that a round-off perturbation stays far below the
tolerance: measured by perturbing the initial velocities by one part in
1e15 (run.fluctuation), the largest relative change of any field of any case
is in docs/testing.md. A field passes when

    |new - stored| <= RTOL * max(|new|, |stored|, its stderr)      RTOL = 1e-5

(the stderr floor applies to means of quantities that fluctuate about zero,
e.g. stress xz, whose relative change is meaningless). 1e-5 lets round-off
through and catches a change of 0.1% (1e-3) in any field a hundred times over.
Integers and strings (event counts, the resolved configuration) must match
exactly. A field stored but missing from the new summary fails; a new field
not yet stored is listed but passes (regenerate to start guarding it).

Regenerating is for intended changes only: the reason is stored in the file
with the commit and date, and should go into the commit message too.
"""

import argparse
import datetime
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
STORED = os.path.join(HERE, "stored")
RTOL = 1e-5
# Not results: they differ from run to run or from machine to machine.
IGNORED_TOP = {"wall_time_s", "provenance", "threads", "resumed", "segments", "version", "build", "output_dir",
               "partflow_version"}
IGNORED_ANYWHERE = {"initial_file", "wall_time_s", "threads"}


def load_cases():
    with open(os.path.join(HERE, "cases.toml"), "rb") as f:
        cases = tomllib.load(f)["case"]
    return {c["name"]: c for c in cases}


def command(binary, case, out_dir):
    args = [binary, "run", "-q", "-t", "1"]
    if case.get("config"):
        args.append(os.path.join(HERE, case["config"]))
    for s in case.get("set", []):
        args += ["--set", s]
    return args + ["--out", out_dir]


def case_arguments(case):
    """What the stored file records of the case (config by name, relative to this folder)."""
    return {"config": case.get("config", ""), "set": list(case.get("set", []))}


def run_case(binary, case):
    work = tempfile.mkdtemp(prefix="partflow_regression_")
    try:
        out = os.path.join(work, "run")
        env = dict(os.environ, OMP_WAIT_POLICY="passive", OMP_NUM_THREADS="1")
        r = subprocess.run(command(binary, case, out), capture_output=True, text=True, env=env, timeout=120)
        if r.returncode != 0:
            sys.exit(f"regression {case['name']}: partflow run failed (exit {r.returncode}):\n{r.stdout}{r.stderr}")
        with open(os.path.join(out, "summary.json")) as f:
            return flatten(json.load(f))
    finally:
        shutil.rmtree(work, ignore_errors=True)


def flatten(summary):
    """{dotted.key: value} of every leaf; lists become key[i]."""
    flat = {}

    def walk(prefix, v):
        if isinstance(v, dict):
            for k, x in v.items():
                if (not prefix and k in IGNORED_TOP) or k in IGNORED_ANYWHERE:
                    continue
                walk(f"{prefix}.{k}" if prefix else k, x)
        elif isinstance(v, list) and v and all(isinstance(x, str) for x in v):
            flat[prefix] = sorted(v)  # a set of names (too_short): compared as a set
        elif isinstance(v, list):
            for i, x in enumerate(v):
                walk(f"{prefix}[{i}]", x)
        else:
            flat[prefix] = v

    walk("", summary)
    # The TOML text repeats the configuration (compared as the JSON object) with paths in it.
    flat.pop("config_toml", None)
    return flat


def stderr_of(flat, key):
    if key.endswith(".mean"):
        e = flat.get(key[: -len(".mean")] + ".stderr")
        if isinstance(e, (int, float)) and not isinstance(e, bool) and math.isfinite(e):
            return abs(e)
    return 0.0


def compare(stored, new):
    """(failures, notes): failures are (key, stored, new, relative difference or None)."""
    failures, notes = [], []
    for key, want in stored.items():
        if key not in new:
            failures.append((key, want, "<missing>", None))
            continue
        got = new[key]
        is_float = isinstance(want, float) or isinstance(got, float)
        numbers = all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in (want, got))
        if numbers and is_float:
            if math.isnan(want) and math.isnan(got):
                continue
            scale = max(abs(want), abs(got), stderr_of(stored, key))
            diff = abs(got - want)
            if not diff <= RTOL * scale:  # also fails on NaN and inf mismatches
                failures.append((key, want, got, diff / scale if scale > 0 else math.inf))
        elif isinstance(want, list) and isinstance(got, list):
            lost = sorted(set(want) - set(got))
            if lost:
                failures.append((key, want, got, None))
            elif set(got) - set(want):
                notes.append(f"{key} gained {sorted(set(got) - set(want))}")
        elif want != got:
            failures.append((key, want, got, None))
    for key in new:
        if key not in stored:
            notes.append(key)
    return failures, notes


def stored_path(name):
    return os.path.join(STORED, name + ".json")


def check(binary, name):
    cases = load_cases()
    if name not in cases:
        sys.exit(f"regression: no case {name!r} in {os.path.join(HERE, 'cases.toml')} (cases: {', '.join(cases)})")
    case = cases[name]
    path = stored_path(name)
    regen = f"tests/regression/regression.py regenerate BINARY --reason \"...\" {name}"
    if not os.path.exists(path):
        sys.exit(f"regression {name}: no stored summary {path}; create it with: {regen}")
    with open(path) as f:
        stored = json.load(f)
    if stored["arguments"] != case_arguments(case):
        sys.exit(f"regression {name}: cases.toml changed the case ({case_arguments(case)}) but {path} was made "
                 f"with {stored['arguments']}; regenerate it: {regen}")
    new = run_case(binary, case)
    failures, notes = compare(stored["summary"], new)
    print(f"regression {name}: {len(stored['summary'])} stored fields, rtol {RTOL:g}; stored at commit "
          f"{stored['commit']} ({stored['date']}): {stored['reason']}")
    if notes:
        print(f"  {len(notes)} new field(s) not stored (not compared; regenerate to guard them): "
              + ", ".join(notes[:10]) + (" ..." if len(notes) > 10 else ""))
    if not failures:
        print(f"regression {name}: every field within tolerance")
        return 0
    numeric = sorted((f for f in failures if f[3] is not None), key=lambda f: -f[3])
    exact = [f for f in failures if f[3] is None]
    print(f"regression {name}: {len(failures)} field(s) differ: {len(numeric)} beyond rtol (largest first), "
          f"{len(exact)} counts, names or flags")
    for key, want, got, rel in numeric[:25]:
        print(f"  {key}: stored {want!r}, now {got!r}  rel {rel:.3g}")
    for key, want, got, _ in exact[:15]:
        print(f"  {key}: stored {want!r}, now {got!r}")
    if len(numeric) > 25 or len(exact) > 15:
        print("  ...")
    print(f"If the change is intended (a fixed bug, a new default), regenerate with the reason: {regen}")
    return 1


def git_commit():
    try:
        r = subprocess.run(["git", "-C", HERE, "describe", "--always", "--dirty", "--abbrev=12"],
                           capture_output=True, text=True, timeout=30)
        return r.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def regenerate(binary, reason, names):
    if len(reason.strip()) < 10:
        sys.exit("regression regenerate: say why the results changed (--reason, at least a sentence)")
    cases = load_cases()
    for name in names or list(cases):
        if name not in cases:
            sys.exit(f"regression regenerate: no case {name!r} (cases: {', '.join(cases)})")
        summary = run_case(binary, cases[name])
        record = {
            "case": name,
            "arguments": case_arguments(cases[name]),
            "reason": reason.strip(),
            "commit": git_commit(),
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d"),
            "rtol": RTOL,
            "summary": summary,
        }
        os.makedirs(STORED, exist_ok=True)
        with open(stored_path(name), "w") as f:
            json.dump(record, f, indent=1, sort_keys=False)
            f.write("\n")
        print(f"regression: wrote {stored_path(name)} ({len(summary)} fields)")
    print("Commit the stored summaries with the reason in the message.")
    return 0


def sensitivity(binary, names):
    """Each case rerun with run.fluctuation (the initial velocity fluctuation) moved by one unit in
    the last place: a round-off perturbation of every velocity, amplified by the dynamics as a
    compiler's round-off would be.
    Prints the largest relative change of any field (the scale of compare()), to set RTOL by."""
    cases = load_cases()
    worst_all = 0.0
    for name in names or list(cases):
        case = dict(cases[name])
        base = run_case(binary, case)
        v = base["config.run.fluctuation"]
        case["set"] = list(case.get("set", [])) + [f"run.fluctuation={math.nextafter(v, 1.0)!r}"]
        moved = run_case(binary, case)
        changes = []
        for key, want in base.items():
            got = moved.get(key)
            if key.startswith("config.") or not all(
                    isinstance(x, float) and math.isfinite(x) for x in (want, got)):
                continue
            scale = max(abs(want), abs(got), stderr_of(base, key))
            if scale > 0:
                changes.append((abs(got - want) / scale, key))
        changes.sort(reverse=True)
        worst = changes[0] if changes else (0.0, "-")
        worst_all = max(worst_all, worst[0])
        means = sorted((c for c in changes if c[1].endswith(".mean")), reverse=True)
        print(f"{name}: largest relative change {worst[0]:.2g} ({worst[1]}); "
              f"10th largest {changes[9][0] if len(changes) > 9 else 0:.2g}; largest of a mean "
              f"{means[0][0] if means else 0:.2g} ({means[0][1] if means else '-'}); "
              f"median {changes[len(changes) // 2][0] if changes else 0:.2g}")
    print(f"all cases: largest {worst_all:.2g} against RTOL {RTOL:g}")
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="action", required=True)
    c = sub.add_parser("check", help="run one case and compare it with its stored summary")
    c.add_argument("binary")
    c.add_argument("name")
    g = sub.add_parser("regenerate", help="rerun cases and store their summaries (intended changes only)")
    g.add_argument("binary")
    g.add_argument("names", nargs="*", help="cases (default: all)")
    g.add_argument("--reason", required=True, help="why the stored results change (stored in the file)")
    sub.add_parser("list", help="print the case names (CMake registers one test per case)")
    e = sub.add_parser("sensitivity", help="largest change of any field under a round-off perturbation")
    e.add_argument("binary")
    e.add_argument("names", nargs="*")
    a = p.parse_args()
    if a.action == "list":
        print("\n".join(load_cases()))
        return 0
    if a.action == "sensitivity":
        return sensitivity(a.binary, a.names)
    if a.action == "check":
        return check(a.binary, a.name)
    return regenerate(a.binary, a.reason, a.names)


if __name__ == "__main__":
    sys.exit(main())
