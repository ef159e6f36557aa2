#!/usr/bin/env python3
"""Figures of docs/RESULTS.md read from variants' predictions.csv.

  prediction_stats.py sigma VARIANT_DIR...   per axis, error / sigma: its standard deviation
                                             and a median-based one (1.4826 x median |z|),
                                             over the samples whose axis was observed
  prediction_stats.py ece VARIANT_DIR...     expected calibration error (10 equal-width bins, as
                                             metrics.json's) of P(misaligned) and of each axis's P
  prediction_stats.py paired A_DIR B_DIR     the same test samples decided by two variants:
                                             how often only one is right, and the exact
                                             two-sided McNemar p of that split
"""
import csv
import math
import statistics
import sys


def rows(variant_dir):
    with open(f"{variant_dir}/predictions.csv", newline="") as f:
        return list(csv.DictReader(f))


def sigma(dirs):
    for d in dirs:
        cells = []
        for axis in ("roll", "pitch", "yaw"):
            z = [(float(r[f"{axis}_pred_deg"]) - float(r[f"{axis}_true"])) / float(r[f"{axis}_sigma_deg"])
                 for r in rows(d) if not math.isnan(float(r[f"{axis}_sigma_deg"]))]
            if len(z) < 2:
                cells.append(f"{axis}: n/a")
                continue
            robust = 1.4826 * statistics.median(abs(v) for v in z)
            cells.append(f"{axis}: SD {statistics.stdev(z):.2f}, median-based {robust:.2f} ({len(z)})")
        print(f"{d}: " + "; ".join(cells))


def expected_calibration_error(pairs, bins=10):
    conf, hits, count = [0.0] * bins, [0.0] * bins, [0] * bins
    for p, y in pairs:
        b = min(max(int(p * bins), 0), bins - 1)
        conf[b] += p
        hits[b] += y
        count[b] += 1
    return sum(abs(c - h) for c, h in zip(conf, hits)) / max(1, len(pairs))


def ece(dirs):
    for d in dirs:
        rs = rows(d)
        cells = [f"global {expected_calibration_error([(float(r['p_global']), r['misaligned_true'] == '1') for r in rs]):.3f}"]
        for axis in ("roll", "pitch", "yaw"):
            pairs = [(float(r[f"p_{axis}"]), axis in r["combination"].split("+")) for r in rs]
            cells.append(f"{axis} {expected_calibration_error(pairs):.3f}")
        print(f"{d}: ECE " + ", ".join(cells) + f" ({len(rs)} samples)")


def mcnemar_p(only_a, only_b):
    n, k = only_a + only_b, min(only_a, only_b)
    if n == 0:
        return 1.0
    return min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n)


def paired(a_dir, b_dir):
    a = {r["id"]: r for r in rows(a_dir)}
    b = {r["id"]: r for r in rows(b_dir)}
    if a.keys() != b.keys():
        sys.exit(f"paired: {a_dir} and {b_dir} hold different test samples")
    right = lambda r: r["misaligned_true"] == r["misaligned_pred"]
    only_a = sum(right(a[k]) and not right(b[k]) for k in a)
    only_b = sum(right(b[k]) and not right(a[k]) for k in a)
    both = sum(right(a[k]) and right(b[k]) for k in a)
    print(f"{len(a)} samples: both right {both}, only {a_dir} {only_a}, only {b_dir} {only_b}, "
          f"neither {len(a) - both - only_a - only_b}; McNemar p = {mcnemar_p(only_a, only_b):.2f}")


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "sigma":
        sigma(sys.argv[2:])
    elif len(sys.argv) >= 3 and sys.argv[1] == "ece":
        ece(sys.argv[2:])
    elif len(sys.argv) == 4 and sys.argv[1] == "paired":
        paired(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
