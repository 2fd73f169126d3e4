"""Classify a movement applied to a body: every matching class, ranked and explained.

:func:`classify` samples the movement on the body from the initial pose
(:func:`~motive.classify.features.sample_features`: a few samples plus every
step boundary), lexes it (:func:`~motive.classify.lexer.lex`), parses the
terminals once (:class:`~motive.classify.grammar.MovementGrammar`, cached by
terminal sequence) and checks every class:

    a class holds  <=>  all its criteria hold
                        and (no symbol, or some span parses as its symbol)
                        and every class it refines holds.

Speed qualifiers (:data:`~motive.classify.classes.ADVERBS`) then refine each
matching class that has no explicit refinement with that adverb
("raise_left_hand slowly"), measured on the joints the class's criteria name.

Many movements: :meth:`Classifier.classify_many` gives the same results as
:meth:`Classifier.classify` on each, evaluating every criterion once per group
of movements on stacked arrays (:mod:`.batch`); use it when classifying more
than a handful (it is several times faster).

Ranking, most specific first: deeper in the ``refines`` hierarchy first (a
class that refines another comes before it: both hands before one hand, wave
before raise, "raise_right_hand slowly" before "raise_right_hand"), then
qualified before plain, then the number of criteria, then the name.

Open movements (:func:`classify_open`) are decided on members: the corner
members (every open range at its low end, at its high end, and at its middle;
choices at their first and last values) plus ``members`` seeded random
members. A class is ``"always"`` when every member is in it, ``"never"`` when
none is and ``"sometimes"`` otherwise. Durations and delays enter the speed
qualifiers monotonically, so for them the corners give the exact extremes
(interval reasoning); for orientation criteria the verdict is evidence from
the members, stated with their count.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any, Iterable, Sequence

import numpy as np

from ..body import Body, Pose, default_body
from ..kinematics import Trajectory
from ..movement import Choice, Range, SimpleMovement, Step, SuperMovement
from .classes import ADVERBS, ClassDef, load_classes
from .. import rotation as R
from .criteria import AllOf, Outcome, Speed
from .features import DEFAULT_SAMPLES, Features, sample_features, sample_times
from .grammar import Analysis, MovementGrammar, default_grammar
from .lexer import Token, lex

__all__ = ["Classifier", "Match", "Result", "OpenVerdict", "classify", "classify_trajectory", "classify_open",
           "default_classifier", "Timings"]


@dataclass
class Match:
    """One class's verdict on a movement.

    Attributes
    ----------
    name : str
        The class name, or ``"<class> <adverb>"`` for an automatic qualification.
    held : bool
    adverb : str or None
    base : str
        The class the name is built on.
    outcomes : list of Outcome
        Each criterion's verdict (the adverb's last for a qualification).
    symbol : dict or None
        ``{"symbol", "found", "span", "tree", "probability"}`` when the class has a grammar symbol.
    failed_refines : list of str
        Refined classes that do not hold.
    depth : int
        Position in the ``refines`` hierarchy (1 = refines nothing).
    """

    name: str
    held: bool
    base: str
    adverb: str | None = None
    outcomes: list[Outcome] = field(default_factory=list)
    symbol: dict | None = None
    failed_refines: list[str] = field(default_factory=list)
    depth: int = 1
    n_criteria: int = 0

    def rank_key(self) -> tuple:
        return (-self.depth, 0 if self.adverb else 1, -self.n_criteria, self.name)

    def reasons(self) -> list[str]:
        """Why it failed (empty when it held)."""
        out = [o.detail for o in self.outcomes if not o.held]
        if self.symbol is not None and not self.symbol.get("found"):
            out.append(f"no part of the movement parses as {self.symbol['symbol']}")
        out.extend(f"refines {r}, which does not hold" for r in self.failed_refines)
        return out

    def to_dict(self, explain: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {"class": self.name, "held": self.held}
        if self.adverb:
            d["adverb"] = self.adverb
            d["base"] = self.base
        if explain:
            d["criteria"] = [o.to_dict() for o in self.outcomes]
            if self.symbol is not None:
                d["grammar"] = {k: v for k, v in self.symbol.items()}
            if self.failed_refines:
                d["failed_refines"] = list(self.failed_refines)
            if not self.held:
                d["reasons"] = self.reasons()
        return d

    def lines(self) -> list[str]:
        """Readable explanation lines."""
        out = []
        for o in self.outcomes:
            out.extend(o.lines("    "))
        if self.symbol is not None:
            s = self.symbol
            if s.get("found"):
                out.append(f"    + parses as {s['symbol']} over terminals {s['span'][0]}..{s['span'][1]}"
                           + (f" (p = {s['probability']:.3g})" if s.get("probability") else ""))
                if s.get("tree"):
                    out.extend("      " + ln for ln in str(s["tree"]).splitlines())
            else:
                out.append(f"    - no part parses as {s['symbol']}")
        for r in self.failed_refines:
            out.append(f"    - refines {r}, which does not hold")
        return out


@dataclass
class Result:
    """Everything :func:`classify` found.

    Attributes
    ----------
    matches : list of Match
        Classes that hold, most specific first.
    near_misses : list of Match
        Classes that failed narrowly (only when asked for), with reasons.
    tokens : list of Token
    terminals : tuple of str
    unknown : list of str
        Token parts the grammar does not know (read as noise).
    """

    matches: list[Match]
    near_misses: list[Match]
    tokens: list[Token]
    terminals: tuple[str, ...]
    unknown: list[str]
    parse_timed_out: bool = False

    @property
    def names(self) -> list[str]:
        return [m.name for m in self.matches]

    def to_dict(self, explain: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {"matches": [m.to_dict(explain) for m in self.matches]}
        if explain:
            d["tokens"] = [t.text for t in self.tokens]
            if self.unknown:
                d["noise"] = sorted(set(self.unknown))
            if self.parse_timed_out:
                d["parse_timed_out"] = True
        if self.near_misses:
            d["near_misses"] = [m.to_dict(True) for m in self.near_misses]
        return d


@dataclass
class Timings:
    """Seconds spent per stage (accumulated by a :class:`Classifier`)."""

    sampling: float = 0.0
    criteria: float = 0.0
    parsing: float = 0.0
    count: int = 0

    def reset(self) -> None:
        self.sampling = self.criteria = self.parsing = 0.0
        self.count = 0


@dataclass
class OpenVerdict:
    """An open movement against one class: ``"always"``, ``"sometimes"`` or ``"never"``."""

    name: str
    verdict: str
    members_in: int
    members: int
    example_in: int | None = None
    example_out: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"class": self.name, "verdict": self.verdict, "members_in": self.members_in, "members": self.members}


class Classifier:
    """Classes, a grammar and a body, ready to classify many movements.

    Parameters
    ----------
    classes : ClassSet, source for :func:`~motive.classify.classes.load_classes`, or None
        Default: the library (store, else shipped files).
    grammar : MovementGrammar, optional
        Default: the shipped grammar.
    body : Body, optional
        Default body for movements classified without one.
    samples : int
        Evenly spaced samples per movement (step boundaries are added).
    """

    def __init__(self, classes: Any = None, grammar: MovementGrammar | None = None, body: Body | None = None,
                 samples: int = DEFAULT_SAMPLES):
        self.classes = load_classes(classes)
        probs = self.classes.check()
        if probs:
            raise ValueError("; ".join(probs))
        self.grammar = grammar or default_grammar()
        self.body = body or default_body()
        self.samples = samples
        self.timings = Timings()
        self._depth: dict[str, int] = {}
        self._qualified: set[tuple[str, str]] = {(r, c.adverb) for c in self.classes for r in c.refines if c.adverb}
        self._joints: dict[str, list[str]] = {}
        self._adverbs: dict[tuple[str, str], Any] = {}
        self._motion_info: dict[str, tuple[bool, frozenset]] = {}
        for c in self.classes:
            self._depth_of(c.name)
        unknown = sorted({c.symbol for c in self.classes if c.symbol and c.symbol not in self.grammar.symbols})
        if unknown:
            raise ValueError(f"classes name grammar symbols the grammar lacks: {', '.join(unknown)}")

    def _depth_of(self, name: str) -> int:
        d = self._depth.get(name)
        if d is None:
            c = self.classes.classes.get(name)
            d = 1 + max((self._depth_of(r) for r in c.refines), default=0) if c else 1
            self._depth[name] = d
        return d

    def _class_joints(self, c: ClassDef, body: Body) -> list[str]:
        """The limb joints a class's criteria concern (and those above them up to the trunk)."""
        key = c.name
        j = self._joints.get(key)
        if j is None:
            names: set[str] = set()
            stack = [c]
            while stack:
                k = stack.pop()
                names |= k.joints()
                stack.extend(self.classes.classes[r] for r in k.refines if r in self.classes.classes)
            out: set[str] = set()
            for n in names:
                if n not in body:
                    continue
                x: str | None = n
                while x is not None and (x.startswith("right_") or x.startswith("left_")):
                    out.add(x)
                    x = body.parent(x)
            j = self._joints[key] = sorted(out)
        return j

    def _still(self, c: ClassDef, moving: set[str] | None, body: Body) -> bool:
        """Whether class ``c`` cannot hold because none of the joints its criteria depend on moves.

        Only for classes whose every criterion needs motion (``when`` "reach",
        the default, or a speed / oscillation criterion): a constant state is
        never *entered* during the movement.
        """
        if moving is None or not c.criteria:
            return False
        info = self._motion_info.get(c.name)
        if info is None:
            needs = all((getattr(cr, "when", None) in (None, "reach")) or cr.kind in ("speed", "oscillation")
                        for cr in c.criteria)
            deps: set[str] = set()
            for j in c.joints():
                if j in body:
                    deps.update(body.chain_to(j))
            info = self._motion_info[c.name] = (needs, frozenset(deps))
        needs, deps = info
        return needs and not (deps & moving)

    # -- classification --------------------------------------------------------------
    def classify(self, movement: SuperMovement | SimpleMovement, initial: Pose | None = None, body: Body | None = None,
                 *, explain: bool = True, near_misses: bool = False, classes: Iterable[str] | None = None) -> Result:
        """Classify a closed movement applied to ``body`` from ``initial`` (see the module docstring)."""
        if isinstance(movement, SimpleMovement):
            raise ValueError("classify: a simple movement has no joint; apply it to a joint in a super movement")
        if movement.is_open:
            raise ValueError("classify: the movement is open (" + ", ".join(movement.open_attributes()[:4])
                             + "); use classify_open for always/sometimes/never")
        body = body or self.body
        t0 = time.perf_counter()
        f = sample_features(movement, body, initial, samples=self.samples)
        self.timings.sampling += time.perf_counter() - t0
        return self._run(f, movement, explain=explain, near_misses=near_misses, only=classes)

    def classify_many(self, movements: Sequence[SuperMovement], initial: Any = None, body: Body | None = None, *,
                      explain: bool = False, near_misses: bool = False, classes: Iterable[str] | None = None,
                      batch: int = 1024) -> list[Result]:
        """Classify many closed movements at once; the same results as :meth:`classify` on each.

        ``initial`` is one initial pose for every movement (a :class:`Pose`,
        ``(J, 4)`` local orientations, or ``None`` for the rest pose) or a
        list / tuple with one such entry per movement. Movements are sampled
        as :meth:`classify` samples them, grouped by their number of sample
        times, and each criterion is evaluated once per group of up to
        ``batch`` movements on stacked arrays (:mod:`.batch`). Verdicts,
        scores and decisive times equal those of :meth:`classify`; the
        one-line details of an outcome are computed on first use. Movements
        with curved paths are sampled by :mod:`motive.kinematics` (as the
        one-movement path samples them) and checked in groups too.

        Returns
        -------
        list of Result
            One per movement, in order.
        """
        from .batch import Group, RowView, path_local, trajectory_group  # noqa: PLC0415

        mvs = list(movements)
        N = len(mvs)
        body = body or self.body
        if isinstance(initial, (list, tuple)) and len(initial) == N and N > 0 and all(
                p is None or isinstance(p, (Pose, np.ndarray)) for p in initial):
            inits = list(initial)
        else:
            inits = [initial] * N
        out: list[Result | None] = [None] * N
        t0 = time.perf_counter()
        J = len(body)
        q0_cache: dict[int, Any] = {}
        rows_by_T: dict[int, list[int]] = {}
        times: list[Any] = [None] * N
        q0s: list[Any] = [None] * N
        paths_by_T: dict[int, list[int]] = {}
        for k, mv in enumerate(mvs):
            if isinstance(mv, SimpleMovement):
                raise ValueError("classify: a simple movement has no joint; apply it to a joint in a super movement")
            if mv.is_open:
                raise ValueError("classify: the movement is open (" + ", ".join(mv.open_attributes()[:4])
                                 + "); use classify_open for always/sometimes/never")
            body.check_joints(mv.joints)
            if any(getattr(s.movement, "path", None) is not None for _, _, s in mv.steps()):
                t = sample_times(mv, self.samples)
                times[k] = t
                paths_by_T.setdefault(t.size, []).append(k)
                continue
            p = inits[k]
            if p is not None:
                q = q0_cache.get(id(p))
                if q is None:
                    q = q0_cache[id(p)] = (p.local_array(body) if isinstance(p, Pose)
                                           else R.check_quaternion(p, name="initial"), p)
                q0s[k] = q[0]
            t = sample_times(mv, self.samples)
            times[k] = t
            rows_by_T.setdefault(t.size, []).append(k)
        self.timings.sampling += time.perf_counter() - t0
        ident = None
        work = [(False, rows) for rows in rows_by_T.values()] + [(True, rows) for rows in paths_by_T.values()]
        for curved, rows in work:
            for lo in range(0, len(rows), batch):
                part = rows[lo:lo + batch]
                s0 = time.perf_counter()
                tt = np.stack([times[k] for k in part])
                if curved:
                    # curved paths: sampled as motive.kinematics samples them (the one-movement path does too)
                    g = trajectory_group(tt, body, [mvs[k] for k in part],
                                         [path_local(mvs[k], body, times[k], inits[k]) for k in part])
                else:
                    if all(q0s[k] is None for k in part):
                        q0 = None
                    else:
                        if ident is None:
                            ident = R.identity((J,))
                        q0 = np.stack([ident if q0s[k] is None else q0s[k] for k in part])
                    g = Group(tt, body, [mvs[k] for k in part], q0)
                    g.sample_all()
                self.timings.sampling += time.perf_counter() - s0
                for r, k in enumerate(part):
                    view = RowView(body, mvs[k])
                    oc = _BatchOutcomes(g, r, view, mvs[k], inits[k], body, self.samples)
                    out[k] = self._run(view, mvs[k], explain=explain, near_misses=near_misses, only=classes,  # type: ignore[arg-type]
                                       outcome_of=oc, held_of=oc.held)
        return out  # type: ignore[return-value]

    def classify_trajectory(self, traj: Trajectory, movement: SuperMovement | None = None, *, explain: bool = True,
                            near_misses: bool = False, classes: Iterable[str] | None = None,
                            captured: bool = True) -> Result:
        """Classify a sampled trajectory (e.g. captured motion).

        Criteria are checked on the trajectory's own samples; the lexer and
        the grammar read ``movement`` (the fitted movement of a capture; default
        ``traj.movement``); speed qualifiers use the trajectory's angular speeds
        when ``captured``.
        """
        mv = traj.movement if movement is None else movement
        f = Features.from_trajectory(traj, mv, captured=captured)
        return self._run(f, mv, explain=explain, near_misses=near_misses, only=classes)

    def _run(self, f: Features, movement: SuperMovement | None, *, explain: bool, near_misses: bool,
             only: Iterable[str] | None, outcome_of: Any = None, held_of: Any = None) -> Result:
        """Check every class on ``f``; ``outcome_of(criterion)`` (default ``criterion.outcome(f)``)
        gives a criterion's verdict (the batched path passes precomputed ones) and ``held_of(criterion)``,
        when given, whether it holds (cheaper, for classes that turn out not to hold)."""
        if outcome_of is None:
            outcome_of = lambda cr: cr.outcome(f)  # noqa: E731
        t0 = time.perf_counter()
        tokens = lex(movement) if movement is not None and not movement.is_open else []
        terms, unknown = self.grammar.terminals(tokens)
        analysis: Analysis | None = None
        t1 = time.perf_counter()
        self.timings.parsing += t1 - t0
        parse_before = self.timings.parsing

        def get_analysis() -> Analysis:
            nonlocal analysis
            if analysis is None:
                s = time.perf_counter()
                analysis = self.grammar.analyse(terms)
                self.timings.parsing += time.perf_counter() - s
            return analysis

        memo: dict[str, Match] = {}
        moving = _moving_joints(movement, f) if movement is not None else None

        def check(name: str) -> Match:
            m = memo.get(name)
            if m is not None:
                return m
            c = self.classes[name]
            failed = [r for r in c.refines if not check(r).held]
            if not near_misses and (failed or self._still(c, moving, f.body)):
                # cannot hold: a refined class fails, or nothing the criteria look at moves
                # (every criterion needs the body to move into its state); not explained
                m = memo[name] = Match(name, False, name, c.adverb, [], None, failed, self._depth_of(name),
                                       len(c.criteria) + (1 if c.symbol else 0))
                return m
            if held_of is not None and not near_misses and not all(held_of(cr) for cr in c.criteria):
                # a class that fails is not shown without near misses: its verdict is all that is needed
                outcomes: list[Outcome] = []
                held = False
            else:
                outcomes = [outcome_of(cr) for cr in c.criteria]
                held = all(o.held for o in outcomes)
            sym = None
            if c.symbol and not (held or explain or near_misses):
                # the criteria already fail and nothing is explained: no need to parse
                # (a captured clip's long token sequence makes the parse the costly part)
                sym = {"symbol": c.symbol, "found": None, "span": None}
            elif c.symbol:
                a = get_analysis()
                found = a.has(c.symbol)
                sym = {"symbol": c.symbol, "found": found, "span": a.widest(c.symbol)}
                if a.timed_out:
                    sym["timed_out"] = True
                held = held and found
            held = held and not failed
            m = Match(name, held, name, c.adverb, outcomes, sym, failed, self._depth_of(name),
                      len(c.criteria) + (1 if c.symbol else 0))
            memo[name] = m
            return m

        names = list(only) if only is not None else list(self.classes.classes)
        for n in names:
            check(n)
        # speed qualifiers of every matching class without an explicit refinement by that adverb
        extra: list[Match] = []
        for n in names:
            m = memo[n]
            if not m.held or m.adverb:
                continue
            joints = self._class_joints(self.classes[n], f.body)
            for adv, crit in ADVERBS.items():
                if (n, adv) in self._qualified:
                    continue
                c2 = self._adverbs.get((n, adv))
                if c2 is None:
                    c2 = self._adverbs[(n, adv)] = replace(crit, joints=tuple(joints))
                o = outcome_of(c2)
                if o.held:
                    extra.append(Match(f"{n} {adv}", True, n, adv, [*m.outcomes, o], m.symbol, [], m.depth + 1,
                                       m.n_criteria + 1))
        self.timings.criteria += time.perf_counter() - t1 - (self.timings.parsing - parse_before)
        matches = sorted([m for n, m in memo.items() if m.held and n in names] + extra, key=Match.rank_key)
        misses: list[Match] = []
        if near_misses:
            for n in names:
                m = memo[n]
                if m.held:
                    continue
                failing = len([o for o in m.outcomes if not o.held]) + (1 if m.symbol and not m.symbol["found"] else 0)
                if not m.failed_refines and failing <= 1:
                    misses.append(m)
            misses.sort(key=Match.rank_key)
        if explain:
            s = time.perf_counter()
            for m in matches + misses:
                if m.symbol is not None and m.symbol.get("found") and "tree" not in m.symbol:
                    tree, prob, _ = self.grammar.best_tree(m.symbol["symbol"], terms)
                    m.symbol["tree"] = tree.pformat(margin=100) if tree is not None else None
                    m.symbol["probability"] = prob
            self.timings.parsing += time.perf_counter() - s
        self.timings.count += 1
        timed_out = analysis.timed_out if analysis is not None else False
        return Result(matches, misses, tokens, terms, unknown, timed_out)

    # -- open movements ------------------------------------------------------------------
    def classify_open(self, movement: SuperMovement, initial: Pose | None = None, body: Body | None = None, *,
                      members: int = 24, seed: int = 0) -> list[OpenVerdict]:
        """Always / sometimes / never for every class (see the module docstring).

        A closed movement is its own only member.
        """
        mems = open_members(movement, members, seed)
        counts: dict[str, list[int]] = {}
        # the members in one batch: the same verdicts as classify on each
        for i, r in enumerate(self.classify_many(mems, [initial] * len(mems), body, explain=False)):
            held = set(r.names)
            for n in list(self.classes.classes) + [x for x in held if x not in self.classes.classes]:
                counts.setdefault(n, [])
                if n in held:
                    counts[n].append(i)
        out = []
        N = len(mems)
        for n, ins in counts.items():
            k = len(ins)
            verdict = "always" if k == N else ("never" if k == 0 else "sometimes")
            ex_out = next((i for i in range(N) if i not in set(ins)), None)
            out.append(OpenVerdict(n, verdict, k, N, ins[0] if ins else None, ex_out))
        order = {"always": 0, "sometimes": 1, "never": 2}
        out.sort(key=lambda v: (order[v.verdict], -v.members_in, v.name))
        return out


