"""``motive batch``: parallel, resumable import and classification of captured clips.

The clips are written by the tests themselves (library movements sampled on
the default body and saved as BVH), plus a broken file and a copy of one
clip; nothing here needs the shared data.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import pytest

from motive import batch
from motive.batch import BatchError, run_batch
from motive.cli import main
from motive.store import Library

from _store_backends import BACKENDS, make_url_for

LIBRARY = Path(__file__).resolve().parents[1] / "library"
MOVEMENTS = ["point_right_ahead", "hand_on_heart_pledge", "nod_yes", "bow_polite", "arm_circle"]
OPTS = {"classes": str(LIBRARY)}


@pytest.fixture(scope="module")
def clips(tmp_path_factory) -> Path:
    from motive.body import default_body
    from motive.mocap import movement_to_bvh, write_bvh
    from motive.notation import read_paths

    root = tmp_path_factory.mktemp("clips")
    (root / "more").mkdir()
    doc = read_paths([LIBRARY])
    for i, n in enumerate(MOVEMENTS):
        e = doc.get("movement", n)
        write_bvh(movement_to_bvh(e.movement, default_body(), None, rate=30), root / ("more" if i % 2 else ".") / f"{n}.bvh")
    shutil.copy(root / "nod_yes.bvh", root / "zz_nod_yes_copy.BVH")  # same content: done once (the first path)
    (root / "broken.bvh").write_text("HIERARCHY\nROOT hips\n{\n")
    (root / "notes.txt").write_text("not a clip\n")
    return root


def copy_clips(clips: Path, dest: Path) -> Path:
    shutil.copytree(clips, dest)
    return dest


def lines(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines()]


def test_classify_parallel_writes_as_it_goes(clips, tmp_path, capsys):
    out = tmp_path / "out.jsonl"
    seen = []

    def on_result(res):  # every result is on disk before the next one is taken
        seen.append(res)
        assert len(out.read_text().splitlines()) == len(seen)

    rep = run_batch("classify", [clips], jsonl=out, workers=2, options=OPTS, progress=True, on_result=on_result)
    assert (rep.files, rep.ok, len(rep.failed), rep.skipped) == (7, 5, 1, 1)
    assert rep.workers == "2 local workers"
    err = capsys.readouterr().err
    assert "classify: 100%" in err and "6/6" in err  # the progress bar
    (bad, msg), = rep.failed
    assert bad.endswith("broken.bvh") and msg.startswith(bad) and ":4:" in msg and "\n" not in msg
    recs = {Path(r["file"]).stem: r for r in lines(out)}
    assert set(recs) == set(MOVEMENTS) | {"broken"}
    # the same classes as classifying each clip in this process
    from motive.mocap import load_trajectory

    for n in ["nod_yes", "bow_polite"]:
        f = recs[n]["file"]
        want = batch.classify_capture(load_trajectory(f), OPTS["classes"])
        assert recs[n]["result"] == want and want["classes"]
        assert recs[n]["sha256"] == batch.file_sha256(f)
    assert recs["nod_yes"]["result"]["classes"][0].startswith("nod")


def test_rerun_skips_done_and_retries_failed(clips, tmp_path):
    src = copy_clips(clips, tmp_path / "clips")
    out = tmp_path / "out.jsonl"
    run_batch("classify", [src], jsonl=out, workers=2, options=OPTS)
    with out.open("a") as fh:
        fh.write('{"file": "half-written')  # a crash in the middle of a line
    rep = run_batch("classify", [src], jsonl=out, workers=2, options=OPTS)
    assert (rep.ok, len(rep.failed), rep.skipped) == (0, 1, 6)  # only the failed clip was tried again
    # repair the broken clip: the next run does it, and only it
    shutil.copy(src / "nod_yes.bvh", src / "broken.bvh")
    (src / "broken.bvh").write_text((src / "broken.bvh").read_text().replace("MOTION", "MOTION", 1) + "\n")
    rep = run_batch("classify", [src], jsonl=out, workers=1, options=OPTS)
    assert (rep.ok, len(rep.failed), rep.skipped) == (1, 0, 6)
    recs = lines(out)  # every line parses: the half-written one was cut
    assert len(recs) == 6 + 1 + 1
    assert batch.read_jsonl_done(out, "classify") == {r["sha256"] for r in recs if r["ok"]}
    assert len(batch.read_jsonl_done(out, "classify")) == 6


@pytest.fixture(params=BACKENDS)
def db(request, tmp_path) -> str:
    return make_url_for(request.param, tmp_path, request)


def test_import_store_resumable(clips, db, tmp_path, capsys):
    args = ["batch", "import", str(clips), "--store", "--db", db, "--workers", "2"]
    assert main(["db", "init", "--db", db]) == 0  # --store adds to a library; only db init and db load create one
    capsys.readouterr()
    assert main(args + ["--json"]) == 1  # one clip failed
    out = capsys.readouterr()
    rep = json.loads(out.out)
    assert (rep["ok"], rep["failed"], rep["skipped"]) == (5, 1, 1)
    fail_lines = [x for x in out.err.splitlines() if x.startswith("motive: ")]
    assert len(fail_lines) == 1 and "broken.bvh:4:" in fail_lines[0]
    with Library(db) as lib:
        for n in MOVEMENTS:
            e = lib.movement(n)
            assert e.pose == f"{n}.start" and lib.pose(e.pose)
        recs = lib.clips("import")
        assert len(recs) == 6 and sum(r["ok"] for r in recs) == 5
        assert {r["sha256"] for r in recs if r["ok"]} == lib.clips_done("import")
        exported = lib.export(tmp_path / "exp")
        assert "captures.toml" in {p.name for p in exported}
    assert main(args) == 1
    out = capsys.readouterr()
    assert "0 done, 1 failed, 6 skipped" in out.out


def test_classify_into_store_and_jsonl(clips, db, tmp_path, capsys):
    out = tmp_path / "o.jsonl"
    rep = run_batch("classify", [clips / "more"], jsonl=out, store=db, workers=1, options=OPTS)
    assert rep.ok == 2 and rep.skipped == 0
    with Library(db) as lib:
        stored = {Path(r["path"]).stem: r["result"]["classes"] for r in lib.clips("classify")}
    assert stored == {Path(r["file"]).stem: r["result"]["classes"] for r in lines(out)}
    out.unlink()  # done in the store but not in the (new) JSONL: redone, so both hold it
    assert run_batch("classify", [clips / "more"], jsonl=out, store=db, workers=1, options=OPTS).ok == 2


def _dies_once(job):
    """Kill the worker the first time it meets nod_yes (a segfault, the OOM killer)."""
    marker = Path(os.environ["MOTIVE_TEST_MARKER"])
    if "nod_yes" in job.path and not marker.exists():
        marker.write_text("died")
        os._exit(9)
    return _real_run_job(job)


_real_run_job = batch.run_job


def test_dead_worker_jobs_resubmitted(clips, tmp_path, monkeypatch):
    if not sys.platform.startswith("linux"):
        pytest.skip("the pool forks on Linux only; elsewhere the patched job does not reach the workers")
    monkeypatch.setenv("MOTIVE_TEST_MARKER", str(tmp_path / "marker"))
    monkeypatch.setattr(batch, "run_job", _dies_once)
    out = tmp_path / "o.jsonl"
    rep = run_batch("classify", [clips], jsonl=out, workers=2, options=OPTS, retries=1)
    assert (tmp_path / "marker").exists()
    assert rep.ok == 5 and [Path(f).name for f, _ in rep.failed] == ["broken.bvh"]
    (tmp_path / "marker").unlink()
    rep = run_batch("classify", [clips], jsonl=tmp_path / "o2.jsonl", workers=2, options=OPTS, retries=0)
    died = [e for _, e in rep.failed if "worker died" in e]
    assert died and all(e.split(":")[0].endswith(".bvh") for e in died)


def test_dask_local_cluster_equals_local(clips, tmp_path):
    distributed = pytest.importorskip("distributed")
    local = tmp_path / "local.jsonl"
    run_batch("classify", [clips], jsonl=local, workers=2, options=OPTS)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask_out = tmp_path / "dask.jsonl"
        rep = run_batch("classify", [clips], jsonl=dask_out, scheduler=cluster.scheduler_address, options=OPTS)
    assert rep.workers.startswith("Dask cluster tcp://") and rep.ok == 5 and len(rep.failed) == 1

    def key(rs):
        return {r["sha256"]: (r["file"], r["ok"], r["error"], r["result"]) for r in rs}

    assert key(lines(dask_out)) == key(lines(local))


def test_errors(clips, tmp_path, monkeypatch, capsys):
    with pytest.raises(BatchError, match="no such file or folder"):
        run_batch("classify", [tmp_path / "nowhere"], jsonl=tmp_path / "o.jsonl")
    with pytest.raises(BatchError, match="nothing would keep"):
        run_batch("classify", [clips])
    with pytest.raises(BatchError, match="no such folder"):
        run_batch("classify", [clips], jsonl=tmp_path / "no" / "o.jsonl")
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(BatchError, match=r"pip install 'motive\[dask\]'"):
        run_batch("classify", [clips / "more"], jsonl=tmp_path / "o.jsonl", scheduler="tcp://127.0.0.1:1", options=OPTS)
    assert main(["batch", "classify", str(clips)]) == 1
    assert "give --store, --jsonl OUT, or both" in capsys.readouterr().err
    with pytest.raises(SystemExit) as ei:  # a usage error, as every integer option out of its bounds
        main(["batch", "classify", str(clips), "--jsonl", str(tmp_path / "x.jsonl"), "--workers", "0"])
    assert ei.value.code == 2
    assert "argument --workers: must be a whole number >= 1, got '0' (at most 256)" in capsys.readouterr().err


def test_batch_classify_is_motive_classify_of_the_trajectory(clips, tmp_path):
    """One clip's batch result is what ``motive.classify`` and ``motive.find`` say of its unfitted trajectory."""
    from motive import classify, find
    from motive.mocap import load_trajectory

    traj = load_trajectory(clips / "nod_yes.bvh")
    got = batch.classify_capture(traj, spans=True)
    assert got["classes"] == classify(traj, explain=False).names and got["classes"][0].startswith("nod")
    assert got["frames"] == len(traj.times)
    assert got["spans"] == [s.to_dict() for s in find(traj)] and got["spans"]
    assert {"class", "start", "end", "probability"} <= set(got["spans"][0])
    out = tmp_path / "spans.jsonl"
    rep = run_batch("classify", [clips / "nod_yes.bvh"], jsonl=out, workers=1, options={"spans": True})
    assert rep.ok == 1
    assert lines(out)[0]["result"] == got


