"""The Python module against the CLI and against bad input (run by ctest)."""
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import flowcalib

DATA = pathlib.Path(os.environ["FLOWCALIB_TEST_DATA"])
KEYFRAME = next((DATA / "nuscenes-keyframe").glob("*.pcd.bin"))


def write_bin(path, points):
    """A KITTI .bin file: float32 x, y, z, intensity per point."""
    rows = np.zeros((len(points), 4), dtype=np.float32)
    rows[:, :3] = points
    rows.tofile(path)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """The real nuScenes keyframe and the same points moved by a known motion, as .bin files."""
    folder = tmp_path_factory.mktemp("pair")
    points = flowcalib.read_points(str(KEYFRAME))
    yaw = np.radians(1.0)
    rotation = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    moved = points @ rotation.T + np.array([0.8, 0.05, 0.0])
    write_bin(folder / "a.bin", points)
    write_bin(folder / "b.bin", moved)
    return folder


def test_read_points_gives_the_keyframe_as_n_by_3():
    points = flowcalib.read_points(str(KEYFRAME))
    assert points.dtype == np.float64 and points.ndim == 2 and points.shape[1] == 3
    assert len(points) > 10000 and np.isfinite(points).all()


def test_flow_equals_the_cli_byte_for_byte(pair):
    source = flowcalib.read_points(str(pair / "a.bin"))
    target = flowcalib.read_points(str(pair / "b.bin"))
    flow, info = flowcalib.flow(source, target, plugin="icp", threads=1)
    out = pair / "flow.bin"
    subprocess.run([os.environ["FLOWCALIB_BIN"], "flow", str(pair / "a.bin"), str(pair / "b.bin"), "--plugin", "icp",
                    "--set", "threads=1", "--out", str(out)], check=True, capture_output=True)
    assert flow.shape == source.shape
    assert flow.astype(np.float32).tobytes() == out.read_bytes()
    assert info["iterations"] > 0 and info["seconds"] > 0
    transform = info["transform"]
    assert transform.shape == (4, 4)
    assert abs(transform[0, 3] - 0.8) < 0.02 and abs(np.degrees(np.arctan2(transform[1, 0], transform[0, 0])) - 1.0) < 0.05


def test_float32_input_and_extra_columns_give_the_same_flow(pair):
    source = flowcalib.read_points(str(pair / "a.bin"))
    target = flowcalib.read_points(str(pair / "b.bin"))
    wide = np.hstack([source, np.ones((len(source), 2))]).astype(np.float32)
    a, _ = flowcalib.flow(source, target, plugin="icp", threads=1)
    b, _ = flowcalib.flow(wide, target.astype(np.float32), plugin="icp", threads=1)
    assert np.array_equal(a, b)  # the .bin files already hold float32 values


@pytest.mark.parametrize("array, message", [
    (np.zeros((10, 2)), "source: expected an array of shape (N, 3) or (N, 3+), got (10, 2)"),
    (np.zeros(30), "source: expected an array of shape (N, 3) or (N, 3+), got (30,)"),
    (np.zeros((0, 3)), "source: no points"),
    (np.full((10, 3), np.nan), "source: 10 points with non-finite coordinates"),
    (np.zeros((10, 6))[:, ::2], "source: not C-contiguous"),
    (np.zeros((10, 3), dtype=np.int32), "source: dtype int32; give float32 or float64"),
    # Issue 31: a pybind11 TypeError of many lines, and points as columns read as three points.
    (None, "source: expected a numpy array of shape (N, 3), got a NoneType"),
    ("points.bin", "source: expected a numpy array of shape (N, 3), got a str"),
    (np.zeros((3, 100)), "source: (3, 100) has more columns than a point"),
])
def test_bad_arrays_raise_one_line_errors(array, message):
    with pytest.raises(flowcalib.Error) as error:
        flowcalib.flow(array, np.zeros((10, 3)), plugin="icp")
    assert message in str(error.value) and "\n" not in str(error.value)


def test_bad_plugins_and_parameters_raise_the_cli_messages():
    points = np.random.default_rng(1).uniform(-10, 10, (500, 3))
    with pytest.raises(flowcalib.Error, match="unknown flow plugin 'raft'"):
        flowcalib.flow(points, points, plugin="raft")
    with pytest.raises(flowcalib.Error, match="did you mean 'flow.params.max_iterations'"):
        flowcalib.flow(points, points, plugin="icp", max_iteratons=3)
    with pytest.raises(flowcalib.Error, match="flow.params.max_iterations: must be >= 1"):
        flowcalib.flow(points, points, plugin="icp", max_iterations=0)
    with pytest.raises(flowcalib.Error, match="no such point file"):
        flowcalib.read_points("/nonexistent/cloud.bin")


