"""The `python` detector plugin: a Python detector beside motion_geometry in one experiment,
what it is given, and its errors as one-line messages naming the sample (run by ctest)."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import flowcalib

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python_detector" / "python_detector.yaml"
SMALL = {"dataset.train_scenes": 2, "dataset.test_scenes": 1, "dataset.seconds": 3}  # the example, cut for time


def cli(*args):
    sets = [a for key, value in SMALL.items() for a in ("--set", f"{key}={value}")]
    return subprocess.run([os.environ["FLOWCALIB_BIN"], *args, *sets], capture_output=True, text=True)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """One run folder for every test: the flows, computed once, come from its cache after."""
    return tmp_path_factory.mktemp("python_detector")


def test_a_python_detector_runs_beside_motion_geometry_in_one_table(folder):
    r = cli("-q", "run", str(EXAMPLE), "--out", str(folder / "run"))
    assert r.returncode == 0, r.stderr
    assert "| motion_and_ground | motion_only | python_logistic |" in r.stdout
    run = flowcalib.Run(folder / "run")
    assert run.variants == ["motion_and_ground", "motion_only", "python_logistic"]
    theirs, ours = run.metrics["motion_and_ground"], run.metrics["python_logistic"]
    assert ours["test_samples"] == theirs["test_samples"] > 0
    predictions = run.predictions["python_logistic"]
    assert ((predictions["p_global"] >= 0) & (predictions["p_global"] <= 1)).all()
    assert (folder / "run" / "python_logistic" / "cue_logistic.json").is_file()  # fit() was given the variant's folder
    assert "cue_logistic: fitted on " in (folder / "run" / "log.txt").read_text()  # ... and the run's log
    for column in ("roll_pred_deg", "yaw_sigma_deg"):  # not estimated: NaN, as flowcalib_net's
        assert np.isnan(np.asarray(predictions[column], dtype=float)).all()


def test_inside_python_the_running_interpreter_serves_the_detector(folder):
    run = flowcalib.run(EXAMPLE, overrides=SMALL, out=folder / "run", variant="python_logistic")
    assert run.variants == ["python_logistic"] and run.metrics["python_logistic"]["test_samples"] > 0


DETECTORS = '''
import numpy as np

class Base:
    features = ["motion_cues"]
    def __init__(self, params):
        self.params = params
    def predict(self, sample):
        return {"p_global": 0.25, "p_axis": [0.1, 0.2, 0.9]}

class Checking(Base):
    """Fails unless it is given what docs/PYTHON.md says, so that the run tells."""
    reads_flow = True
    estimates_angles = True
    def fit(self, train, validation, context):
        # l2: the example's; yes: true, as a C++ plugin's bool parameter reads it
        assert self.params == {"l2": 1.0, "answer": 42, "scale": 1.5, "name": "x", "flag": True, "big": 1e10}, self.params
        assert len(train) > 0 and validation == [] and context["threads"] >= 1
        truth = train[0]["truth"]
        assert truth["angles_deg"].shape == (3,) and len(truth["perturbed"]) == 3 and truth["frame"] == "vehicle"
        assert isinstance(truth["misaligned"], bool)
    def predict(self, sample):
        assert sample["features"]["motion_cues"].shape == (1, 9), sample["features"]["motion_cues"].shape
        assert sample["features"]["motion_cues"].dtype == np.float32
        flow = sample["flow"]
        assert flow["anchor"].shape[1] == 3 and len(flow["steps"]) == 4 and len(flow["dt"]) == 4  # 5 frames
        assert flow["steps"][0].shape == flow["anchor"].shape
        assert sample["axes"].shape == (3, 3) and sample["ground"].shape == (5, 4)
        return {"p_global": np.float64(0.75), "p_axis": np.array([0.1, 0.2, 0.9]), "angle_deg": [0.5, -1, 2],
                "sigma_deg": [1, 1, 1], "observable": [True, False, True], "misaligned": False}

class Raising(Base):
    def predict(self, sample):
        raise ValueError("no answer for this sample")

class FitRaising(Base):
    def fit(self, train, validation, context):
        raise KeyError("weights")

class NotADict(Base):
    def predict(self, sample):
        return [0.5, 0.5]

class NoAxes(Base):
    def predict(self, sample):
        return {"p_global": 0.5}

class OutOfRange(Base):
    def predict(self, sample):
        return {"p_global": 1.5, "p_axis": [0, 0, 0]}

class UnknownKey(Base):
    def predict(self, sample):
        return {"p_global": 0.5, "p_axis": [0, 0, 0], "p_roll": 0.5}

class AnglesMissing(Base):
    estimates_angles = True

class BadFeatures(Base):
    features = "motion_cues"

class UnlistedFeatures(Base):
    features = ["flow_points"]
'''


def run_detector(folder, cls, params=""):
    (folder / "detectors.py").write_text(DETECTORS)
    experiment = folder / "detectors.yaml"
    experiment.write_text(f"_base_: {EXAMPLE}\nvariants:\n  python_logistic:\n"
                          f"    detector.params: {{module: detectors, class: {cls}{params}}}\n")
    return cli("-q", "run", str(experiment), "--out", str(folder / "run"), "--variant", "python_logistic")


def test_a_detector_gets_its_params_features_flow_and_truths_and_its_answers_are_written(folder):
    r = run_detector(folder, "Checking", ", answer: 42, scale: 1.5, name: x, flag: yes, big: 10000000000")
    assert r.returncode == 0, r.stderr
    predictions = flowcalib.Run(folder / "run" / "python_logistic").predictions["python_logistic"]
    assert (predictions["p_global"] == 0.75).all() and (predictions["misaligned_pred"] == 0).all()
    assert (predictions["p_yaw"] == 0.9).all() and (predictions["yaw_pred"] == 1).all() and (predictions["roll_pred"] == 0).all()
    assert (predictions["pitch_pred_deg"] == -1).all() and (predictions["roll_sigma_deg"] == 1).all()


@pytest.mark.parametrize("cls, message", [
    ("Raising", r"python detectors\.Raising: predict\(\S+\): ValueError: no answer for this sample"),
    ("FitRaising", r"detector 'python' failed to fit: python detectors\.FitRaising: fit: KeyError: 'weights'"),
    ("NotADict", r"python detectors\.NotADict: predict\(\S+\) returned a list, expected a dict"),
    ("NoAxes", r"python detectors\.NoAxes: predict\(\S+\) returned no 'p_axis'"),
    ("OutOfRange", r"python detectors\.OutOfRange: predict\(\S+\): 'p_global' is not a probability in \[0, 1\]"),
    ("UnknownKey", r"python detectors\.UnknownKey: predict\(\S+\) returned the unknown key 'p_roll'; known: p_global"),
    ("AnglesMissing", r"python detectors\.AnglesMissing: predict\(\S+\) returned no 'angle_deg'"),
    ("BadFeatures", r"python detectors\.BadFeatures: features is a list of feature block names"),
    ("UnlistedFeatures", r"flow_points"),
])
def test_a_detector_that_fails_stops_the_run_with_a_one_line_error(folder, cls, message):
    r = run_detector(folder, cls)
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("flowcalib: error: "), r.stderr
    assert __import__("re").search(message, r.stderr), r.stderr


def test_the_command_line_describes_both_python_plugins():
    r = subprocess.run([os.environ["FLOWCALIB_BIN"], "plugins", "describe", "python"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "python (flow plugin, " in r.stdout and "python (detector plugin, " in r.stdout
    assert "fit() once, predict() per sample" in r.stdout and "estimate() called per pair" in r.stdout
