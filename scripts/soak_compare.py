#!/usr/bin/env python3
"""Compare two soak tables seed by seed: the quality gate of a change that alters meshes.

    cargo run --release -p quadpave --example soak -- --n 1000 --start 4500 --table old.tsv
    (apply the change, rebuild)
    cargo run --release -p quadpave --example soak -- --n 1000 --start 4500 --table new.tsv
    python3 scripts/soak_compare.py old.tsv new.tsv
    python3 scripts/soak_compare.py --same old.tsv new.tsv

`--same` checks a change meant to leave every mesh as it was (a speed-up, a refactoring):
the same seeds meshed, and every figure but the time equal, digit for digit; the seeds that
differ are listed.

One domain's figures move by noise under any change (a different node placement anywhere
shifts the worst quad and the bin counts), so a per-domain gate rejects neutral changes as
often as bad ones. The mean of the paired differences over a thousand domains does not: each
figure is compared on the seeds both tables meshed, with a 95 % interval (± 1.96 standard
errors), and the change fails on a figure whose mean moved the wrong way by more than the
tolerance below. Standard library only.
"""
import csv
import math
import sys

# figure: (better direction, tolerated mean loss)
FIGURES = {
    "best_bin_pct": (+1, 0.1),  # points of QEAS < 0.1
    "mean_qeas": (-1, 0.001),
    "max_qeas": (-1, 0.002),
    "min_sj": (+1, 0.002),
    "max_aspect": (-1, 0.05),
    "irregular_pct": (-1, 0.05),  # points
    "quads": (0, None),  # reported, not judged
    "ms": (-1, None),  # noisy (shared machine): reported, not judged
}


def read(path):
    with open(path, newline="") as f:
        return {int(r["seed"]): r for r in csv.DictReader(f, delimiter="\t")}


def main(old_path, new_path):
    old, new = read(old_path), read(new_path)
    seeds = sorted(old.keys() & new.keys())
    if not seeds:
        sys.exit("no seed meshed in both tables")
    print(f"{len(seeds)} seeds in both ({len(old)} old, {len(new)} new)")
    print(f"{'figure':<14}{'old mean':>12}{'new mean':>12}{'diff':>11}{'± 95 %':>10}"
          f"{'better':>8}{'worse':>7}  verdict")
    failed = []
    for name, (sign, tol) in FIGURES.items():
        a = [float(old[s][name]) for s in seeds]
        b = [float(new[s][name]) for s in seeds]
        d = [y - x for x, y in zip(a, b)]
        n = len(d)
        mean = sum(d) / n
        sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1)) if n > 1 else 0.0
        ci = 1.96 * sd / math.sqrt(n)
        better = sum(1 for x in d if x * sign > 0) if sign else 0
        worse = sum(1 for x in d if x * sign < 0) if sign else 0
        if tol is None:
            verdict = "(not judged)"
        elif -mean * sign > tol:
            verdict = f"WORSE than the tolerance {tol}"
            failed.append(name)
        else:
            verdict = "ok"
        print(f"{name:<14}{sum(a) / n:>12.4f}{sum(b) / n:>12.4f}{mean:>+11.4f}{ci:>10.4f}"
              f"{better:>8}{worse:>7}  {verdict}")
    lost = sorted(old.keys() - new.keys())
    if lost:
        print(f"meshed before, not now: {lost[:20]}")
        failed.append("seeds lost")
    print("FAIL: " + ", ".join(failed) if failed else "PASS")
    return 1 if failed else 0


def same(old_path, new_path):
    old, new = read(old_path), read(new_path)
    differ = []
    for seed in sorted(old.keys() | new.keys()):
        a, b = old.get(seed), new.get(seed)
        if a is None or b is None:
            differ.append((seed, "meshed in " + ("new" if a is None else "old") + " only"))
            continue
        names = [k for k in a if k != "ms" and a[k] != b.get(k)]
        if names:
            differ.append((seed, ", ".join(f"{k} {a[k]} -> {b.get(k)}" for k in names)))
    for seed, what in differ[:20]:
        print(f"seed {seed}: {what}")
    if len(differ) > 20:
        print(f"... and {len(differ) - 20} more")
    print(f"{len(old)} seeds old, {len(new)} new: "
          + (f"DIFFERENT on {len(differ)}" if differ else "SAME on every figure but ms"))
    return 1 if differ else 0


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) == 3 and args[0] == "--same":
        sys.exit(same(args[1], args[2]))
    if len(args) != 2:
        sys.exit(__doc__)
    sys.exit(main(args[0], args[1]))
