"""Columnar run logs (.npz): the same log as the JSON one, a fraction of its size, checked on load."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from redundo.errors import RunLogError
from redundo.gait.schedule import GaitParameters
from redundo.io import runlog
from redundo.scenarios import crawl, step_prep

SHORT = GaitParameters(samples_settle=3, samples_transfer=20, samples_swing=15)


@pytest.fixture(scope="module")
def crawl_log(solo12):
    return crawl(solo12, gait=SHORT, cycles=1)


@pytest.mark.slow  # a whole scenario run
def test_npz_reads_back_the_json_log_whole(crawl_log, tmp_path):
    json_path, npz_path = tmp_path / "run.json", tmp_path / "run.npz"
    runlog.write(json_path, crawl_log)
    runlog.write(npz_path, crawl_log)
    from_json, from_npz = runlog.read(json_path), runlog.read(npz_path)
    assert from_npz.header == from_json.header
    assert from_npz.steps == from_json.steps  # every key, the support regions and terms included
    assert "contacts" in from_npz.steps[0] and "support_margin" in from_npz.steps[0]
    size = json_path.stat().st_size / npz_path.stat().st_size
    # the bound: at most a fifth (the floats byte-shuffled; 4.8 x without)
    assert size >= 5, f"the .npz is only {size:.1f} x smaller than the JSON"


@pytest.mark.slow  # a whole scenario run
def test_columns_as_arrays_and_a_table(crawl_log, tmp_path):
    path = runlog.write(tmp_path / "run.npz", crawl_log)
    log = runlog.read(path)
    margin = log["com_margin"]
    assert isinstance(margin, np.ndarray) and margin.shape == (len(crawl_log),)
    assert np.array_equal(margin, np.array(crawl_log.column("com_margin")))
    assert log["q"].shape == (len(crawl_log), 19)
    assert np.array_equal(log["penalty.total"], np.array(crawl_log.penalty("total")))
    table = log.to_frame()
    assert len(table) == len(crawl_log) and {"com_margin", "q.0", "penalty.com", "support.kind"} <= set(table)


def test_every_keeps_the_last_step_in_both_formats(biped, tmp_path):
    log = step_prep(biped, steps=50)
    for suffix in ("json", "npz"):
        kept = runlog.read(runlog.write(tmp_path / f"run.{suffix}", log, every=6))
        assert len(log) == 50 and [s["k"] for s in kept.steps] == [*range(0, 50, 6), 49]
        assert kept.header["every"] == 6


def test_a_corrupt_or_foreign_npz_is_refused(crawl_log, tmp_path):
    good = runlog.write(tmp_path / "good.npz", crawl_log)
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(RunLogError, match="not a readable columnar run log"):
        runlog.read(tmp_path / "text.npz")
    with np.load(good) as archive:
        arrays = {name: archive[name] for name in archive.files}

    def written(name, **changes):
        path = tmp_path / name
        np.savez(path, **{**arrays, **changes})
        return path

    with pytest.raises(RunLogError, match="format 9"):
        runlog.read(written("format.npz", format=np.array(9)))
    plain = runlog.read(good)["com_margin"]  # a plain float column is read too
    assert np.array_equal(runlog.read(written("plain.npz", com_margin=plain))["com_margin"], plain)
    nan = plain.copy()
    nan[3] = np.nan
    with pytest.raises(RunLogError, match="com_margin"):
        runlog.read(written("nan.npz", com_margin=nan))
    with pytest.raises(RunLogError, match="com_margin"):
        runlog.read(written("short.npz", com_margin=plain[:-2]))
    with pytest.raises(RunLogError, match="byte planes"):
        runlog.read(written("planes.npz", **{"q.planes": arrays["q.planes"][:, :, :-1]}))
    with pytest.raises(RunLogError, match="byte planes"):
        runlog.read(written("shape.npz", **{"q.shape": np.array([3, 4, 5])}))
    keys = json.loads(str(arrays["keys"]))
    with pytest.raises(RunLogError, match="lack"):
        runlog.read(written("keys.npz", keys=np.array(json.dumps([k for k in keys if k != "status"]))))
    with pytest.raises(RunLogError, match="indices outside"):
        runlog.read(written("index.npz", **{"status.index": arrays["status.index"] + 1000}))
    pickled = tmp_path / "pickled.npz"
    with zipfile.ZipFile(pickled, "w") as archive:  # an object array needs a pickle: never loaded
        import io

        buffer = io.BytesIO()
        np.save(buffer, np.array([object()], dtype=object), allow_pickle=True)
        archive.writestr("kind.npy", buffer.getvalue())
    with pytest.raises(RunLogError):
        runlog.read(pickled)


@pytest.mark.slow
def test_simulate_out_npz_and_view_it(tmp_path):
    out, page = tmp_path / "run.npz", tmp_path / "run.html"
    done = subprocess.run([sys.executable, "-m", "redundo", "simulate", "crawl", "--robot", "solo12",
                           "--cycles", "1", "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    shown = subprocess.run([sys.executable, "-m", "redundo", "view", str(out), "--html", str(page)],
                           capture_output=True, text=True, timeout=600)
    assert shown.returncode == 0, shown.stderr
    assert page.stat().st_size > 100_000 and runlog.read(out).header["robot"] == "solo"
