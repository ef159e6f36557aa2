#!/usr/bin/env python3
"""docs/RESULTS.md's "Real logs" table: `flowcalib detect --log` on each log folder as its
extrinsic.txt calibrates it, then with that extrinsic rotated by DEG degrees about the
vehicle's roll, pitch and yaw axes in turn (R' = Rz Ry Rx of the error times R, the
translation rotated with it, as an injected error moves the sensor). Prints one Markdown row a
run: the final estimate and decision per axis, the verdict, and how far the rotated axis's
estimate moved from the calibrated run's.

With --cues, instead: per log, the median of each cue's own reading over the keyframes where it
has evidence (detect's cues.csv, before the model's references), beside the reference the model
subtracts (its model.fcm's noise biases): where a log's zero goes, cue by cue. In brackets: the
keyframes with evidence; the keyframes more than 1 degree from that median.

With --arc, instead: per log, from its poses.tum alone, how well the vehicle's origin follows
the translation cue's arc model between consecutive sweeps (the chord along the half-turned
forward axis, docs/PROTOCOL.md section 1): the chord's yaw against that axis (lever arm and
side slip together), with the speed, turn rate and travel per interval.

Usage: scripts/real_logs.py LOG [LOG...] [--model M] [--degrees 1] [--cues | --arc] [--set KEY=VALUE ...]
                            [--flowcalib build/bin/flowcalib]
"""
import argparse
import csv
import json
import math
import statistics
import pathlib
import subprocess
import sys
import tempfile

AXES = ("roll", "pitch", "yaw")
REPOSITORY = pathlib.Path(__file__).resolve().parent.parent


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


def detect(args, log, extrinsic, output="timeline.csv"):
    """The rows of detect's `output` for the log judged with this extrinsic."""
    with tempfile.TemporaryDirectory() as out:
        command = [args.flowcalib, "-q", "detect", "--log", str(log), "--out", out,
                   "--extrinsic", ",".join(f"{v:.9f}" for v in extrinsic)]
        if args.model:
            command += ["--model", args.model]
        for override in args.set:
            command += ["--set", override]
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"real_logs: {' '.join(command)}: exit {done.returncode}: {done.stderr.strip()}")
        with open(pathlib.Path(out) / output, newline="") as f:
            return list(csv.DictReader(f))


# cues.csv's columns of each cue: its angles and its weight.
CUES = {"translation": (("pitch", "yaw"), "translation_weight_m2"),
        "rotation_axis": (("roll", "pitch"), "rotation_axis_weight_rad2"),
        "ground": (("roll", "pitch"), "ground_frames")}


def model_references(model):
    """{(cue, axis): bias} of a motion_geometry model.fcm's header (its noise models)."""
    path = pathlib.Path(model) / "model.fcm"
    with open(path, "rb") as f:
        if f.readline().strip() != b"FLOWCALIB-MODEL":
            sys.exit(f"real_logs: {path}: not a FlowCalib model")
        fields = dict(f.readline().decode().split(" ", 1) for _ in range(3))
        header = f.read(int(fields["header"])).decode()
    references, path_of = {}, []
    for line in header.splitlines():
        depth, key = (len(line) - len(line.lstrip())) // 2, line.strip().rstrip(":")
        path_of = path_of[:depth] + [key.split(":")[0]]
        if len(path_of) == 4 and path_of[0] == "noise" and path_of[3] == "bias":
            references[(path_of[1], path_of[2])] = float(key.split(":")[1])
    return references


def shipped_model(args):
    binary = pathlib.Path(args.flowcalib).resolve()
    return args.model or str(binary.parent.parent / "share/flowcalib/models/synthetic-hdl32e/default")


def cue_table(args):
    references = model_references(shipped_model(args))
    columns = [(cue, axis) for cue, (axes, _) in CUES.items() for axis in axes]
    print("| log | " + " | ".join(f"{cue} {axis}" for cue, axis in columns) + " | ground offset (m) |")
    print("| --- |" + " ---: |" * (len(columns) + 1))
    print("| the model's reference | " + " | ".join(f"{references.get(c, 0):+.2f}" for c in columns) + " | |")
    for log in args.logs:
        rows = detect(args, log, read_extrinsic(log), "cues.csv")
        cells = []
        for cue, axis in columns:
            weight = CUES[cue][1]
            values = [float(r[f"{cue}_{axis}_deg"]) for r in rows if float(r[weight]) > 0]
            median = statistics.median(values) if values else 0
            far = sum(abs(v - median) > 1 for v in values)
            cells.append(f"{median:+.2f} ({len(values)}; {far})" if values else "n/a")
        offset = statistics.median(float(r["ground_offset_m"]) for r in rows)
        print(f"| {log.name} | " + " | ".join(cells) + f" | {offset:.2f} |")


