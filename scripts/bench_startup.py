"""Benchmark: the wall time of ``motive classify salute`` against starting Python with numpy and scipy.

Each round runs, one after another in fresh processes, the baseline
``python -c "import numpy, scipy"``, the issue's baseline ``python -c
"import numpy, scipy.spatial.transform"`` (what motive's rotations need) and
``motive classify salute`` (the shipped library, no database: a scratch
``XDG_DATA_HOME``). The medians over the rounds and their ratios are printed:
the ratios carry over to another machine, the seconds do not.

    .venv/bin/python scripts/bench_startup.py            # 7 rounds
    .venv/bin/python scripts/bench_startup.py --rounds 15
    .venv/bin/python scripts/bench_startup.py --cpu       # the processes' CPU time, steadier under load
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

COMMANDS = {
    "import numpy, scipy": [sys.executable, "-c", "import numpy, scipy"],
    "import numpy, scipy.spatial.transform": [sys.executable, "-c", "import numpy, scipy.spatial.transform"],
    "motive classify salute": [sys.executable, "-c", "import sys; from motive.cli import main; sys.exit(main())",
                               "classify", "salute"],
}


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd: list[str], env: dict[str, str], cpu: bool = False) -> float:
    """Seconds of one run of ``cmd`` (which must succeed): wall time, or with ``cpu`` its CPU time."""
    clock = _children_cpu if cpu else time.perf_counter
    t0 = clock()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return clock() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7, help="rounds, each running every command once (default 7)")
    ap.add_argument("--cpu", action="store_true", help="CPU time (user + system) of the processes instead of wall time")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "XDG_DATA_HOME": tmp, "HOME": tmp,
               "PYTHONPATH": os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)}
        for cmd in COMMANDS.values():  # warm the file cache
            run(cmd, env)
        times: dict[str, list[float]] = {k: [] for k in COMMANDS}
        for _ in range(max(1, args.rounds)):
            for name, cmd in COMMANDS.items():
                times[name].append(run(cmd, env, args.cpu))
    med = {k: statistics.median(v) for k, v in times.items()}
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    print(f"median {'CPU' if args.cpu else 'wall'} time of {args.rounds} rounds (load average {load}):")
    for name, v in med.items():
        print(f"  {name:40s} {v:6.3f} s")
    cli = med["motive classify salute"]
    for base in ("import numpy, scipy", "import numpy, scipy.spatial.transform"):
        print(f"motive classify salute: {cli / med[base]:.2f}x `python -c \"{base}\"`")
    return 0


if __name__ == "__main__":
    sys.exit(main())
