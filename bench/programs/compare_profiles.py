#!/usr/bin/env python3
"""Compare two `cgpipe profile` runs: how many rows agree within a tolerance, per timing figure.

    bench/programs/compare_profiles.py A/profile.json B/profile.json [--tolerance 0.05]

For each (scene, method) row present in both runs and each timing figure (one-thread and
all-thread frame time per fragment, normalization time per vector, and the two ratios to
math:float) it prints how many medians agree within the tolerance (relative to the smaller of
the two), the median and worst difference, and the worst row. Rows without timing in either run
(an interrupted run's rows without a sample: "timed": false) are left out of the timing figures
and counted. It also checks that the error figures (per-site angular and length errors, image
errors) are identical, as they must be, on every common row.
Exit status: 0, or 2 for a file that is not a profile report.
"""
import argparse
import json
import sys

FIGURES = {
    "frame, 1 thread (ns/fragment)": ("frame_ns_per_fragment", "threads_1"),
    "frame, all threads (ns/fragment)": ("frame_ns_per_fragment", "threads_all"),
    "normalize (ns/vector)": ("normalize_ns_per_vector",),
    "frame ratio to math:float": ("ratio_to_math_float", "frame_threads_1"),
    "normalize ratio to math:float": ("ratio_to_math_float", "normalize"),
}


def fail(message):
    print(f"compare_profiles: {message}", file=sys.stderr)
    sys.exit(2)


def load(path):
    try:
        with open(path) as f:
            report = json.load(f)
        return {(s["scene"], m["method"]): m for s in report["scenes"] for m in s["methods"]}, report
    except (OSError, ValueError, KeyError, TypeError) as e:
        fail(f"'{path}' is not a readable profile report: {e}")


def median(row, path):
    for key in path:
        row = row[key]
    return row["median"]


def timed(row):
    """Whether a row has timing figures (reports before 2026-12-17 have no "timed" field: all do)."""
    return row.get("timed", True) and row.get("normalize_ns_per_vector") is not None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--tolerance", type=float, default=0.05, help="relative, default 0.05 (5 %%)")
    args = ap.parse_args()
    rows_a, ra = load(args.a)
    rows_b, rb = load(args.b)
    keys = [k for k in rows_a if k in rows_b]
    if not keys:
        fail("the two reports have no (scene, method) row in common")
    both = [k for k in keys if timed(rows_a[k]) and timed(rows_b[k])]
    untimed = len(keys) - len(both)
    print(f"{args.a} ({ra.get('elapsed_s', 0):.1f} s) against {args.b} ({rb.get('elapsed_s', 0):.1f} s): "
          f"{len(keys)} rows in common"
          + (f", {untimed} of them without timing in one run or both" if untimed else "")
          + f", tolerance {100 * args.tolerance:g} %")
    if both:
        print("| figure | rows within | median difference | worst | worst row |")
        print("|---|---|---|---|---|")
    for name, path in FIGURES.items() if both else ():
        diffs = []
        for k in both:
            x, y = median(rows_a[k], path), median(rows_b[k], path)
            diffs.append((abs(x - y) / max(1e-300, min(x, y)), k))
        diffs.sort()
        within = sum(d <= args.tolerance for d, _ in diffs)
        worst, wk = diffs[-1]
        print(f"| {name} | {within}/{len(both)} | {100 * diffs[len(diffs) // 2][0]:.1f} % | "
              f"{100 * worst:.1f} % | {wk[0]} {wk[1]} |")
    same = all(json.dumps(rows_a[k]["sites"], sort_keys=True) == json.dumps(rows_b[k]["sites"], sort_keys=True) and
               json.dumps(rows_a[k]["image"], sort_keys=True) == json.dumps(rows_b[k]["image"], sort_keys=True)
               for k in keys)
    print(f"error figures identical: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
