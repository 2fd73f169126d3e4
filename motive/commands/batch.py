"""``motive batch``: import or classify every capture file (BVH, or 3D keypoints with --pattern) under folders, in parallel, resumable.

``motive batch import DIR... --store [--db URL] [--jsonl OUT]`` and
``motive batch classify DIR... --jsonl OUT [--store]``: a progress bar, a
local process pool (``--workers N``, default the cores) or a Dask cluster
(``--scheduler ADDRESS``), results written as they come, files already done
(by content hash) skipped, failed ones retried, each failure on one line
naming its file. The exit status is 1 when any file failed.
"""

from __future__ import annotations

import argparse
import sys

from ..batch import DEFAULT_PATTERN
from ..cli import CommandError, emit, needs_subcommand
from ._capture import add_capture_arguments
from ._dbopts import db_options
from ._limits import bounded_int

#: Most local worker processes ``--workers`` starts: 256, more than the cores
#: of any one machine (a cluster is ``--scheduler``'s); each is a Python
#: process of about 150 MB, so more only exhausts memory.
MAX_WORKERS = 256

#: Most resubmissions of a clip whose worker died (``--retries``): 100. A clip
#: that kills its worker that often will kill it again.
MAX_RETRIES = 100


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("batch", parents=[common], help="import or classify every BVH file under folders, in parallel",
                       description=__doc__.split("\n\n")[1] if __doc__ else None)
    bsub = p.add_subparsers(dest="batch_command", metavar="TASK")
    run = argparse.ArgumentParser(add_help=False)
    run.add_argument("inputs", nargs="+", metavar="DIR",
                     help="folder searched recursively for --pattern files (or a .bvh or 3D keypoint file: .csv, "
                          ".txt, .npy, .npz)")
    run.add_argument("--pattern", metavar="GLOB", default=DEFAULT_PATTERN,
                     help="file names to take in the folders, any case (default *.bvh; '*_skeleton3D.txt' for MSR "
                          "Action3D keypoints, with --skeleton kinect-v1)")
    run.add_argument("--jsonl", metavar="OUT", default=None, help="append one JSON object per clip to OUT (resumes from it)")
    run.add_argument("--store", action="store_true", help="write results to the library database (--db; resumes from "
                     "it), which must exist (motive db load --shipped or motive db init creates it)")
    run.add_argument("--workers", type=bounded_int(1, MAX_WORKERS), default=None, metavar="N", help="local worker processes (default: the cores)")
    run.add_argument("--scheduler", metavar="ADDRESS", default=None,
                     help="run on the Dask distributed scheduler at ADDRESS (tcp://host:8786) instead of local processes")
    add_capture_arguments(run, "")
    run.add_argument("--retries", type=bounded_int(0, MAX_RETRIES), default=1, metavar="N", help="resubmissions of a clip whose worker died (default 1)")
    pi = bsub.add_parser("import", parents=[common, db_options(), run], help="fit every clip into a movement and store it",
                         description="Read, retarget and fit every BVH file into a movement and its initial pose; with --store "
                                     "add both to the library (one transaction per clip, entries named after the files).")
    pi.add_argument("--prefix", default="", help="prefix of the stored names (default none: the file's stem)")
    pi.add_argument("--tolerance", type=float, default=None, metavar="DEG",
                    help="fit each joint within DEG degrees RMS (default 5)")
    pi.set_defaults(func=run_batch_command, task="import")
    pc = bsub.add_parser("classify", parents=[common, db_options(), run], help="name the classes of every clip",
                         description="Read and retarget every BVH file and classify its trajectory (nothing is fitted); one JSON "
                                     "object per clip (classes ranked) to --jsonl, and with --store to the library's clips table.")
    pc.add_argument("--classes", metavar="URL|PATH", default=None,
                    help="classes to use: a database URL or library files every worker reaches (default: the "
                         "library --db or $MOTIVE_DB names when it defines classes, else each worker's default "
                         "library, else the shipped files)")
    pc.add_argument("--spans", action="store_true",
                    help="also every occurrence of every class in each clip, with start and end times (as motive find)")
    pc.set_defaults(func=run_batch_command, task="classify")
    p.set_defaults(func=needs_subcommand(p, "a task"))


def _classes_of(db: str | None) -> str | None:
    """Where the workers take classes from without ``--classes``, by the rule every command follows
    (:class:`motive.commands._source.Source`): the library ``--db`` (or ``$MOTIVE_DB``) names, which must
    exist, when it defines classes, else the shipped files; without ``--db``, each worker's default (the
    default library when it defines classes, else the shipped files)."""
    if db is None:
        return None
    from ..resources import LIBRARY_DIR  # noqa: PLC0415
    from ..store import resolve_url  # noqa: PLC0415
    from ._source import Source  # noqa: PLC0415

    with Source(db) as src:
        return resolve_url(db) if src.defines_classes() else str(LIBRARY_DIR)


def run_batch_command(args: argparse.Namespace) -> int:
    from ..batch import BatchError, run_batch
    from ..store import resolve_url

    if getattr(args, "tolerance", None) is not None and not args.tolerance > 0:
        raise CommandError(f"--tolerance must be > 0, got {args.tolerance}")
    if args.retries < 0:
        raise CommandError(f"--retries must be >= 0, got {args.retries}")
    if not args.store and args.jsonl is None:
        raise CommandError(f"batch {args.task}: nothing would keep the results; give --store, --jsonl OUT, or both")
    from ._capture import rate_of  # noqa: PLC0415

    options = {"skeleton": args.skeleton, "lenient": args.lenient, "partial": args.partial, "rate": rate_of(args)}
    if args.task == "classify":
        options["classes"] = args.classes if args.classes is not None else _classes_of(args.db)
        options["spans"] = args.spans
    else:
        options["prefix"] = args.prefix
        options["tolerance"] = args.tolerance
    from tqdm import tqdm

    def on_result(res: dict) -> None:
        if not res["ok"]:
            # the reader's keyword arguments in the command line's words, as capture_error says them
            err = res["error"].replace("strict=False", "--lenient").replace("partial=True, --partial", "--partial")
            tqdm.write(f"motive: {err}", file=sys.stderr)

    try:
        report = run_batch(args.task, args.inputs, jsonl=args.jsonl, store=resolve_url(args.db) if args.store else None,
                           workers=args.workers, scheduler=args.scheduler, options=options, retries=args.retries,
                           on_result=on_result, pattern=args.pattern,
                           create_store=False)  # --store adds to an existing library
    except BatchError as exc:
        raise CommandError(str(exc)) from exc
    except Exception as exc:  # the store refusing to open (schema, driver, a corrupt file) is one line too
        from sqlalchemy.exc import SQLAlchemyError

        from ..store import LibraryError, SchemaError
        from ..store.engine import MissingDriverError
        from ._dbopts import database_error

        if isinstance(exc, (LibraryError, SchemaError, MissingDriverError)):
            raise CommandError(str(exc)) from exc
        if isinstance(exc, SQLAlchemyError):
            raise CommandError(database_error(resolve_url(args.db), exc)) from exc
        raise
    emit(args, report.to_dict(), str(report))
    return 1 if report.failed else 0
