#!/usr/bin/env python3
"""docs/RESULTS.md's "Real logs" table: `flowcalib detect --log` on each log folder as its
extrinsic.txt calibrates it, then with that extrinsic rotated by DEG degrees about the
vehicle's roll, pitch and yaw axes in turn (R' = Rz Ry Rx of the error times R, the
translation rotated with it, as an injected error moves the sensor). Prints one Markdown row a
run: the final estimate and decision per axis, the verdict, and how far the rotated axis's
estimate moved from the calibrated run's.

Usage: scripts/real_logs.py LOG [LOG...] [--model M] [--degrees 1] [--flowcalib build/bin/flowcalib]
"""
import argparse
import csv
import math
import pathlib
import subprocess
import sys
import tempfile

AXES = ("roll", "pitch", "yaw")


def rotation(roll, pitch, yaw):
    r, p, y = (math.radians(v) for v in (roll, pitch, yaw))
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def times(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rotated_extrinsic(values, error_deg):
    """x,y,z,roll,pitch,yaw of the extrinsic `values` after the vehicle-axis rotation `error_deg`."""
    e = rotation(*error_deg)
    m = times(e, rotation(*values[3:]))
    t = [sum(e[i][k] * values[k] for k in range(3)) for i in range(3)]
    angles = (math.atan2(m[2][1], m[2][2]), math.asin(max(-1.0, min(1.0, -m[2][0]))), math.atan2(m[1][0], m[0][0]))
    return t + [math.degrees(a) for a in angles]


def read_extrinsic(log):
    lines = (log / "extrinsic.txt").read_text().splitlines()
    values = [float(v) for line in lines if not line.lstrip().startswith("#") for v in line.replace(",", " ").split()]
    if len(values) != 6:
        sys.exit(f"real_logs: {log / 'extrinsic.txt'}: expected 6 numbers, found {len(values)}")
    return values


def detect(args, log, extrinsic):
    with tempfile.TemporaryDirectory() as out:
        command = [args.flowcalib, "-q", "detect", "--log", str(log), "--out", out,
                   "--extrinsic", ",".join(f"{v:.9f}" for v in extrinsic)]
        if args.model:
            command += ["--model", args.model]
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"real_logs: {' '.join(command)}: exit {done.returncode}: {done.stderr.strip()}")
        with open(pathlib.Path(out) / "timeline.csv", newline="") as f:
            return list(csv.DictReader(f))[-1]


def cell(row, axis):
    value = row[f"{axis}_deg"]
    return f"{float(value):+.2f} {row[f'{axis}_decision']}" if value else row[f"{axis}_decision"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("logs", nargs="+", type=pathlib.Path)
    parser.add_argument("--model", default="")
    parser.add_argument("--degrees", type=float, default=1.0)
    parser.add_argument("--flowcalib", default="build/bin/flowcalib")
    args = parser.parse_args()
    print("| log | extrinsic | seconds | roll (deg) | pitch (deg) | yaw (deg) | verdict | moved by |")
    print("| --- | --- | ---: | --- | --- | --- | --- | ---: |")
    for log in args.logs:
        published = read_extrinsic(log)
        base = detect(args, log, published)
        print(f"| {log.name} | as published | {float(base['time']):.1f} | " + " | ".join(cell(base, a) for a in AXES) +
              f" | {base['decision']} | |")
        for i, axis in enumerate(AXES):
            error = [0.0, 0.0, 0.0]
            error[i] = args.degrees
            row = detect(args, log, rotated_extrinsic(published, error))
            moved = (f"{float(row[f'{axis}_deg']) - float(base[f'{axis}_deg']):+.2f}"
                     if row[f"{axis}_deg"] and base[f"{axis}_deg"] else "n/a")
            print(f"| {log.name} | {axis} {args.degrees:+g} | {float(row['time']):.1f} | " +
                  " | ".join(cell(row, a) for a in AXES) + f" | {row['decision']} | {moved} |")


if __name__ == "__main__":
    main()
