"""flowcalib.detect, synth and plot: the command line's commands from Python (run by ctest)."""
import os
import pathlib
import tempfile

import numpy as np
import pytest

import flowcalib

DATA = pathlib.Path(os.environ["FLOWCALIB_TEST_DATA"])
SHIPPED = pathlib.Path(os.environ["FLOWCALIB_BIN"]).resolve().parent.parent / "share/flowcalib/models/synthetic-hdl32e/default"


def test_detect_finds_a_known_error_in_a_synthetic_drive_and_reads_back_its_verdict(tmp_path):
    log = flowcalib.synth(tmp_path / "log", scenes=1, seconds=10.5, seed=21, misalign=(0, 1.0, -2.0))
    assert (log / "v1.0-synthetic" / "calibrated_sensor.json").is_file()
    verdict = flowcalib.detect(nuscenes=log, nuscenes_version="v1.0-synthetic", model=SHIPPED, threads=2,
                               drive_model=SHIPPED / "drive_model.synthetic.yaml", out=tmp_path / "out", fail_on="misaligned")
    assert verdict.verdict == "misaligned" and verdict.exit_code == 3
    (drive,) = verdict.drives
    assert drive["misaligned_axes"] == ["pitch", "yaw"]
    assert drive["axes"]["yaw"]["estimate_deg"] == pytest.approx(-2.0, abs=0.2)
    assert drive["axes"]["pitch"]["estimate_deg"] == pytest.approx(1.0, abs=0.25)
    timeline = verdict.timeline  # the same numbers, keyframe by keyframe
    assert timeline["yaw_deg"].dtype == np.float64 and len(timeline["yaw_deg"]) == drive["keyframes"]
    assert timeline["yaw_deg"][len(timeline["yaw_deg"]) - 1] == pytest.approx(drive["axes"]["yaw"]["estimate_deg"], abs=1e-4)
    assert (tmp_path / "out" / "calibrated_sensor.corrected.json").is_file()


def test_detect_on_a_real_log_folder_in_a_temporary_folder_unless_told(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    verdict = flowcalib.detect(DATA / "real" / "kitti-raw-straight", fail_on="undecided")
    assert verdict.folder.parent == tmp_path and verdict.verdict in {"undecided", "misaligned", "aligned"}
    assert verdict.exit_code == {"aligned": 0, "undecided": 4, "misaligned": 3}[verdict.verdict]
    assert verdict.data["input"] and verdict.data["model"]
    assert "kitti-raw-straight" in repr(verdict)


def test_plot_draws_a_run_and_returns_its_figures(tmp_path):
    run = flowcalib.run(DATA / "two_variants.yaml", overrides={"dataset.seconds": 2.5, "evaluation.plots": []},
                        out=tmp_path / "run")
    figures = flowcalib.plot(run.folder, out=tmp_path / "plots", format=["svg"])
    assert figures and all(f.suffix == ".svg" and f.stat().st_size > 0 for f in figures)


def test_the_commands_errors_are_their_one_line_messages(tmp_path):
    with pytest.raises(flowcalib.Error, match="--scenes"):
        flowcalib.synth(tmp_path / "s", scenes=0)
    with pytest.raises(flowcalib.Error, match="nothing_here"):
        flowcalib.detect(tmp_path / "nothing_here", out=tmp_path / "d")
    with pytest.raises(flowcalib.Error, match="name a run folder"):
        flowcalib.plot()
    with pytest.raises(flowcalib.Error, match="--sensorr"):
        flowcalib.detect(DATA / "real" / "kitti-raw-straight", sensorr="hdl64e")
