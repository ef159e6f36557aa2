#!/usr/bin/env python3
"""The paper's Tables 1-3 beside variants of our runs, as docs/RESULTS.md shows them.

Each column is LABEL=PATH, PATH a variant folder of a run (it holds metrics.json). Every
share comes with its 95 % Wilson interval; the paper's column is its own figures
(scripts/paper_arithmetic.py), with intervals from its counts where it gives them.

    python3 scripts/results_tables.py flowcalib_net=runs/paper_protocol/flowcalib_net \\
        motion_geometry=runs/paper_protocol/motion_geometry
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paper_arithmetic import TABLE1, TABLE2, TABLE3, wilson  # noqa: E402

RANGES = {"aligned": "[-0.4, 0.4]", "hard": "(0.5, 1]", "medium": "(1, 2]", "easy": "(2, 5]", "total": ""}


def rate(right, total):
    if total == 0:
        return "n/a"
    low, high = wilson(right, total)
    return f"{100 * right / total:.2f} [{low:.1f}, {high:.1f}]"


def count_row(rows, category):
    for r in rows:
        if r["category"] == category:
            return r["correct"], r["correct"] + r["incorrect"]
    raise SystemExit(f"no row '{category}'")


def table(header, rows, left=1):
    out = ["| " + " | ".join(header) + " |", "| " + " | ".join(["---"] * left + ["---:"] * (len(header) - left)) + " |"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def main(args):
    if not args:
        raise SystemExit(__doc__)
    columns = []
    for arg in args:
        label, _, path = arg.partition("=")
        with open(os.path.join(path, "metrics.json")) as f:
            columns.append((label, json.load(f)))
    labels = [label for label, _ in columns]
    frames = sorted({m["metrics"]["axis_frame"] for _, m in columns})
    print(f"Axes of roll, pitch, yaw in our columns: {', '.join(frames)}; the paper names its own.\n")

    rows = []
    paper1 = dict(TABLE1, total=(sum(r for r, _ in TABLE1.values()), sum(w for _, w in TABLE1.values())))
    for cat in ("aligned", "hard", "medium", "easy", "total"):
        samples = {count_row(m["metrics"]["severity"], cat)[1] for _, m in columns}
        right, wrong = paper1[cat]
        rows.append([cat, RANGES[cat], f"{right + wrong}", rate(right, right + wrong),
                     "/".join(str(n) for n in sorted(samples))] +
                    [rate(*count_row(m["metrics"]["severity"], cat)) for _, m in columns])
    print("Table 1: global detection by severity (correct %, 95 % interval)\n")
    print(table(["Category", "Rot. error (deg)", "paper n", "paper", "our n"] + labels, rows, left=2))

    rows = []
    for comb, (right, wrong) in TABLE2.items():
        samples = {count_row(m["metrics"]["combination"], comb)[1] for _, m in columns}
        rows.append([comb, f"{right + wrong}", rate(right, right + wrong), "/".join(str(n) for n in sorted(samples))] +
                    [rate(*count_row(m["metrics"]["combination"], comb)) for _, m in columns])
    print("Table 2: misaligned samples detected, by perturbed axes (share correct %, 95 % interval)\n")
    print(table(["Axes", "paper n", "paper", "our n"] + labels, rows))

    rows = []
    for i, axis in enumerate(("roll", "pitch", "yaw")):
        for j, metric in enumerate(("accuracy", "precision", "recall")):
            cells = []
            for _, m in columns:
                a = m["metrics"]["axes"][i]
                right, total = {"accuracy": (a["tp"] + a["tn"], a["tp"] + a["tn"] + a["fp"] + a["fn"]),
                                "precision": (a["tp"], a["tp"] + a["fp"]), "recall": (a["tp"], a["tp"] + a["fn"])}[metric]
                cells.append(rate(right, total))
            rows.append([axis, metric, f"{TABLE3[axis][j]:.2f}"] + cells)
    print("Table 3: per-axis detection (%, 95 % interval; the paper gives no counts for an interval)\n")
    print(table(["Axis", "metric", "paper"] + labels, rows, left=2))

    rows = [[label, f"{m['metrics']['roc_auc']:.3f}", f"{m['metrics']['ece']:.3f}", str(m["train_samples"]),
             str(m["test_samples"]), f"{m['fit_seconds']:.1f}"] for label, m in columns]
    print("Beside the paper's tables (it gives none of these)\n")
    print(table(["column", "ROC AUC", "ECE", "train samples", "test samples", "fit s"], rows))


if __name__ == "__main__":
    main(sys.argv[1:])