def test_plugins_lists_every_kind_and_describe_gives_the_parameters():
    names = {(p["kind"], p["name"]) for p in flowcalib.plugins()}
    assert {("flow", "icp"), ("flow", "nsfp"), ("features", "geometric"), ("detector", "motion_geometry"),
            ("dataset", "nuscenes")} <= names
    icp = flowcalib.describe("icp")
    assert icp["kind"] == "flow" and icp["library"].endswith("flowcalib_icp.so")
    assert {"name": "max_iterations", "type": "int", "default": "30"}.items() <= \
        next(p for p in icp["params"] if p["name"] == "max_iterations").items()
    with pytest.raises(flowcalib.Error, match="no plugin 'raft'"):
        flowcalib.describe("raft")
    with pytest.raises(flowcalib.Error, match=r"several kinds are named 'python' \(detector, flow\): say which, kind="):
        flowcalib.describe("python")
    assert flowcalib.describe("python", kind="detector")["library"].endswith("flowcalib_python_detector.so")
    with pytest.raises(flowcalib.Error, match="no features plugin 'icp'"):
        flowcalib.describe("icp", kind="features")


def test_run_writes_a_run_folder_that_run_reads_back(tmp_path):
    experiment = DATA / "two_variants.yaml"
    result = flowcalib.run(experiment, overrides={"dataset.seconds": 2.5}, out=tmp_path / "run")
    assert result.variants == ["motion_only", "with_ground"]
    for variant in result.variants:
        metrics = result.metrics[variant]
        assert metrics["variant"] == variant and metrics["test_samples"] > 0
        predictions = result.predictions[variant]
        assert len(predictions["p_global"]) == metrics["test_samples"]
        assert ((predictions["p_global"] >= 0) & (predictions["p_global"] <= 1)).all()
        assert str(predictions["combination"][0]) in {"aligned", "roll", "pitch", "yaw", "roll+pitch", "roll+yaw",
                                                      "pitch+yaw", "roll+pitch+yaw"}
    again = flowcalib.Run(tmp_path / "run" / "with_ground")
    assert again.variants == ["with_ground"] and again.metrics["with_ground"] == result.metrics["with_ground"]


def test_predictions_are_a_dataframe_with_pandas_and_numpy_columns_without(tmp_path):
    pandas = pytest.importorskip("pandas")  # scripts/setup.sh --tests installs python3-pandas
    folder = flowcalib.run(DATA / "two_variants.yaml", overrides={"dataset.seconds": 2.5}, out=tmp_path / "run",
                           variant="motion_only").folder
    frame = flowcalib.Run(folder).predictions["motion_only"]
    assert isinstance(frame, pandas.DataFrame)
    assert frame["p_global"].dtype == np.float64 and frame["combination"].dtype == object
    without = subprocess.run([sys.executable, "-c", f"""
import sys; sys.modules["pandas"] = None  # import pandas now fails
import flowcalib
columns = flowcalib.Run({str(folder)!r}).predictions["motion_only"]
print(type(columns).__name__, columns["p_global"].dtype, columns["combination"].dtype.kind)
"""], capture_output=True, text=True, check=True)
    assert without.stdout == "dict float64 U\n"
    pandas.testing.assert_frame_equal(frame, pandas.read_csv(folder / "predictions.csv", keep_default_na=False,
                                                             na_values=["nan"]), check_dtype=False)


def test_run_errors_are_the_cli_messages(tmp_path):
    with pytest.raises(flowcalib.Error, match="unknown key 'preprocesing'"):
        flowcalib.run(DATA / "two_variants.yaml", overrides=["preprocesing.voxel=0.2"], out=tmp_path / "r")
    with pytest.raises(flowcalib.Error, match="not a run folder"):
        flowcalib.Run(tmp_path)
    # Issue 31: a string of overrides was taken character by character; raw errors without the file.
    with pytest.raises(flowcalib.Error, match="unknown key 'preprocesing'"):
        flowcalib.run(DATA / "two_variants.yaml", overrides="preprocesing.voxel=0.2", out=tmp_path / "r")
    (tmp_path / "a_file").write_text("")
    with pytest.raises(flowcalib.Error, match="a_file: a file, not a run folder"):
        flowcalib.run(DATA / "two_variants.yaml", out=tmp_path / "a_file")
    (tmp_path / "broken" / "v").mkdir(parents=True)
    (tmp_path / "broken" / "v" / "metrics.json").write_text("{not json")
    with pytest.raises(flowcalib.Error, match="metrics.json: not readable JSON"):
        flowcalib.Run(tmp_path / "broken")