class _BatchOutcomes:
    """``outcome_of`` for one movement of a batch: verdicts from the group's arrays, details on first use."""

    __slots__ = ("g", "r", "view", "movement", "initial", "body", "samples", "_f", "__weakref__")

    def __init__(self, g: Any, r: int, view: Any, movement: SuperMovement, initial: Any, body: Body, samples: int):
        self.g, self.r, self.view, self.movement = g, r, view, movement
        self.initial, self.body, self.samples = initial, body, samples
        self._f: Features | None = None

    def features(self) -> Features:
        """The one-movement features (built on first use, for explanations)."""
        if self._f is None:
            self._f = sample_features(self.movement, self.body, self.initial, samples=self.samples)
        return self._f

    def _lists(self, cr: Any) -> tuple:
        g = self.g
        lists = g.rows.get(id(cr))
        if lists is None:
            held, score, at, _ = g.outcome(cr)
            lists = g.rows[id(cr)] = (cr, held.tolist(), score.tolist(), at.tolist())
        return lists

    def held(self, cr: Any) -> bool:
        """Whether ``cr`` holds (no :class:`Outcome` built)."""
        if isinstance(cr, Speed):
            return cr.measure(self.view)[0] >= 0
        return self._lists(cr)[1][self.r]

    def __call__(self, cr: Any) -> Outcome:
        if isinstance(cr, Speed):
            return cr.outcome(self.view)
        lists = self._lists(cr)
        r = self.r
        a = lists[3][r]
        o = Outcome(lists[1][r], cr, lambda: cr.outcome(self.features()).detail, lists[2][r],
                    None if a != a else a)
        if isinstance(cr, AllOf):
            o.parts = lambda: cr.outcome(self.features()).parts
        return o


