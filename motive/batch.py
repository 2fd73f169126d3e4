"""Corpus-scale work on captured clips: import or classify every BVH file under some folders, in parallel.

One *job* is one file and one task (``"import"``: read, retarget and fit it
into a movement and its initial pose; ``"classify"``: the same, then name its
classes). Jobs are plain data (a path, the file's SHA-256, the options) and
:func:`run_job` never raises: a clip that cannot be read is a failed result,
not a crash of the run. The client (:func:`run_batch`) hashes the files,
skips those already done (by content hash, in the JSONL output and/or the
database's ``clips`` table), hands the rest to a local process pool or to a
Dask cluster (``scheduler=``), and writes every result as it arrives: one
JSON line (flushed) on the client, and with a store one transaction per
clip (its entries and its ``clips`` row together) written by the worker that
did it, through the database URL, so the client never becomes the
bottleneck of serialising fitted movements. A worker that dies takes only
its jobs with it: they are resubmitted up to ``retries`` times, then
reported (and recorded by the client) as failed. Failed clips are retried
by the next run.

Workers need motive installed, the clip files at the same paths, the store's
URL reachable (with ``store=``), and for classification the classes:
``classes=`` (a database URL the workers reach, or library files they can
read), else the worker's own default library (``$MOTIVE_DB`` there, else the
shipped files). Results come back as small JSON-able dicts.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping

from ._text import count_of, plural

__all__ = ["TASKS", "Job", "BatchReport", "BatchError", "find_clips", "file_sha256", "run_job", "run_batch",
           "classify_capture", "read_jsonl_done"]

TASKS = ("import", "classify")
#: Default fit tolerance of import (degrees RMS per joint); classify reads the trajectory and fits nothing.
DEFAULT_TOLERANCE = 5.0
#: ``source`` recorded for entries imported by a batch (``Library.export`` writes them to this file).
IMPORT_SOURCE = "captures.toml"


class BatchError(RuntimeError):
    """A batch cannot start or go on (no such folder, unusable output, missing Dask, database failure)."""


@dataclass(frozen=True)
class Job:
    """One file and one task: what a worker is sent (plain, picklable data)."""

    task: str
    path: str
    sha256: str
    options: Mapping[str, Any] = field(default_factory=dict)


@dataclass
class BatchReport:
    """What a run did: files found, skipped as done before, succeeded, failed (``(file, error)``), wall time."""

    task: str
    files: int = 0
    skipped: int = 0
    ok: int = 0
    failed: list[tuple[str, str]] = field(default_factory=list)
    seconds: float = 0.0
    workers: str = ""

    @property
    def processed(self) -> int:
        return self.ok + len(self.failed)

    def to_dict(self) -> dict[str, Any]:
        return {"task": self.task, "files": self.files, "skipped": self.skipped, "ok": self.ok, "failed": len(self.failed),
                "failures": [{"file": f, "error": e} for f, e in self.failed], "seconds": self.seconds,
                "clips_per_second": self.processed / self.seconds if self.seconds > 0 else None, "workers": self.workers}

    def __str__(self) -> str:
        rate = f", {self.processed / self.seconds:.1f} clips/s" if self.seconds > 0 and self.processed else ""
        return (f"{self.task}: {count_of(self.files, 'file')}: {self.ok} done, {len(self.failed)} failed, {self.skipped} skipped "
                f"(done before) in {self.seconds:.1f} s on {self.workers}{rate}")


# -- files -------------------------------------------------------------------
#: What a folder is searched for when no pattern is given: BVH files, any case.
DEFAULT_PATTERN = "*.bvh"


def find_clips(inputs: Iterable[str | os.PathLike], pattern: str = DEFAULT_PATTERN) -> list[Path]:
    """Every file whose name matches ``pattern`` under the folders, and the files named, sorted and without repeats.

    ``pattern`` is a shell pattern on the file's name (:meth:`pathlib.PurePath.match`,
    case-insensitive: ``*.bvh`` finds ``.BVH``), searched in every folder
    below; ``*_skeleton3D.txt`` picks the MSR Action3D keypoint files out of
    a folder that also holds a README and labels. Named files are taken as
    they are.

    Raises
    ------
    BatchError
        An input that does not exist, or a pattern with a folder separator.
    """
    if not pattern or "/" in pattern or "\\" in pattern:
        raise BatchError(f"--pattern {pattern!r}: a pattern on file names (like *.bvh or *_skeleton3D.txt), "
                         "without a folder; every folder below is searched")
    folded = pattern.casefold()
    out: dict[Path, None] = {}
    for x in inputs:
        p = Path(x)
        if p.is_dir():
            found = sorted(f for f in p.rglob("*") if fnmatch.fnmatchcase(f.name.casefold(), folded) and f.is_file())
        elif p.is_file():
            found = [p]
        else:
            raise BatchError(f"{p}: no such file or folder")
        for f in found:
            out.setdefault(f.resolve(), None)
    return list(out)


def _refuse_no_clips(task: str, inputs: Iterable[str | os.PathLike], store: str | None,
                     pattern: str = DEFAULT_PATTERN) -> None:
    """A run that finds no clip is a mistake (a wrong folder, captures of another type), not 0 files done: a
    :class:`BatchError` naming the folders and what was searched for. The store's own problem (a corrupt file,
    a wrong password) is said first, as a run with clips says it; a store not there yet is not created."""
    if store is not None:
        from .store import Library, NotInitialisedError  # noqa: PLC0415

        try:
            Library(store).close()
        except NotInitialisedError:
            pass
    where = ", ".join(str(x) for x in inputs)
    other = ("give the folder that holds the .bvh captures, --pattern for keypoint files (--pattern '*.csv'), "
             "or name capture files") if pattern == DEFAULT_PATTERN else "give another --pattern or folder"
    raise BatchError(f"batch {task}: no clip found under {where} (searched every folder below for {pattern} files, "
                     f"any case); {other}")


def file_sha256(path: str | os.PathLike) -> str:
    """The SHA-256 of a file's bytes (hex), read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# -- the worker side ----------------------------------------------------------
