#!/usr/bin/env python3
"""Compares two result files (casefile.py format), case by case.

Compares the cases the two files have in common (so a run with --limit can be
checked against a full one). Reports the max and mean |Δ foot_off_s| over the
cases where both lose balance, the cases where only one does, and the criterion or
direction disagreements. Exits 1 if there is any disagreement, max |Δ| > --tol,
or no case in common.

    python3 compare.py a.csv b.csv [--tol 1e-3] [--show 5]
"""

import argparse
import sys

from casefile import read_results


def main():
    ap = argparse.ArgumentParser(description="compare two peer result files")
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--tol", type=float, default=1e-3, help="max |Δ foot_off_s| allowed [s]")
    ap.add_argument("--show", type=int, default=5, help="list the N largest differences")
    args = ap.parse_args()

    ra, rb = read_results(args.a), read_results(args.b)
    common = sorted(set(ra) & set(rb))
    only = sorted(set(ra) ^ set(rb))
    diffs, one_sided, labels = [], [], []
    for c in common:
        (ta, ca, da), (tb, cb, db) = ra[c], rb[c]
        if (ta is None) != (tb is None):
            one_sided.append((c, ra[c], rb[c]))
            continue
        if ta is not None:
            diffs.append((abs(ta - tb), c))
            if (ca, da) != (cb, db):
                labels.append((c, ra[c], rb[c]))

    print(f"{len(common)} cases in common ({len(only)} in only one file); "
          f"{len(diffs)} lose balance in both, "
          f"{len(common) - len(diffs) - len(one_sided)} in neither")
    if diffs:
        diffs.sort(reverse=True)
        mean = sum(d for d, _ in diffs) / len(diffs)
        print(f"max |Δ foot_off_s| = {diffs[0][0]:.3e} s (case {diffs[0][1]}), "
              f"mean {mean:.3e} s")
        for d, c in diffs[: args.show]:
            print(f"  case {c}: {ra[c][0]:.9f} vs {rb[c][0]:.9f}  Δ {d:.3e} s")
    for c, x, y in one_sided:
        print(f"  case {c}: only one loses balance: {x} vs {y}")
    for c, x, y in labels:
        print(f"  case {c}: criterion/direction differ: {x[1]} {x[2]} vs {y[1]} {y[2]}")
    ok = bool(common) and not one_sided and not labels and (not diffs or diffs[0][0] <= args.tol)
    print("agree" if ok else "DISAGREE", f"(tolerance {args.tol:g} s)")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