LONG_CALLS = {
    "flow": """
rng = np.random.default_rng(0)
source = rng.uniform(-20, 20, (4000, 3))
call = lambda: flowcalib.flow(source, source + 0.5, plugin="nsfp", max_iterations=1000000, patience=1000000)""",
    "run": f"""
call = lambda: flowcalib.run({str(DATA / "two_variants.yaml")!r}, out=sys.argv[1], overrides={{
    "flow.plugin": "nsfp", "flow.params": {{"max_iterations": 1000000, "patience": 1000000}}, "run.cache": False}})""",
    # Issue 31: a Python plugin that never returns kept the run deaf to Ctrl-C.
    "run_of_a_python_plugin_that_never_returns": f"""
import pathlib
here = pathlib.Path(sys.argv[1]).parent
(here / "busy.py").write_text("class Busy:\\n    def __init__(self, params):\\n        pass\\n"
                              "    def estimate(self, source, target, hint):\\n        while True:\\n            pass\\n")
(here / "busy.yaml").write_text("_base_: {DATA / "two_variants.yaml"}\\nflow: {{plugin: python, params: {{module: busy, class: Busy}}}}\\n")
call = lambda: flowcalib.run(here / "busy.yaml", out=sys.argv[1], overrides={{"run.cache": False}})""",
}


@pytest.mark.parametrize("name", sorted(LONG_CALLS))
def test_ctrl_c_interrupts_a_long_call_with_keyboard_interrupt(name, tmp_path):
    script = tmp_path / "long_call.py"
    script.write_text("import signal, sys, time\nimport numpy as np\nimport flowcalib\n"
                      "signal.signal(signal.SIGINT, signal.default_int_handler)  # a shell's background job ignores it"
                      + LONG_CALLS[name] + """
print("started", flush=True)
try:
    call()
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(3)
""")
    child = subprocess.Popen([sys.executable, str(script), str(tmp_path / "run")], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline() == "started\n"
    time.sleep(1.5)
    child.send_signal(signal.SIGINT)
    asked = time.monotonic()
    out, _ = child.communicate(timeout=60)  # uninterrupted, either call runs for hours
    assert (child.returncode, out) == (3, "KeyboardInterrupt\n")
    assert time.monotonic() - asked < 20


SLEEPY = '''
import os, time
import numpy as np

class Sleepy:
    """The hint's motion as the flow; slow while SLEEPY is set (not part of the cache key)."""
    def __init__(self, params):
        pass
    def estimate(self, source, target, hint):
        if os.environ.get("SLEEPY"):
            time.sleep(0.4)
        motion = np.eye(4) if hint is None else hint
        return source @ motion[:3, :3].T + motion[:3, 3] - source
'''


def test_an_interrupted_run_keeps_its_samples_and_the_same_call_resumes_from_them(tmp_path):
    (tmp_path / "sleepy.py").write_text(SLEEPY)
    experiment = tmp_path / "sleepy.yaml"
    experiment.write_text((DATA / "two_variants.yaml").read_text().replace(
        "flow: {plugin: icp, params: {threads: 1}}", "flow: {plugin: python, params: {module: sleepy, class: Sleepy}}"))
    script = tmp_path / "long_run.py"
    script.write_text(f"""import signal, sys
import flowcalib
signal.signal(signal.SIGINT, signal.default_int_handler)
try:
    flowcalib.run({str(experiment)!r}, out={str(tmp_path / "run")!r})
except KeyboardInterrupt:
    sys.exit(3)
""")
    child = subprocess.Popen([sys.executable, str(script)], env={**os.environ, "SLEEPY": "1"})
    records = lambda: list((tmp_path / "run" / "cache").glob("*/*.rec"))  # noqa: E731
    deadline = time.monotonic() + 60
    while len(records()) < 2 and time.monotonic() < deadline and child.poll() is None:
        time.sleep(0.05)
    child.send_signal(signal.SIGINT)
    assert child.wait(timeout=60) == 3
    kept = len(records())
    assert 2 <= kept < 12  # two_variants has 12 samples
    assert "error: interrupted" in (tmp_path / "run" / "log.txt").read_text()
    flowcalib.run(experiment, out=tmp_path / "run")
    assert f"{kept} samples resumed" in (tmp_path / "run" / "log.txt").read_text()
