"""The one place the generated-suite scripts call the recogniser.

``from motive import classify, find``: ``classify(movement_or_trajectory,
initial=None, body=None) -> Result`` (``Result.names``: ranked class names)
and ``find(trajectory_or_movement, body=None, initial=None, names=None) ->
list[Span]`` (``.name``, ``.start``, ``.end``, ``.probability``, seconds).
"""

from __future__ import annotations

from typing import Any

__all__ = ["api", "classify_names", "find_spans", "first_is", "predicted", "add_sensor_arguments", "sensor_options"]


def api() -> str:
    """Which recogniser the scripts use (recorded in their reports)."""
    return "motive.classify/find"


def classify_names(movement: Any, initial: Any = None, body: Any = None) -> list[str]:
    """Ranked class names for one movement on ``body`` from ``initial``."""
    from motive import classify

    return list(classify(movement, initial=initial, body=body, explain=False).names)


def find_spans(movement: Any, initial: Any = None, body: Any = None, names: Any = None) -> list[dict]:
    """Every span the recogniser finds, as ``{"name", "start", "end", "probability"}`` (seconds)."""
    from motive import find

    return [{"name": s.name, "start": float(s.start), "end": float(s.end), "probability": float(s.probability)}
            for s in find(movement, body=body, initial=initial, names=names)]


def predicted(ranked: list[str], labels: tuple[str, ...]) -> str:
    """The top-ranked name that is one of ``labels`` (adverbs after a space are dropped), else ``"none"``."""
    for n in ranked:
        base = n.split(" ")[0]
        if base in labels:
            return base
    return "none"


def _general() -> dict[str, frozenset[str]]:
    """Class name -> itself and every class it refines, directly or not (the default classes)."""
    from motive.recognition import default_recogniser

    classes = default_recogniser().classes.classes
    out: dict[str, frozenset[str]] = {}

    def up(n: str, seen: frozenset[str] = frozenset()) -> frozenset[str]:
        if n not in out:
            c = classes.get(n)
            more = [up(r, seen | {n}) for r in (c.refines if c is not None else ()) if r not in seen]
            out[n] = frozenset({n}).union(*more)
        return out[n]

    for n in classes:
        up(n)
    return out


_GENERAL: dict[str, frozenset[str]] | None = None


def first_is(ranked: list[str], label: str) -> bool:
    """Whether the first-ranked class of ``ranked`` (any class, not only the labels; adverbs dropped) is
    ``label`` or refines it (``raise_right_hand_high`` for ``raise_right_hand``); ``rest``: nothing ranked.

    What a user reading ``motive classify`` sees first, where :func:`predicted` skips classes outside the labels.
    """
    global _GENERAL
    if not ranked:
        return label in ("rest", "none")
    if _GENERAL is None:
        _GENERAL = _general()
    first = ranked[0].split(" ")[0]
    return label in _GENERAL.get(first, frozenset({first}))


def add_sensor_arguments(ap: Any) -> None:
    """The simulated-sensor options both generated-suite scripts take (:mod:`motive.generate.sensor`)."""
    ap.add_argument("--sensor", choices=("kinect",), help="through a simulated sensor (motive.generate.sensor)")
    ap.add_argument("--rate", type=float, default=30.0, help="the sensor's frames per second (default 30; Kinect v1 15-30)")
    ap.add_argument("--untrimmed", action="store_true", help="with --sensor: 1-2 s of a calibration pose before and after")
    ap.add_argument("--jitter", type=float, default=1.0, metavar="SCALE",
                    help="with --sensor: the per-joint jitter times SCALE (default 1: KINECT_V1_SIGMA, 1-3 cm)")
    ap.add_argument("--lost", type=float, default=0.02, metavar="SHARE", help="with --sensor: share of frames lost (default 0.02)")
    ap.add_argument("--wobble", type=float, default=0.03, metavar="SD",
                    help="with --sensor: relative frame-to-frame bone length wobble (default 0.03)")


def sensor_options(a: Any, prog: str) -> dict | None:
    """The sensor's options from parsed arguments (``None`` without ``--sensor``); bad values stop ``prog``.
    With a ``--seed`` (the suite's), it is kept as ``"seed"``: the sensor's noise is seeded by it."""
    if a.untrimmed and not a.sensor:
        raise SystemExit(f"{prog}: --untrimmed needs --sensor kinect")
    if not (a.rate > 0 and a.jitter >= 0 and 0 <= a.lost < 0.5 and a.wobble >= 0):
        raise SystemExit(f"{prog}: --rate must be > 0 Hz, --jitter and --wobble >= 0, --lost in [0, 0.5); got "
                         f"{a.rate:g}, {a.jitter:g}, {a.wobble:g}, {a.lost:g}")
    if not a.sensor:
        return None
    out = {"rate": a.rate, "untrimmed": a.untrimmed, "jitter": a.jitter, "lost": a.lost, "wobble": a.wobble}
    if hasattr(a, "seed"):
        out["seed"] = a.seed
    return out