def test_batch_reads_strictly_unless_lenient(clips, tmp_path, capsys):
    """A frame count the data does not back is refused, as ``motive classify FILE.bvh`` refuses it, unless --lenient."""
    text = (clips / "nod_yes.bvh").read_text()
    short = tmp_path / "short" / "nod_short.bvh"
    short.parent.mkdir()
    short.write_text(text.rstrip("\n").rsplit("\n", 1)[0] + "\n")  # the last frame row is gone
    out = tmp_path / "a.jsonl"
    assert main(["batch", "classify", str(short.parent), "--jsonl", str(out), "--workers", "1",
                 "--classes", str(LIBRARY)]) == 1
    err = capsys.readouterr().err
    assert "nod_short.bvh" in err and "--lenient" in err and "strict=False" not in err
    out2 = tmp_path / "b.jsonl"
    assert main(["batch", "classify", str(short.parent), "--jsonl", str(out2), "--workers", "1",
                 "--classes", str(LIBRARY), "--lenient"]) == 0
    assert lines(out2)[0]["ok"] and lines(out2)[0]["result"]["classes"][0].startswith("nod")


def _slow_job(job):
    import time as _time
    _time.sleep(0.5)
    return {"file": job.path, "sha256": job.sha256, "task": job.task, "ok": True, "error": None, "result": None, "seconds": 0.5}


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the workers see the patched job through fork (Linux)")
def test_stopping_early_drops_the_queued_jobs(monkeypatch):
    """Ctrl-C or a reader that stops: the pool does not run the 40 queued jobs first (10 s on 2 workers)."""
    import time

    import motive.batch as batch

    monkeypatch.setattr(batch, "run_job", _slow_job)  # the forked workers see it too
    jobs = [batch.Job("classify", f"clip{i}.bvh", f"{i:064d}") for i in range(40)]
    t0 = time.perf_counter()
    results = batch._local(jobs, 2, 0)
    first = next(results)
    results.close()  # what an interrupted loop does (GeneratorExit at the yield)
    assert first["ok"] and time.perf_counter() - t0 < 5.0  # all 40 would take 10 s on 2 workers


def test_finding_batch_classify_reads_classes_from_db_by_the_rule(clips, tmp_path, capsys, monkeypatch):
    """Review of issue 22's rule: batch classify parsed --db but took the classes from each worker's default."""
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    out = tmp_path / "r.jsonl"
    one = str(clips / "nod_yes.bvh")
    assert main(["batch", "classify", one, "--jsonl", str(out), "--db", str(tmp_path / "missing.db"), "--workers", "1"]) == 1
    assert "no motive library at" in capsys.readouterr().err and not out.exists()  # a named library must exist
    # a library without classes: the shipped ones, as motive classify --db takes them
    empty = str(tmp_path / "empty.db")
    assert main(["--db", empty, "db", "init"]) == 0
    assert main(["batch", "classify", one, "--jsonl", str(out), "--db", empty, "--workers", "1"]) == 0
    capsys.readouterr()
    assert main(["classify", one, "--db", empty, "--json"]) == 0
    want = [m["class"] for m in json.loads(capsys.readouterr().out)["matches"]]
    assert lines(out)[0]["result"]["classes"] == want
