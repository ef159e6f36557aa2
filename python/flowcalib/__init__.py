"""FlowCalib from Python (docs/PYTHON.md): point files and flow plugins on numpy arrays,
experiment files run and their run folders read back.

    import flowcalib
    flow, info = flowcalib.flow(source, target, plugin="icp", max_iterations=50)
    run = flowcalib.run("experiments/quickstart.yaml", overrides={"dataset.test_scenes": 4})
    run.metrics["motion_and_ground"]["metrics"]
"""
import json
import pathlib

from . import _flowcalib
from ._flowcalib import Error, __version__, describe, flow, plugins, read_points
from .commands import Verdict, detect, plot, synth
from .tables import columns

__all__ = ["Error", "Run", "Verdict", "describe", "detect", "flow", "plot", "plugins", "read_points", "run", "synth"]


def _override_list(overrides):
    """{"key.path": value} (values as JSON, which YAML reads), ["key.path=value", ...] or
    one "key.path=value"."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{key}={json.dumps(value)}" for key, value in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    return [str(o) for o in overrides]


def _json(file):
    """A JSON file a run wrote; an Error naming it when it is not JSON."""
    try:
        return json.loads(file.read_text())
    except (OSError, ValueError) as e:
        raise Error(f"{file}: not readable JSON ({e})") from None


def run(path, overrides=None, out=None, variant=None):
    """Runs an experiment file as `flowcalib -q run` does (into runs/NAME unless `out`
    says where) and returns what it ran read back, a Run: the run folder, or the variant's
    folder in it when `variant` names one."""
    folder = pathlib.Path(_flowcalib.run(str(path), _override_list(overrides), None if out is None else str(out), variant))
    return Run(folder if variant is None else folder / variant)


class Run:
    """A run folder (or one variant's folder) read back: `variants` (their names, sorted),
    `metrics` ({variant: its metrics.json}) and `predictions` ({variant: its test
    predictions as columns, or a DataFrame with pandas})."""

    def __init__(self, folder):
        self.folder = pathlib.Path(folder)
        if (self.folder / "metrics.json").is_file():
            found = {self.folder.name: self.folder}
        elif self.folder.is_dir():
            found = {d.name: d for d in sorted(self.folder.iterdir()) if (d / "metrics.json").is_file()}
        else:
            found = {}
        if not found:
            raise Error(f"{self.folder}: not a run folder (no variant folder with a metrics.json)")
        self.variants = list(found)
        self.metrics = {v: _json(d / "metrics.json") for v, d in found.items()}
        self.predictions = {v: columns(d / "predictions.csv") for v, d in found.items()}

    def __repr__(self):
        return f"Run({str(self.folder)!r}, variants={self.variants})"