def quaternion_rotate(q, v):
    """v rotated by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    u = (y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0])
    uu = (y * u[2] - z * u[1], z * u[0] - x * u[2], x * u[1] - y * u[0])
    return [v[i] + 2 * (w * u[i] + uu[i]) for i in range(3)]


def quaternion_product(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def arc_rows(log):
    """(time, speed m/s, turn deg/s, travel m, chord yaw against the half-turned axis deg) per interval."""
    poses = [[float(v) for v in line.split()] for line in (log / "poses.tum").read_text().splitlines() if line.strip()]
    rows = []
    for a, b in zip(poses, poses[1:]):
        inverse = (-a[4], -a[5], -a[6], a[7])
        q = quaternion_product(inverse, b[4:8])
        q = q if q[3] >= 0 else tuple(-c for c in q)
        chord = quaternion_rotate(inverse, [b[i] - a[i] for i in (1, 2, 3)])
        norm = math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + (q[3] + 1) ** 2)
        half_inverse = (-q[0] / norm, -q[1] / norm, -q[2] / norm, (q[3] + 1) / norm)
        d = quaternion_rotate(half_inverse, chord)
        turn = math.degrees(2 * math.atan2(math.copysign(math.hypot(*q[:3]), q[2]), q[3]))
        dt, travel = b[0] - a[0], math.sqrt(sum(c * c for c in chord))
        rows.append((b[0], travel / dt, turn / dt, travel, math.degrees(math.atan2(d[1], d[0]))))
    return rows


def arc_table(args):
    print("| log | intervals | speed (m/s) | turn rate, largest (deg/s) | travel an interval (m) | chord yaw against the arc model (deg) |")
    print("| --- | ---: | --- | ---: | --- | --- |")
    for log in args.logs:
        rows = arc_rows(log)
        span = lambda k, f="{:.2f}": f"{f.format(min(r[k] for r in rows))} to {f.format(max(r[k] for r in rows))}"
        turn = max(abs(r[2]) for r in rows)
        print(f"| {log.name} | {len(rows)} | {span(1, '{:.1f}')} | {turn:.1f} | {span(3)} | {span(4, '{:+.2f}')} |")


def cell(row, axis):
    value = row[f"{axis}_deg"]
    return f"{float(value):+.2f} {row[f'{axis}_decision']}" if value else row[f"{axis}_decision"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("logs", nargs="+", type=pathlib.Path)
    parser.add_argument("--model", default="")
    parser.add_argument("--degrees", type=float, default=1.0)
    parser.add_argument("--flowcalib", default="build/bin/flowcalib")
    parser.add_argument("--cues", action="store_true", help="each cue's own reading per log, beside the model's reference")
    parser.add_argument("--arc", action="store_true", help="per log, from its poses alone: the vehicle's path against the arc model")
    parser.add_argument("--set", action="append", default=[], help="a key of the model's config for detect: key.path=value")
    parser.add_argument("--leave-one-out", action="store_true",
                        help="judge each log with the model's references refitted on the other logs (one car's drives)")
    args = parser.parse_args()
    if args.cues:
        return cue_table(args)
    if args.arc:
        return arc_table(args)
    print("| log | extrinsic | seconds | roll (deg) | pitch (deg) | yaw (deg) | verdict | moved by |")
    print("| --- | --- | ---: | --- | --- | --- | --- | ---: |")
    for log in args.logs:
        if not args.leave_one_out:
            sensitivity_rows(args, log)
            continue
        with tempfile.TemporaryDirectory() as work:
            refit = argparse.Namespace(**vars(args))
            refit.model = references_from(args, [other for other in args.logs if other != log], log, pathlib.Path(work))
            sensitivity_rows(refit, log)


def references_from(args, logs, held_out, work):
    """A run that refits the shipped model's references on `logs` with nothing injected (the
    experiment it was fitted with, models/NAME.yaml, on these logs; `held_out` its test split);
    its variant folder."""
    model = pathlib.Path(shipped_model(args))
    experiment = {
        "_base_": str(REPOSITORY / "models" / f"{model.parent.name}.yaml"), "name": "references",
        "dataset": {"source": "logs", "logs": [str(log.resolve()) for log in logs + [held_out]],
                    "train_logs": [log.name for log in logs], "test_logs": [held_out.name]},
        "injection": {"mix": [1, 0, 0, 0, 0, 0, 0, 0], "aligned_max_deg": 0},
        "detector": {"params": {"model": str(model / "model.fcm"), "refit_references": True}},
        "evaluation": {"mode": "keyframe"},
    }
    (work / "references.yaml").write_text(json.dumps(experiment))  # JSON is YAML: no value spliced into syntax
    command = [args.flowcalib, "-q", "run", str(work / "references.yaml"), "--variant", model.name, "--out", str(work / "run")]
    for override in args.set:
        command += ["--set", override]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"real_logs: {' '.join(command)}: exit {done.returncode}: {done.stderr.strip()}")
    return str(work / "run" / model.name)


def sensitivity_rows(args, log):
    """The log as published and with its extrinsic rotated about each axis: a Markdown row each."""
    published = read_extrinsic(log)
    base = detect(args, log, published)[-1]
    print(f"| {log.name} | as published | {float(base['time']):.1f} | " + " | ".join(cell(base, a) for a in AXES) +
          f" | {base['decision']} | |")
    for i, axis in enumerate(AXES):
        error = [0.0, 0.0, 0.0]
        error[i] = args.degrees
        row = detect(args, log, rotated_extrinsic(published, error))[-1]
        moved = (f"{float(row[f'{axis}_deg']) - float(base[f'{axis}_deg']):+.2f}"
                 if row[f"{axis}_deg"] and base[f"{axis}_deg"] else "n/a")
        print(f"| {log.name} | {axis} {args.degrees:+g} | {float(row['time']):.1f} | " +
              " | ".join(cell(row, a) for a in AXES) + f" | {row['decision']} | {moved} |")


if __name__ == "__main__":
    main()