def _recogniser(classes: Any) -> Any:
    """This process's :class:`~motive.recognition.Recogniser` over ``classes`` (built once per source:
    :func:`~motive.recognition.recogniser.recogniser_for`)."""
    from .recognition.recogniser import recogniser_for  # noqa: PLC0415

    return recogniser_for(classes)


def classify_capture(trajectory: Any, classes: Any = None, spans: bool = False) -> dict[str, Any]:
    """The one place batch work calls the recogniser: a captured clip's classes (and spans).

    ``trajectory``: the clip retargeted onto the body, not fitted
    (:func:`motive.mocap.load_trajectory`), as ``motive classify FILE.bvh``
    reads it. ``classes``: any source :func:`~motive.recognition.load_classes`
    accepts (default: the worker's default library). Returns ``{"classes":
    ranked names, "frames": T}`` and, with ``spans``, ``"spans"``: every
    occurrence as ``{class, start, end, probability}`` (seconds).
    """
    rec = _recogniser(classes)
    out: dict[str, Any] = {"classes": list(rec.classify(trajectory, explain=False).names),
                           "frames": int(len(trajectory.times))}
    if spans:
        out["spans"] = [s.to_dict() for s in rec.find(trajectory)]
    return out


def _entry_name(path: Path) -> str:
    return path.stem


def _import(job: Job, cap: Any) -> tuple[dict[str, Any], list[Any]]:
    """The JSON summary of an imported clip, and its entries (initial pose, fitted movement)."""
    from .notation import MovementEntry, PoseEntry  # noqa: PLC0415

    p = Path(job.path)
    name = job.options.get("prefix", "") + _entry_name(p)
    r = cap.report
    pose = PoseEntry(f"{name}.start", cap.initial, f"first frame of {p.name}")
    mov = MovementEntry(name, cap.movement, f"fitted from {p.name} (skeleton {cap.retargeted.skeleton}; worst RMS "
                        f"{r.worst_rms_deg:.2f} deg, tolerance {r.tolerance_deg:g})", pose=pose.name)
    return {"name": name, "pose": pose.name, "steps": cap.movement.step_count, "worst_rms_deg": r.worst_rms_deg}, [pose, mov]


_LIBRARIES: dict[str, Any] = {}


def _library(url: str) -> Any:
    """This worker process's connection to the library at ``url`` (opened once)."""
    if url not in _LIBRARIES:
        from .store import Library  # noqa: PLC0415

        _LIBRARIES[url] = Library(url)
    return _LIBRARIES[url]


