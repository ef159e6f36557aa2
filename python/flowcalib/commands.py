"""detect, synth and plot from Python: each runs the command line's command of that name (the
`flowcalib` of this module's build or install) and reads back what it wrote. Options are the
command's own, as keywords: `sensor="hdl64e"` is `--sensor hdl64e`, `fail_on="misaligned"` is
`--fail-on misaligned`, a list is comma-separated, True is a flag, `set={"key.path": value}`
gives `--set key.path=VALUE` per key (values as JSON, which YAML reads)."""
import json
import os
import pathlib
import shutil
import subprocess
import tempfile

from ._flowcalib import Error
from .tables import columns


def program():
    """The flowcalib executable: FLOWCALIB_BIN when set, else bin/flowcalib in a folder above
    this package (build/bin of the build tree, PREFIX/bin of an install), else the PATH's."""
    if os.environ.get("FLOWCALIB_BIN"):
        return os.environ["FLOWCALIB_BIN"]
    for folder in pathlib.Path(__file__).resolve().parents:
        if (folder / "bin" / "flowcalib").is_file():
            return str(folder / "bin" / "flowcalib")
    found = shutil.which("flowcalib")
    if found is None:
        raise Error("no flowcalib executable beside the module nor on the PATH; FLOWCALIB_BIN names one")
    return found


def _arguments(options):
    args = []
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if key == "set":
            args += [a for k, v in value.items() for a in ("--set", f"{k}={json.dumps(v)}")]
        elif value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            args += [flag, ",".join(str(v) for v in value)]
        else:
            args += [flag, str(value)]
    return args


def _call(command, args, verdict_codes=()):
    """Runs `flowcalib -q COMMAND ARGS`; an Error with its message unless it exits 0 (or with
    one of `verdict_codes`); the exit status."""
    done = subprocess.run([program(), "-q", command, *args], capture_output=True, text=True)
    if done.returncode != 0 and done.returncode not in verdict_codes:
        lines = done.stderr.strip().splitlines()
        raise Error(lines[-1] if lines else f"flowcalib {command}: exit {done.returncode}")
    return done.returncode


class Verdict:
    """detect's outputs read back (README, "Reading a verdict"): `verdict` (aligned,
    misaligned or undecided, the worst of the drives), `drives` (verdict.json's, per drive and
    axis the estimate, interval, P, decision, change points, the corrected calibration), `data`
    (the whole verdict.json), `timeline` (timeline.csv as columns, a DataFrame with pandas),
    `folder` and `exit_code` (with fail_on: 3 misaligned, 4 not aligned)."""

    def __init__(self, folder, exit_code=0):
        self.folder = pathlib.Path(folder)
        self.exit_code = exit_code
        try:
            self.data = json.loads((self.folder / "verdict.json").read_text())
        except (OSError, ValueError) as e:
            raise Error(f"{self.folder / 'verdict.json'}: not readable JSON ({e})") from None
        self.verdict = self.data["verdict"]
        self.drives = self.data["drives"]
        self.timeline = columns(self.folder / "timeline.csv", empty_is_nan=True)

    def __repr__(self):
        return f"Verdict({self.verdict!r}, drives={[d['drive'] for d in self.drives]}, folder={str(self.folder)!r})"


def detect(log=None, model=None, out=None, **options):
    """`flowcalib detect --log LOG [--model MODEL] --out OUT` with the other options as
    keywords (`points=`, `extrinsic=`, `nuscenes=` ... instead of a log folder); into a new
    temporary folder unless `out` names one. Returns its Verdict."""
    out = pathlib.Path(out) if out is not None else pathlib.Path(tempfile.mkdtemp(prefix="flowcalib-detect-"))
    args = _arguments({"log": log, "model": model, "out": out, **options})
    return Verdict(out, _call("detect", args, verdict_codes=(3, 4)))


def synth(out, **options):
    """`flowcalib synth --out OUT` (a synthetic dataset in the nuScenes layout) with the other
    options as keywords (`scenes=4`, `misalign=(0, 1.2, 0)`, `set={"seconds": 5}`); its folder."""
    _call("synth", _arguments({"out": out, **options}))
    return pathlib.Path(out)


def plot(*runs, out=None, **options):
    """`flowcalib plot RUN_DIR... [--out OUT]` (`format=["png", "pdf"]`); the figures written."""
    if not runs:
        raise Error("plot: name a run folder or more")
    folder = pathlib.Path(out) if out is not None else pathlib.Path(runs[0]) / "plots"
    _call("plot", [str(r) for r in runs] + _arguments({"out": out, **options}))
    return sorted(f for f in folder.iterdir() if f.is_file())
