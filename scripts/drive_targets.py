#!/usr/bin/env python3
"""The drive targets of docs/RESULTS.md ("Real logs") from runs' drives.csv: misaligned drives
(an axis at 0.5 degrees or more) ending with exactly their axes called misaligned, aligned
drives ending misaligned (false alarms; the run's own tables count those ever called
misaligned), change points on aligned drives, the share of final 95 % intervals (timeline.csv)
that hold the true angle, each axis's final angle MAE where it was estimated, and the floor these
drives would fit (docs/DRIVE.md section 5: sqrt(mean(error^2 - s^2)) of the final estimates,
s their interval's standard error); counts with 95 % Wilson intervals, per variant and over all
the variants given. Then each aligned drive ever called misaligned: when, on which axis, its
true angle and the estimate then.

Usage: scripts/drive_targets.py VARIANT_DIR [VARIANT_DIR...]
"""
import csv
import math
import pathlib
import sys

AXES = ("roll", "pitch", "yaw")


def wilson(k, n, z=1.96):
    if n == 0:
        return "n/a"
    p, d = k / n, 1 + z * z / n
    centre, half = p + z * z / (2 * n), z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    low, high = max(0.0, (centre - half) / d), min(1.0, (centre + half) / d)
    return f"{k}/{n} = {100 * p:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def exact(row):
    return all((abs(float(row[f"{a}_true"])) >= 0.5) == (row[f"{a}_decision"] == "misaligned") for a in AXES)


def covers(row, axis):
    low, high = row[f"{axis}_low"], row[f"{axis}_high"]
    return float(low) <= float(row[f"{axis}_true"]) <= float(high)


def floor(rows, axis):
    excess = [(float(r[f"{axis}_deg"]) - float(r[f"{axis}_true"])) ** 2 -
              ((float(r[f"{axis}_high"]) - float(r[f"{axis}_low"])) / 3.919928) ** 2 for r in rows if r[f"{axis}_deg"]]
    return f"{math.sqrt(max(0.0, sum(excess) / len(excess))):.3f}" if excess else "n/a"


def tally(rows):
    misaligned = [r for r in rows if r["combination"] != "aligned"]
    aligned = [r for r in rows if r["combination"] == "aligned"]
    estimated = [(r, a) for r in rows for a in AXES if r[f"{a}_deg"]]
    errors = {a: [abs(float(r[f"{a}_deg"]) - float(r[f"{a}_true"])) for r in rows if r[f"{a}_deg"]] for a in AXES}
    return (sum(map(exact, misaligned)), len(misaligned), sum(r["decision"] == "misaligned" for r in aligned), len(aligned),
            sum(int(r["changes"]) for r in aligned), sum(covers(r, a) for r, a in estimated), len(estimated), errors,
            " / ".join(floor(rows, a) for a in AXES))


def line(name, t):
    k, n, fa, m, changes, covered, intervals, errors, floors = t
    mae = ", ".join(f"{a} {sum(e) / len(e):.3f} ({len(e)})" if e else f"{a} n/a" for a, e in errors.items())
    return f"| {name} | {wilson(k, n)} | {wilson(fa, m)} | {changes} | {wilson(covered, intervals)} | {mae} | {floors} |"


def with_timeline(folder, rows):
    """Each drive's row with its axes' last 95 % interval from timeline.csv (x_low, x_high) and
    its first keyframe with an axis called misaligned (first_alarm, or None)."""
    last, first_alarm = {}, {}
    with open(folder / "timeline.csv", newline="") as f:
        for r in csv.DictReader(f):
            last[r["drive"]] = r
            if r["drive"] not in first_alarm and any(r[f"{a}_decision"] == "misaligned" for a in AXES):
                first_alarm[r["drive"]] = r
    for row in rows:
        for a in AXES:
            row[f"{a}_low"], row[f"{a}_high"] = last[row["drive"]][f"{a}_low_deg"], last[row["drive"]][f"{a}_high_deg"]
        row["first_alarm"] = first_alarm.get(row["drive"])
    return rows


def false_alarms(name, rows):
    for r in rows:
        alarm = r["first_alarm"]
        if r["combination"] == "aligned" and alarm:
            axes = ", ".join(f"{a} true {float(r[f'{a}_true']):+.2f} read {float(alarm[f'{a}_deg']):+.2f}"
                             for a in AXES if alarm[f"{a}_decision"] == "misaligned")
            print(f"- {name}: {r['drive']} called misaligned at {float(alarm['time']):.1f} s: {axes}")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    print("| variant | exactly their axes, misaligned drives | aligned drives ending misaligned | change points, aligned drives "
          "| final intervals holding the true angle | final angle MAE, deg (drives) | floor fitted on them, roll / pitch / yaw |")
    print("| --- | --- | --- | ---: | --- | --- | --- |")
    variants = []
    for folder in map(pathlib.Path, sys.argv[1:]):
        with open(folder / "drives.csv", newline="") as f:
            variants.append((f"{folder.parent.name}/{folder.name}", with_timeline(folder, list(csv.DictReader(f)))))
        print(line(*variants[-1][:1], tally(variants[-1][1])))
    if len(variants) > 1:
        print(line("all", tally([r for _, rows in variants for r in rows])))
    for name, rows in variants:
        false_alarms(name, rows)


if __name__ == "__main__":
    main()