def _record(job: Job, res: dict[str, Any], entries: list[Any]) -> dict[str, Any]:
    """Write ``res`` (and, when ok, ``entries``) to the job's store in one transaction; a refusal makes it a failure."""
    from sqlalchemy.exc import SQLAlchemyError  # noqa: PLC0415

    from .store import LibraryError  # noqa: PLC0415

    lib = _library(job.options["store"])
    try:
        try:
            lib.record_clip(job.task, job.sha256, job.path, ok=res["ok"], result=res["result"], error=res["error"],
                            seconds=res["seconds"], entries=entries if res["ok"] else (), source=IMPORT_SOURCE)
        except (LibraryError, ValueError) as exc:
            res = {**res, "ok": False, "result": None, "error": f"{job.path}: the library refused it: {str(exc).splitlines()[0]}"}
            lib.record_clip(job.task, job.sha256, job.path, ok=False, error=res["error"], seconds=res["seconds"])
    except SQLAlchemyError as exc:
        orig = getattr(exc, "orig", None)
        return {**res, "ok": False, "result": None, "stored": False,
                "error": f"{job.path}: could not store the result: database error: {str(orig or exc).splitlines()[0]}"}
    return {**res, "stored": True}


def run_job(job: Job) -> dict[str, Any]:
    """Do one job; never raises. The result is JSON-able: ``file, sha256, task, ok, error, result, seconds``.

    ``error`` (when not ``ok``) is one line starting with the file's path.
    With ``options["store"]`` (a library URL) the worker itself records the
    clip there, with the imported entries, in one transaction (``stored``).
    """
    t0 = time.perf_counter()
    entries: list[Any] = []
    try:
        from .mocap import load_capture, load_trajectory  # noqa: PLC0415

        o = job.options
        # strict unless options["lenient"], as every command reads a .bvh; options["partial"] as retarget_bvh
        reading = {"strict": not o.get("lenient"), "partial": bool(o.get("partial")), "rate": o.get("rate")}
        if job.task == "classify":  # from the trajectory, without fitting
            result: dict[str, Any] = classify_capture(load_trajectory(job.path, o.get("skeleton"), **reading),
                                                      o.get("classes"), bool(o.get("spans")))
        elif job.task == "import":
            tol = float(o.get("tolerance") or DEFAULT_TOLERANCE)
            result, entries = _import(job, load_capture(job.path, o.get("skeleton"), tolerance_deg=tol, **reading))
        else:
            raise ValueError(f"unknown task {job.task!r}; expected one of {', '.join(TASKS)}")
        ok, error = True, None
    except Exception as exc:  # noqa: BLE001 - a broken clip is a result, not a crash of the run
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        # the error names the file once, first (a BVH error already starts with ``path:line:``)
        result, ok, error = None, False, msg if msg.startswith(job.path) else f"{job.path}: {type(exc).__name__}: {msg}"
    res = {"file": job.path, "sha256": job.sha256, "task": job.task, "ok": ok, "error": error, "result": result,
           "seconds": time.perf_counter() - t0}
    if job.options.get("store"):
        res = _record(job, res, entries)
    return res


def _preload(task: str, classes: Any) -> None:
    """Import (and for classify build the classifier) before forking, so forked workers start ready."""
    from . import mocap  # noqa: F401, PLC0415

    if task == "classify":
        _recogniser(classes)


# -- outputs -------------------------------------------------------------------
def read_jsonl_done(path: str | os.PathLike, task: str) -> set[str]:
    """Content hashes a JSONL output records as done (``ok``) for ``task``; a later line wins, broken lines are skipped."""
    state: dict[str, bool] = {}
    p = Path(path)
    if not p.exists():
        return set()
    with p.open(encoding="utf-8", errors="replace") as fh:
        for line in fh:
            try:
                rec = json.loads(line)
            except ValueError:
                continue
            if isinstance(rec, dict) and rec.get("task") == task and isinstance(rec.get("sha256"), str):
                state[rec["sha256"]] = bool(rec.get("ok"))
    return {h for h, ok in state.items() if ok}


class _JsonlOut:
    """Append results to a JSONL file, one flushed line each; a half-written last line (a crash) is cut first."""

    def __init__(self, path: Path):
        self.path = path
        if path.exists() and path.is_dir():
            raise BatchError(f"{path}: is a folder; --jsonl names a file")
        if not path.parent.is_dir():
            raise BatchError(f"{path.parent}: no such folder")
        if path.exists():
            with path.open("rb+") as fh:
                data = fh.read()
                if data and not data.endswith(b"\n"):
                    fh.truncate(data.rfind(b"\n") + 1)
        self.fh = path.open("a", encoding="utf-8")

    def write(self, rec: Mapping[str, Any]) -> None:
        self.fh.write(json.dumps(rec, separators=(",", ":"), ensure_ascii=False) + "\n")
        self.fh.flush()

    def close(self) -> None:
        self.fh.flush()
        os.fsync(self.fh.fileno())
        self.fh.close()


