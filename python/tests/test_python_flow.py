"""The `python` flow plugin: a Python estimator beside icp in one experiment, from the
command line and from inside Python, and its errors as counted skips (run by ctest)."""
import os
import pathlib
import subprocess

import pytest

import flowcalib

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python_flow" / "python_flow.yaml"
SMALL = {"dataset.train_scenes": 1, "dataset.test_scenes": 1, "dataset.seconds": 2.5}  # the example, cut for time


def cli(*args):
    sets = [a for key, value in SMALL.items() for a in ("--set", f"{key}={value}")]
    return subprocess.run([os.environ["FLOWCALIB_BIN"], *args, *sets], capture_output=True, text=True)


def with_module(experiment, params):
    """The example at `experiment`, its python_nn variant's estimator given by `params`: a
    module beside `experiment`."""
    experiment.write_text(f"_base_: {EXAMPLE}\nvariants:\n  python_nn: {{flow.params: {{{params}}}}}\n")


def test_a_python_estimator_runs_beside_icp_in_one_table(tmp_path):
    r = cli("-q", "run", str(EXAMPLE), "--out", str(tmp_path / "run"))
    assert r.returncode == 0, r.stderr
    assert "| motion_and_ground | motion_only | python_nn |" in r.stdout  # the quickstart's two and the Python one
    run = flowcalib.Run(tmp_path / "run")
    assert run.variants == ["motion_and_ground", "motion_only", "python_nn"]
    icp, python = run.metrics["motion_and_ground"], run.metrics["python_nn"]
    assert icp["test_samples"] == python["test_samples"] > 0
    assert python["skipped"] == {}  # no sample skipped, by reason


def test_an_edited_estimator_does_not_reuse_the_flows_of_the_one_before(tmp_path):
    (tmp_path / "nn_flow.py").write_text((EXAMPLE.parent / "nn_flow.py").read_text())
    with_module(tmp_path / "python_flow.yaml", "module: nn_flow, class: NearestNeighbourFlow, iterations: 15")
    args = ("run", str(tmp_path / "python_flow.yaml"), "--out", str(tmp_path / "run"), "--variant", "python_nn")
    def cache_line():  # the last run's (log.txt keeps every run's)
        return [line for line in (tmp_path / "run" / "log.txt").read_text().splitlines() if "hit rate" in line][-1]

    assert cli(*args).returncode == 0
    assert cli(*args).returncode == 0 and "(hit rate 100.0 %)" in cache_line()
    with open(tmp_path / "nn_flow.py", "a") as f:
        f.write("# edited\n")
    assert cli(*args).returncode == 0 and "(hit rate 0.0 %)" in cache_line()


def test_inside_python_the_running_interpreter_serves_the_plugin(tmp_path):
    run = flowcalib.run(EXAMPLE, overrides=SMALL, out=tmp_path / "run", variant="python_nn")
    assert run.variants == ["python_nn"] and run.metrics["python_nn"]["skipped"] == {}


BROKEN = '''
import numpy as np

class Raising:
    def __init__(self, params):
        pass
    def estimate(self, source, target, hint):
        raise ValueError("no flow for these clouds")

class Exiting:
    def __init__(self, params):
        pass
    def estimate(self, source, target, hint):
        import os
        os._exit(7)

class WrongShape:
    def __init__(self, params):
        pass
    def estimate(self, source, target, hint):
        return np.zeros((2, 3))
'''


@pytest.mark.parametrize("cls, message", [
    ("Raising", "python broken.Raising: ValueError: no flow for these clouds"),
    ("WrongShape", "python broken.WrongShape: estimate returned shape (2, 3), expected a flow of shape ("),
    ("Exiting", "python broken.Exiting: RuntimeError: os._exit(7) called: a plugin may not end flowcalib's process"),  # issue 31
])
def test_an_estimator_that_fails_skips_its_samples_with_the_last_line_of_its_traceback(tmp_path, cls, message):
    (tmp_path / "broken.py").write_text(BROKEN)
    experiment = tmp_path / "broken.yaml"
    with_module(experiment, f"module: broken, class: {cls}")
    r = cli("run", str(experiment), "--out", str(tmp_path / "run"), "--variant", "python_nn")
    log = (tmp_path / "run" / "log.txt").read_text()
    assert "flow failed: " + message in log, log[-2000:]


def test_a_missing_module_or_class_is_a_one_line_error(tmp_path):
    experiment = tmp_path / "missing.yaml"
    with_module(experiment, "module: nn_flow, class: NearestNeighbourFlow")  # nn_flow.py is not beside it
    r = cli("validate", str(experiment))
    assert r.returncode != 0 and r.stderr.count("\n") == 1
    assert "flow.params: python nn_flow.NearestNeighbourFlow: ModuleNotFoundError: No module named 'nn_flow'" in r.stderr
    (tmp_path / "nn_flow.py").write_text((EXAMPLE.parent / "nn_flow.py").read_text())
    with_module(experiment, "module: nn_flow, class: NoSuchFlow")
    r = cli("validate", str(experiment))
    assert r.returncode != 0 and r.stderr.count("\n") == 1
    assert "python nn_flow.NoSuchFlow: AttributeError" in r.stderr


LAZY = '''
class LazyFlow:
    def __init__(self, params):
        pass
    def estimate(self, source, target, hint):
        import numpy as np  # imported first here, on a worker thread
        return np.zeros((len(source), 3))
'''


def test_an_estimator_importing_numpy_on_its_first_call_runs_on_two_threads(tmp_path):
    # Issue 31: two workers loading numpy at once deadlocked the run.
    (tmp_path / "lazy.py").write_text(LAZY)
    experiment = tmp_path / "lazy.yaml"
    with_module(experiment, "module: lazy, class: LazyFlow")
    r = subprocess.run([os.environ["FLOWCALIB_BIN"], "-q", "run", str(experiment), "--variant", "python_nn", "--set", "run.threads=2",
                        "--set", "run.cache=false", "--out", str(tmp_path / "run")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr


def test_detect_imports_the_module_the_model_was_fitted_with_and_refuses_an_edited_one(tmp_path):
    # Issue 31: detect imported a module of the same name from the working folder first.
    (tmp_path / "exp").mkdir()
    (tmp_path / "exp" / "nn_flow.py").write_text((EXAMPLE.parent / "nn_flow.py").read_text())
    with_module(tmp_path / "exp" / "python_flow.yaml", "module: nn_flow, class: NearestNeighbourFlow, iterations: 5")
    assert cli("-q", "run", str(tmp_path / "exp" / "python_flow.yaml"), "--variant", "python_nn", "--out", str(tmp_path / "run")).returncode == 0
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "elsewhere" / "nn_flow.py").write_text("raise RuntimeError('the working folder was imported')\n")
    log = pathlib.Path(os.environ["FLOWCALIB_TEST_DATA"]) / "real" / "kitti-raw-straight"

    def detect(out):
        return subprocess.run([os.environ["FLOWCALIB_BIN"], "detect", "--model", str(tmp_path / "run" / "python_nn"), "--log", str(log),
                               "--out", str(tmp_path / out)], capture_output=True, text=True, cwd=tmp_path / "elsewhere")

    r = detect("verdict")
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "exp" / "nn_flow.py", "a") as f:
        f.write("# edited after the fit\n")
    r = detect("again")
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert "the flow module is not the one" in r.stderr and "was fitted with" in r.stderr
