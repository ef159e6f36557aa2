#!/usr/bin/env python3
"""The drive stage that ships with each model (models/NAME/default/drive_model.yaml), fitted on
real logs rather than the synthetic world (docs/RESULTS.md, "A floor fitted on real logs").

A synthetic world does not know how a real car sits on a real road: the zero of the cues moves
from drive to drive by tenths of a degree to more than one. The drive stage's floor is that
spread (docs/DRIVE.md section 5). For each model NAME this runs experiments/real_floor.yaml
with the model's detector on the given logs (each log judged with a drive stage fitted on the
others, leave one log out), pools the three fits (per axis: the root mean square of their
floors, the mean of their correlations and priors; each log's drives count in two of the
three fits, so this is the floor one fit on all of them would give, up to the fits' own
correlations and their clip at zero) and writes it as the model's drive_model.yaml. The synthetic
world's own stays beside it as drive_model.synthetic.yaml (`detect --drive-model` takes it).

Usage: scripts/fit_real_floor.py --logs NUSCENES_LOG KITTI_STRAIGHT_LOG KITTI_STOPPING_LOG [--model NAME ...]
The logs are the development set's (tests/data/real/README.md names their sources), as folders
named nuscenes-scene-0523, kitti-raw-straight and kitti-raw-stopping (real_floor.yaml's splits).
"""
import argparse
import datetime
import json
import math
import pathlib
import subprocess
import sys

import yaml

REPOSITORY = pathlib.Path(__file__).resolve().parent.parent
VARIANTS = ("nuscenes", "kitti_straight", "kitti_stopping")
MARK = "Its drive stage (default/drive_model.yaml)"
LOG_NAMES = ("nuscenes-scene-0523", "kitti-raw-straight", "kitti-raw-stopping")


def pooled(files):
    fits = [yaml.safe_load(f.read_text()) for f in files]
    mean = lambda key, a: sum(f[key][a] for f in fits) / len(fits)
    return {
        "correlation": [mean("correlation", a) for a in range(3)],
        "floor_deg": [math.sqrt(sum(f["floor_deg"][a] ** 2 for f in fits) / len(fits)) for a in range(3)],
        "prior": [mean("prior", a) for a in range(3)],
    }


def fit(name, logs, flowcalib):
    model = REPOSITORY / "models" / name / "default"
    if not (model / "model.fcm").is_file():
        sys.exit(f"fit_real_floor: no model {model}/model.fcm (scripts/fit_models.sh {name} fits it)")
    out = REPOSITORY / "runs" / "real_floor" / name
    command = [flowcalib, "run", "experiments/real_floor.yaml", "--out", str(out),
               "--set", "dataset.logs=" + json.dumps([str(pathlib.Path(l).resolve()) for l in logs]),
               "--set", "detector.params.model=" + json.dumps(str(model / "model.fcm"))]
    subprocess.run(command, check=True, cwd=REPOSITORY)
    fitted = pooled([out / v / "drive_model.yaml" for v in VARIANTS])
    synthetic = model / "drive_model.synthetic.yaml"
    if not synthetic.exists():
        (model / "drive_model.yaml").rename(synthetic)
    source = "real logs " + ", ".join(LOG_NAMES) + " (scripts/fit_real_floor.py)"
    text = "# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.\n"
    for key in ("correlation", "floor_deg", "prior"):
        text += f"{key}: [{', '.join(repr(round(v, 6)) for v in fitted[key])}]\n"
    text += "fitted_on: " + json.dumps(source) + "\n"
    (model / "drive_model.yaml").write_text(text)
    version = subprocess.run([flowcalib, "--version"], check=True, capture_output=True, text=True).stdout.splitlines()[0]
    provenance = REPOSITORY / "models" / name / "PROVENANCE.md"
    kept = provenance.read_text().split(MARK)[0].rstrip("\n") + "\n"
    provenance.write_text(
        kept + f"\n{MARK} by `scripts/fit_real_floor.py --model {name}` with {version}, "
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%dT%H:%M:%SZ}: fitted on the three real development "
        "logs; the synthetic world's is default/drive_model.synthetic.yaml. Floor roll / pitch / yaw "
        + " / ".join(f"{v:.2f}" for v in fitted["floor_deg"]) + " deg.\n")
    print(f"fit_real_floor: models/{name}/default/drive_model.yaml: floor {fitted['floor_deg']}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--logs", nargs=3, required=True, metavar="LOG")
    parser.add_argument("--model", nargs="+", default=[p.stem for p in sorted((REPOSITORY / "models").glob("*.yaml"))])
    parser.add_argument("--flowcalib", default=str(REPOSITORY / "build" / "bin" / "flowcalib"))
    args = parser.parse_args()
    names = sorted(pathlib.Path(l).resolve().name for l in args.logs)
    if names != sorted(LOG_NAMES):
        sys.exit("fit_real_floor: --logs must be the folders " + ", ".join(LOG_NAMES) + " (real_floor.yaml's splits name them)")
    for name in args.model:
        fit(name, args.logs, args.flowcalib)


if __name__ == "__main__":
    main()