# -- executors -----------------------------------------------------------------
_DIED = "worker died while processing it"


def _local(jobs: list[Job], workers: int, retries: int) -> Iterator[dict[str, Any]]:
    """Results of ``jobs`` from a local process pool, as they complete; jobs of a dead worker are resubmitted."""
    import multiprocessing as mp  # noqa: PLC0415
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait  # noqa: PLC0415
    from concurrent.futures.process import BrokenProcessPool  # noqa: PLC0415

    ctx = mp.get_context("fork") if sys.platform.startswith("linux") else mp.get_context("spawn")
    tries = {j.sha256: 0 for j in jobs}
    pending_jobs = list(jobs)
    while pending_jobs:
        broken: list[Job] = []
        pool = ProcessPoolExecutor(max_workers=max(1, min(workers, len(pending_jobs))), mp_context=ctx)
        try:
            futures = {pool.submit(run_job, j): j for j in pending_jobs}
            pending_jobs = []
            todo = set(futures)
            while todo:
                done, todo = wait(todo, return_when=FIRST_COMPLETED)
                for f in done:
                    j = futures[f]
                    try:
                        yield f.result()
                    except BrokenProcessPool:
                        broken.append(j)
        except BaseException:  # Ctrl-C, or the caller stopped reading: drop the queued jobs instead of running them all
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
        for j in broken:
            tries[j.sha256] += 1
            if tries[j.sha256] > retries:
                yield {"file": j.path, "sha256": j.sha256, "task": j.task, "ok": False, "error": f"{j.path}: {_DIED}", "result": None, "seconds": 0.0}
            else:
                pending_jobs.append(j)