def _moving_joints(movement: SuperMovement, f: Features) -> set[str] | None:
    """Joints that turn during the movement (``None`` for captured motion: everything may move)."""
    if f.captured:
        return None
    out = set()
    for j, seq in movement.tracks:
        for s in seq:
            m = s.movement
            if getattr(m, "path", None) is not None or abs(float(m.angle)) > 1e-9:
                out.add(j)
                break
    return out


def _attr(step: Step, attr: str) -> Any:
    return step.delay if attr == "delay" else getattr(step.movement, attr)


def _pick(v: Any, where: str) -> Any:
    if isinstance(v, Range):
        return {"lo": v.lo, "hi": v.hi, "mid": 0.5 * (v.lo + v.hi)}[where]
    if isinstance(v, Choice):
        vals = v.values
        pick = {"lo": vals[0], "hi": vals[-1], "mid": vals[len(vals) // 2]}[where]
        return _pick(pick, where) if isinstance(pick, (Range, Choice)) else pick
    return None  # FREE: drawn at random


def open_members(movement: SuperMovement, count: int = 24, seed: int = 0) -> list[SuperMovement]:
    """Corner members (open ranges all low, all high, all middle) then ``count`` seeded random members."""
    if not movement.is_open:
        return [movement]
    rng = np.random.default_rng(seed)
    out: list[SuperMovement] = []
    for where in ("lo", "hi", "mid"):
        binds = {}
        for j, seq in movement.tracks:
            for i, s in enumerate(seq):
                for attr in ("delay", "angle", "axis", "interp", "duration"):
                    v = _attr(s, attr)
                    if isinstance(v, (Range, Choice)):
                        p = _pick(v, where)
                        if p is not None:
                            binds[f"{j}[{i}].{attr}"] = p
        m = movement.close(binds) if binds else movement
        out.append(m.sample_member(rng) if m.is_open else m)
    out.extend(movement.members(count, seed))
    return out


_DEFAULT: Classifier | None = None


def default_classifier() -> Classifier:
    """A shared :class:`Classifier` over the default classes and grammar (built once)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = Classifier()
    return _DEFAULT


def _classifier(classes: Any) -> Classifier:
    if classes is None:
        return default_classifier()
    if isinstance(classes, Classifier):
        return classes
    return Classifier(classes)


def classify(movement: SuperMovement, initial: Pose | None = None, body: Body | None = None, classes: Any = None,
             *, explain: bool = True, near_misses: bool = False) -> Result:
    """Every class ``movement`` (closed) belongs to when applied to ``body`` from ``initial``, ranked.

    ``classes``: a :class:`Classifier`, a :class:`ClassSet`, or anything
    :func:`~motive.classify.classes.load_classes` accepts; default the library.
    """
    return _classifier(classes).classify(movement, initial, body, explain=explain, near_misses=near_misses)


def classify_trajectory(traj: Trajectory, movement: SuperMovement | None = None, classes: Any = None, *,
                        explain: bool = True, near_misses: bool = False, captured: bool = True) -> Result:
    """Classify a sampled (e.g. captured) trajectory; see :meth:`Classifier.classify_trajectory`."""
    return _classifier(classes).classify_trajectory(traj, movement, explain=explain, near_misses=near_misses,
                                                    captured=captured)


def classify_open(movement: SuperMovement, initial: Pose | None = None, body: Body | None = None, classes: Any = None,
                  *, members: int = 24, seed: int = 0) -> list[OpenVerdict]:
    """Always / sometimes / never per class for an open movement; see :meth:`Classifier.classify_open`."""
    return _classifier(classes).classify_open(movement, initial, body, members=members, seed=seed)
