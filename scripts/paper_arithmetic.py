#!/usr/bin/env python3
"""What the FlowCalib paper's own tables imply, as docs/RESULTS.md quotes it.

Every number typed in below is the paper's (Tables 1-3, n = 1667 test samples). The script
checks two readings of its protocol against them: how the misaligned samples fall into the
severity bins under one |alpha| per sample or one per axis, and how many samples Table 3
implies are positive on each axis, against the counts of Table 2.

    python3 scripts/paper_arithmetic.py
"""
import math

N = 1667
TABLE1 = {"aligned": (527, 187), "hard": (173, 44), "medium": (87, 22), "easy": (566, 61)}
TABLE2 = {"roll": (104, 8), "pitch": (23, 70), "yaw": (112, 5), "roll+pitch": (92, 8),
          "roll+yaw": (102, 7), "pitch+yaw": (89, 12), "roll+pitch+yaw": (304, 17)}
TABLE3 = {"roll": (87.04, 86.60, 78.50), "pitch": (60.81, 55.87, 73.50), "yaw": (76.06, 63.82, 88.73)}
MIN_DEG, MAX_DEG = 0.5, 5.0


def wilson(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return 100 * max(0.0, centre - half), 100 * min(1.0, centre + half)


def up_to(x, k=1):
    """P(the largest of k draws of U[MIN_DEG, MAX_DEG] is at most x)."""
    return ((x - MIN_DEG) / (MAX_DEG - MIN_DEG)) ** k


def severity_shares(k):
    hard = up_to(1.0, k)
    return hard, up_to(2.0, k) - hard, 1 - up_to(2.0, k)


def main():
    misaligned = sum(sum(TABLE1[s]) for s in ("hard", "medium", "easy"))
    by_axes = {k: sum(sum(TABLE2[c]) for c in TABLE2 if c.count("+") == k - 1) for k in (1, 2, 3)}
    print(f"Table 1: {misaligned} misaligned samples; Table 2: {by_axes[1]} with one axis perturbed, "
          f"{by_axes[2]} with two, {by_axes[3]} with three\n")
    print("severity   paper   one |alpha| per sample   one per axis, the largest")
    per_sample = severity_shares(1)
    per_axis = [sum(by_axes[k] * severity_shares(k)[b] for k in by_axes) for b in range(3)]
    for b, name in enumerate(("hard", "medium", "easy")):
        print(f"{name:8} {sum(TABLE1[name]):7d} {misaligned * per_sample[b]:14.1f} ({per_sample[b] * 9:.0f}/9)"
              f" {per_axis[b]:17.1f}")
    print("(the paper's Hard and Medium rows hold 217 and 109: 2/9 and 1/9 of 953, the per-sample shares swapped)\n")

    print("axis    positives implied by Table 3   positives in Table 2")
    for axis, (acc, prec, rec) in TABLE3.items():
        a, p, r = acc / 100, prec / 100, rec / 100
        implied = N * (1 - a) / (1 - r + r * (1 - p) / p)  # from acc = (TP + TN) / N, p and r
        listed = sum(sum(counts) for c, counts in TABLE2.items() if axis in c.split("+"))
        print(f"{axis:6} {implied:18.0f} {listed:24d}")
    print()

    print("the paper's figures with their 95 % Wilson intervals")
    for name, (right, wrong) in list(TABLE1.items()) + list(TABLE2.items()):
        low, high = wilson(right, right + wrong)
        print(f"{name:15} {100 * right / (right + wrong):6.2f} [{low:.2f}, {high:.2f}]  ({right}/{right + wrong})")
    right = sum(r for r, _ in TABLE1.values())
    low, high = wilson(right, N)
    print(f"{'total':15} {100 * right / N:6.2f} [{low:.2f}, {high:.2f}]  ({right}/{N})")


if __name__ == "__main__":
    main()