def _dask(jobs: list[Job], scheduler: str, retries: int) -> Iterator[dict[str, Any]]:
    """Results of ``jobs`` from the Dask cluster at ``scheduler``, as they complete; lost jobs are resubmitted."""
    try:
        from distributed import Client, as_completed  # noqa: PLC0415
    except ImportError as exc:
        raise BatchError(f"--scheduler needs Dask distributed ({exc}); install it with: pip install 'motive[dask]'") from exc
    try:
        client = Client(scheduler, timeout=10, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise BatchError(f"cannot reach the Dask scheduler at {scheduler}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from exc
    try:
        if jobs:
            try:  # every worker imports motive and builds the classifier once, and says so now if it cannot
                client.run(_preload, jobs[0].task, jobs[0].options.get("classes"))
            except Exception as exc:  # noqa: BLE001 - whatever a worker raised, named
                raise BatchError(f"a Dask worker at {scheduler} cannot run motive's jobs: {type(exc).__name__}: "
                                 f"{str(exc).splitlines()[0] if str(exc) else ''} (each worker needs motive installed and "
                                 "the --classes source reachable)") from exc
        futures = client.map(run_job, jobs, pure=False)
        owner = {f.key: j for f, j in zip(futures, jobs)}
        tries = {j.sha256: 0 for j in jobs}
        ac = as_completed(futures, loop=client.loop)
        for f in ac:
            j = owner[f.key]
            try:
                yield f.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker (KilledWorker) or a job that could not run there
                tries[j.sha256] += 1
                if tries[j.sha256] > retries:
                    msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                    yield {"file": j.path, "sha256": j.sha256, "task": j.task, "ok": False, "error": f"{j.path}: {type(exc).__name__} on the cluster: {msg}",
                           "result": None, "seconds": 0.0}
                else:
                    g = client.submit(run_job, j, pure=False)
                    owner[g.key] = j
                    ac.add(g)
    finally:
        client.close()


# -- the client ----------------------------------------------------------------
def run_batch(task: str, inputs: Iterable[str | os.PathLike], *, jsonl: str | os.PathLike | None = None,
              store: str | None = None, workers: int | None = None, scheduler: str | None = None,
              options: Mapping[str, Any] | None = None, retries: int = 1, progress: bool | None = None,
              on_result: Callable[[dict[str, Any]], None] | None = None,
              pattern: str = DEFAULT_PATTERN, create_store: bool = True) -> BatchReport:
    """Run ``task`` on every capture file under ``inputs``; write results as they come; skip what is done.

    Parameters
    ----------
    task : {"import", "classify"}
    inputs : folders (searched recursively for ``pattern``) or files (BVH or 3D keypoints)
    jsonl : path, optional
        Append one JSON object per clip (``file, sha256, task, ok, error, result, seconds``).
    store : str, optional
        A library URL: imported entries (and every clip's record) go there, one transaction per clip.
    workers : int, optional
        Local processes (default: the cores). Ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:8786``): run the jobs there.
    options : mapping, optional
        ``tolerance`` (degrees RMS), ``skeleton``, ``classes`` (classify), ``prefix`` (import names).
    retries : int
        Resubmissions of a job whose worker died.
    progress : bool, optional
        A tqdm bar on stderr (default: when stderr is a terminal).
    on_result : callable, optional
        Called with every result, in the order they arrive.
    pattern : str
        What folders are searched for (:func:`find_clips`); default ``*.bvh``.
    create_store : bool
        Create the ``store`` library when it does not exist (the default); ``False`` (the command line's
        ``--store``: only ``motive db init`` and ``db load`` create a library) raises
        :class:`~motive.store.NotInitialisedError` instead.

    Returns
    -------
    BatchReport

    Raises
    ------
    BatchError
        Bad inputs or outputs, Dask missing or unreachable, the store failing.
    """
    if task not in TASKS:
        raise BatchError(f"unknown task {task!r}; expected one of {', '.join(TASKS)}")
    if jsonl is None and store is None:
        raise BatchError("nothing would keep the results: give a JSONL file, a store, or both")
    options = dict(options or {})
    files = find_clips(inputs, pattern)
    if not files:
        _refuse_no_clips(task, inputs, store, pattern)
    report = BatchReport(task, files=len(files))
    out = _JsonlOut(Path(jsonl)) if jsonl is not None else None
    lib = None
    try:
        done: set[str] | None = None
        if out is not None:
            done = read_jsonl_done(out.path, task)
        if store is not None:
            from .store import Library  # noqa: PLC0415

            lib = Library(store, create=create_store)  # created here (unless not create_store), once; the workers write to it through the URL
            options["store"] = lib.url
            in_db = lib.clips_done(task)
            done = in_db if done is None else done & in_db
        from ._progress import progress_bar  # noqa: PLC0415

        jobs: list[Job] = []
        seen: set[str] = set()
        for f in progress_bar(files, desc="hashing", unit="file", progress=progress):
            h = file_sha256(f)
            if h in done or h in seen:  # type: ignore[operator]
                report.skipped += 1
                continue
            seen.add(h)
            jobs.append(Job(task, str(f), h, options))
        t0 = time.perf_counter()
        if scheduler:
            report.workers = f"Dask cluster {scheduler}"
            results = _dask(jobs, scheduler, retries)
        else:
            n = workers or os.cpu_count() or 1
            if n < 1:
                raise BatchError(f"--workers must be >= 1, got {n}")
            report.workers = f"{n} local {plural('worker', n)}"
            if jobs:
                _preload(task, options.get("classes"))
            results = _local(jobs, n, retries)
        bar = progress_bar(total=len(jobs), desc=task, unit="clip", progress=progress, leave=True)
        try:
            for res in results:
                if lib is not None and not res.get("stored"):
                    _store_failure(lib, res)
                if out is not None:
                    out.write(res)
                if res["ok"]:
                    report.ok += 1
                else:
                    report.failed.append((res["file"], res["error"]))
                if on_result is not None:
                    on_result(res)
                bar.update(1)
        finally:
            bar.close()
        report.seconds = time.perf_counter() - t0
        return report
    finally:
        if out is not None:
            out.close()
        if lib is not None:
            lib.close()


def _store_failure(lib: Any, res: Mapping[str, Any]) -> None:
    """Record a failure no worker could record (it died, or its database write failed) from the client."""
    from sqlalchemy.exc import SQLAlchemyError  # noqa: PLC0415

    try:
        lib.record_clip(res["task"], res["sha256"], res["file"], ok=False, error=res["error"], seconds=res["seconds"])
    except SQLAlchemyError as exc:
        orig = getattr(exc, "orig", None)
        raise BatchError(f"{res['file']}: could not record its failure, stopped (results so far are kept): "
                         f"{str(orig or exc).splitlines()[0]}") from exc
