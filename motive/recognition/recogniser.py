"""The two-level recogniser: detectors turn motion into events, a PCFG parses them.

One path for every input. A symbolic movement is sampled onto the body
(:func:`motive.kinematics.sample`, :data:`RATE` Hz plus every step's start
and end); a captured or sampled :class:`~motive.kinematics.Trajectory` is used
as it is. Then:

1. **events** -- every detector of ``grammars/detectors.toml``
   (:mod:`.detectors`) runs over the trajectory's samples;
2. **parse** -- each class's grammar symbol (its table's ``rules``) is
   parsed over the events of its own terminals with the error-tolerant
   Viterbi parser (:mod:`.parser`): a class's best occurrence is its most
   probable derivation over any span;
3. **criteria** -- a class's orientation criteria (the reference's raise
   hand: shoulder turned between pi/4 and pi, elbow near (pi, 0, 0); a salute's
   end pose) are checked on the trajectory;
4. **decide** -- a class holds when its derivation's *evidence* (event
   confidences and error probabilities, 1 for a clean parse of sure events)
   is at least :data:`HOLD`, its criteria hold and every class it refines
   holds; a class that another holding class *suppresses* over overlapping
   times (its ``suppresses``, in the class's table with the reason: a hard
   negative over the gesture its events resemble) is dropped; speed qualifiers (adverbs) then
   refine each matching class.

Ranking: deeper in the ``refines`` hierarchy first (both hands before one
hand, wave before raise, "slowly" before plain), then by probability.

:func:`find` reports every occurrence of every class in a long recording
(spotting: the parse of substrings of the event stream), as :class:`Span`
values in seconds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping, Sequence

import numpy as np

from ..body import Body, Pose, default_body
from ..kinematics import MAX_SAMPLES, Trajectory, check_sample_count, sample, sample_many
from ..movement import Choice, Range, SimpleMovement, Step, SuperMovement, check_member_count
from .classes import ADVERBS, ClassDef, load_classes
from .criteria import Outcome
from .detectors import DetectorSet, Event, default_detectors, detect_many
from .features import Features, sample_times
from ..resources import GRAMMAR_DIR, LIBRARY_DIR
from .parser import Derivation, EventParser, Rule, read_rules
from .posterior import pooled, posteriors
from .._lazy import Lazy
from .._text import did_you_mean, escape

__all__ = ["Recogniser", "Match", "Result", "Span", "OpenVerdict", "Timings", "EventGrammar", "default_recogniser",
           "recogniser_for",
           "default_event_grammar", "grammar_of", "GrammarError", "unemitted", "open_members", "HOLD", "RATE", "EVENTS_PCFG",
           "MAX_RECOGNISER_SAMPLES", "RecordingLimitError", "check_recording_length"]

#: Smallest evidence (event confidences times error probabilities) for a class to hold.
HOLD = 0.5
#: Confidence of the entry into a state an input starts in (its start was not seen), capture or movement alike.
ASSUMED_ENTRY = 0.6
#: Sample rate (Hz) at which symbolic movements are turned into trajectories.
RATE = 40.0
#: Most samples of one trajectory the recogniser takes (classify, find): 150,000, about 21 minutes at
#: 120 Hz. A captured trajectory on the default body is about 4.2 KB a sample and the recogniser works
#: about 5 KB a sample above it (every detector criterion's per-sample states and margins, the joints'
#: speeds, the features' caches): ``motive classify`` on a 150,000-frame, 31-joint BVH capture peaks at
#: 1.35 GB and runs under a 2 GB address space, while the longest capture the BVH reader accepts
#: (2**23 joint-frames: 270,000 frames of 31 joints) needs more than 2 GB for its trajectory and the
#: recogniser together. A longer recording is refused before anything is worked out on it (on the
#: command line as soon as a capture's frame count is read); cut it into parts and classify or find
#: on each.
MAX_RECOGNISER_SAMPLES = 150_000


class RecordingLimitError(ValueError):
    """A trajectory of more samples than the recogniser takes (:data:`MAX_RECOGNISER_SAMPLES`).

    Not a :class:`~motive.kinematics.SampleLimitError`: ``--max-samples`` does not raise it.

    Attributes
    ----------
    count : int
        The recording's samples.
    limit : int
        The limit it exceeds.
    what : str
        The recording, as the message names it (its file on the command line).
    """

    def __init__(self, message: str, count: int, limit: int, what: str):
        super().__init__(message)
        self.count, self.limit, self.what = count, limit, what


def _duration_text(seconds: float) -> str:
    return f"{seconds / 60.0:.1f} minutes" if seconds >= 60.0 else f"{seconds:.3g} s"


def check_recording_length(count: int, duration: float, what: str = "the recording") -> None:
    """Refuse (:class:`RecordingLimitError`) a recording of ``count`` samples over ``duration`` seconds
    above :data:`MAX_RECOGNISER_SAMPLES`, with its numbers and the remedy; ``what`` names it."""
    limit = MAX_RECOGNISER_SAMPLES
    if count <= limit:
        return
    per = limit * duration / max(count - 1, 1) if count > 1 else 0.0
    raise RecordingLimitError(
        f"{what}: {count:,} samples ({_duration_text(duration)}), more than the recogniser's limit of {limit:,} samples "
        f"(about {per / 60.0:.0f} minutes of this recording): cut it into parts of at most {limit:,} frames and "
        "classify or find on each part", count, limit, what)


#: Movements :meth:`Recogniser.classify_many` samples and detects on together.
_BATCH = 128
#: Most parses a recogniser remembers (the oldest is forgotten first).
_PARSE_MEMO = 4096
#: The shipped rule probabilities of the classes' grammar rules (``motive learn`` writes the user's own).
EVENTS_PCFG = GRAMMAR_DIR / "events.pcfg"


# ---------------------------------------------------------------------------
# results


@dataclass(frozen=True)
class Span:
    """One occurrence of a class in a recording: ``name`` from ``start`` to ``end`` seconds, with its
    posterior ``probability`` against the occurrences over the same time and against chance
    (:func:`~motive.recognition.posterior.posteriors`)."""

    name: str
    start: float
    end: float
    probability: float

    def __str__(self) -> str:
        return f"{self.start:7.2f} - {self.end:7.2f} s  {self.name}  (p = {self.probability:.2f})"

    def __repr__(self) -> str:
        return f"Span({self.name!r}, {self.start:.2f}-{self.end:.2f} s, p={self.probability:.2f})"

    def to_dict(self) -> dict[str, Any]:
        return {"class": self.name, "start": round(self.start, 3), "end": round(self.end, 3),
                "probability": round(self.probability, 4)}


@dataclass
class Match:
    """One class's verdict.

    Attributes
    ----------
    name : str
        The class, or ``"<class> <adverb>"`` for an automatic qualification.
    held : bool
    probability : float
        For a class that holds, its posterior against the other classes
        listed over the same time and against chance
        (:func:`~motive.recognition.posterior.posteriors`): comparable
        across classes, the list's order. For one that does not, its best
        derivation's score.
    score : float
        The best derivation's score, which the posterior is built from: its
        evidence times the geometric mean of its rule probabilities (the raw
        product is ``symbol["probability"]``).
    evidence : float
        Event confidences times error probabilities (decides ``held`` against :data:`HOLD`).
    start, end : float or None
        Seconds: the span of the derivation.
    base, adverb, depth
        The class the name is built on, the adverb, the depth in ``refines``.
    specificity : float
        How much of the movement the class explains: the events its
        derivation uses, and more than any class it refines (a whole step
        more with events of its own, half of one for a manner alone: a
        speed class or an automatic adverb).
    outcomes : list of Outcome
        The class's criteria.
    symbol : dict or None
        ``{"symbol", "found", "span", "tree", "probability"}`` for a class with a grammar symbol.
    missing : list of str
        Why it failed or what it tolerated: missing or weak events, fidgets.
    """

    name: str
    held: bool
    probability: float = 0.0
    evidence: float = 0.0
    start: float | None = None
    end: float | None = None
    base: str = ""
    adverb: str | None = None
    depth: int = 1
    #: The class's criteria, or a function that evaluates them (a failed class's, when its explanation is read).
    outcomes: Any = Lazy(empty=list)
    symbol: dict | None = None
    #: Why it failed or what it tolerated, or a function that builds it (explanations are formatted when first read).
    missing: Any = Lazy(empty=list)
    failed_refines: list[str] = field(default_factory=list)
    suppressed_by: str | None = None
    #: A manner (a speed refinement) of a class that another holding class explains over the same time:
    #: ``"EXPLAINER, which explains CLASS"``, the class whose movement the speed was measured on.
    manner_of: str | None = None
    #: How many of the derivation's events are swings (an oscillation: waving, nodding, a jab).
    swings: int = 0
    specificity: float = 0
    near: bool = True
    core_end: float | None = None
    #: The class whose occurrence this one is reported within (:meth:`Recogniser.find` gives that class's
    #: span for it: it refines or explains this one over most of its time); None for a report of its own.
    within: str | None = None
    #: How many occurrences of the class the input holds (its span runs from the first to the last; its
    #: probability, derivation and criteria are the best one's).
    occurrences: int = 0
    #: The best derivation's score (see the class docstring); the posterior ``probability`` is built from it.
    score: float = 0.0

    def rank_key(self) -> tuple:
        # an adverb refines its base's depth only against that base: a deeper class (both hands over one
        # hand) still comes before an adverb of a shallower one
        return (-self.specificity, -(self.depth - (1 if self.adverb else 0)), 0 if self.adverb else 1,
                -self.probability, self.name)

    def __repr__(self) -> str:
        at = f", {self.start:.2f}-{self.end:.2f} s" if self.start is not None and self.end is not None else ""
        return f"Match({self.name!r}, p={self.probability:.2f}{at}{'' if self.held else ', not held'})"

    __str__ = __repr__

    def reasons(self) -> list[str]:
        """Why it failed (empty when it held)."""
        if self.held:
            return []
        out = [o.detail for o in self.outcomes if not o.held]
        out.extend(self.missing)
        if self.symbol is not None and not self.symbol.get("found") and not self.missing:
            out.append(f"no events parse as {self.symbol['symbol']}")
        out.extend(f"refines {r}, which does not hold" for r in self.failed_refines)
        if self.suppressed_by:
            out.append(f"{self.suppressed_by} explains the same events better")
        if self.manner_of:
            out.append(f"its speed is that of {self.manner_of}")
        return out

    def to_dict(self, explain: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {"class": self.name, "held": self.held, "probability": round(self.probability, 4),
                             "score": round(self.score, 4)}
        if self.start is not None:
            d["start"] = round(self.start, 3)
            d["end"] = round(float(self.end), 3)
        if self.adverb:
            d["adverb"] = self.adverb
            d["base"] = self.base
        if self.within:
            d["within"] = self.within
        if self.occurrences > 1:
            d["occurrences"] = self.occurrences
        if explain:
            d["evidence"] = round(self.evidence, 4)
            d["criteria"] = [o.to_dict() for o in self.outcomes]
            if self.symbol is not None:
                d["grammar"] = {k: v for k, v in self.symbol.items()}
            if self.missing:
                d["tolerated" if self.held else "missing"] = list(self.missing)
            if self.failed_refines:
                d["failed_refines"] = list(self.failed_refines)
            if not self.held:
                d["reasons"] = self.reasons()
        return d

    def lines(self) -> list[str]:
        """Readable explanation lines."""
        out = []
        if self.start is not None:
            said = f"posterior {self.probability:.3g}, score {self.score:.3g}" if self.held else f"score {self.probability:.3g}"
            out.append(f"    p = {said} (evidence {self.evidence:.2f}), {self.start:.2f}-{self.end:.2f} s")
        for o in self.outcomes:
            out.extend(o.lines("    "))
        s = self.symbol
        if s is not None:
            if s.get("found"):
                out.append(f"    + parses as {s['symbol']} over events {s['span'][0]}..{s['span'][1]}")
                if s.get("tree"):
                    out.extend("      " + ln for ln in str(s["tree"]).splitlines())
            else:
                out.append(f"    - no events parse as {s['symbol']}")
        for m in self.missing:
            out.append(f"    {'~' if self.held else '-'} {m}")
        for r in self.failed_refines:
            out.append(f"    - refines {r}, which does not hold")
        if self.suppressed_by:
            out.append(f"    - {self.suppressed_by} explains the same events better")
        if self.manner_of:
            out.append(f"    - its speed is that of {self.manner_of}")
        return out


@dataclass
class Result:
    """What :func:`classify` found.

    Attributes
    ----------
    matches : list of Match
        Classes that hold, ranked.
    near_misses : list of Match
        Classes that narrowly failed (when asked for), with reasons.
    events : list of Event
        The event stream, in time order.
    duration : float
        Seconds.
    spans : list of Span
        The same decision as :meth:`Recogniser.find`'s: each occurrence of a
        class asked for that stands, in time order (a class that refines or
        explains another over its time reports it).
    """

    matches: list[Match]
    near_misses: list[Match] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    duration: float = 0.0
    #: The classes' occurrences as :meth:`Recogniser.find` reports them (the same decision, as spans).
    spans: list[Span] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [m.name for m in self.matches]

    @property
    def tokens(self) -> list[Event]:
        """The events (kept under the name earlier versions used)."""
        return self.events

    def __repr__(self) -> str:
        shown = ", ".join(f"{m.name} ({m.probability:.2f})" for m in self.matches[:6])
        more = f", +{len(self.matches) - 6} more" if len(self.matches) > 6 else ""
        return f"Result([{shown}{more}], {len(self.events)} events)"

    def __str__(self) -> str:
        return ", ".join(self.names) if self.matches else "no class"

    def to_dict(self, explain: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {"matches": [m.to_dict(explain) for m in self.matches]}
        if explain:
            d["events"] = [e.to_dict() for e in self.events]
        if self.near_misses:
            d["near_misses"] = [m.to_dict(True) for m in self.near_misses]
        return d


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


@dataclass
class Timings:
    """Seconds spent per stage (accumulated by a :class:`Recogniser`)."""

    sampling: float = 0.0
    events: float = 0.0
    parsing: float = 0.0
    criteria: float = 0.0
    count: int = 0

    def reset(self) -> None:
        self.sampling = self.events = self.parsing = self.criteria = 0.0
        self.count = 0


# ---------------------------------------------------------------------------
# the grammar


def _unreadable_probabilities(path: str, exc: BaseException) -> ValueError:
    """The one-line error for a rule-probabilities file that cannot be read or parsed, with the remedy."""
    what = getattr(exc, "strerror", None) or str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return ValueError(f"{path}: cannot read the event grammar's rule probabilities: {what}; re-run "
                      "`motive learn`, or delete the file to use the shipped ones")


class EventGrammar:
    """The event grammar: nltk CFG text with rule probabilities (nltk PCFG text) beside it.

    Productions missing from the probabilities get the uniform share of what
    their left-hand side has left, so a grammar without learned
    probabilities still ranks (every alternative equally likely).
    """

    def __init__(self, cfg_text: str, pcfg_text: str | None = None, source: str = "", *, pcfg_source: str | None = None,
                 empty_ok: bool = False, owners: Mapping[str, str] | None = None):
        """``pcfg_source``: the file ``pcfg_text`` was read from (:meth:`load`); its problems, an empty file's
        too, then name it with the remedy. ``empty_ok``: no rules is a grammar that parses nothing (the
        classes of :func:`grammar_of` may all be criteria alone), not an error. ``owners``: symbol -> the class
        whose rules define it (:func:`grammar_of`)."""
        self.source = source
        self.cfg_text = cfg_text
        try:  # no rules at all: classes of criteria alone, which parse nothing
            rules = read_rules(cfg_text) if cfg_text.strip() or not empty_ok else []
        except ValueError as exc:
            raise ValueError(f"{source or 'event grammar'}: {exc}") from None
        learned: dict[tuple, float] = {}
        if pcfg_text or (pcfg_text is not None and pcfg_source is not None):
            try:
                for r in read_rules(pcfg_text, probabilistic=True):
                    learned[r.key()] = float(r.prob)  # type: ignore[arg-type]
            except ValueError as exc:
                if pcfg_source is not None:
                    raise _unreadable_probabilities(pcfg_source, exc) from None
                raise ValueError(f"{source or 'event grammar'} probabilities: {exc}") from None
        by_lhs: dict[str, list[Rule]] = {}
        for r in rules:
            by_lhs.setdefault(r.lhs, []).append(r)
        prods: list[Rule] = []
        for lhs, ps in by_lhs.items():
            known = [learned.get(r.key()) for r in ps]
            have = sum(x for x in known if x is not None)
            free = [r for r, x in zip(ps, known) if x is None]
            share = (max(0.0, 1.0 - have) / len(free)) if free else 0.0
            if free and share <= 0:
                share = 1.0 / len(ps)
            probs = [x if x is not None else share for x in known]
            tot = sum(probs)
            prods += [Rule(r.lhs, r.rhs, x / tot) for r, x in zip(ps, probs)]
        #: The rules (in the text's order) without and with their probabilities.
        self.cfg_rules, self.rules = rules, prods
        #: symbol -> the class whose rules define it (a grammar of classes, :func:`grammar_of`; else empty)
        self.owners: dict[str, str] = dict(owners or {})
        self.symbols = {r.lhs for r in prods}
        self.terminals = {t[1] for r in prods for t in r.rhs if not isinstance(t, str)}
        self.parser = EventParser(prods)
        self._cfg: Any = None
        self._pcfg: Any = None

    @property
    def cfg(self) -> Any:
        """The rules as an ``nltk.CFG`` (built on first use: classification does not import nltk)."""
        if self._cfg is None:
            from nltk.grammar import CFG  # noqa: PLC0415

            self._cfg = CFG.fromstring(self.cfg_text)
        return self._cfg

    @property
    def pcfg(self) -> Any:
        """The rules with their probabilities as an ``nltk.PCFG`` (built on first use)."""
        if self._pcfg is None:
            from nltk.grammar import PCFG, Nonterminal, ProbabilisticProduction  # noqa: PLC0415

            def item(x: Any) -> Any:
                return Nonterminal(x) if isinstance(x, str) else x[1]

            self._pcfg = PCFG(self.cfg.start(), [ProbabilisticProduction(Nonterminal(r.lhs), [item(x) for x in r.rhs],
                                                                                prob=r.prob) for r in self.rules])
        return self._pcfg

    @classmethod
    def load(cls, cfg: str | Path | None = None, pcfg: str | Path | None = None) -> "EventGrammar":
        """From a rules file of your own (nltk CFG text; its probabilities from ``pcfg``, else the ``.pcfg``
        beside it when present), or with ``cfg=None`` the shipped classes' rules (:func:`grammar_of`; their
        probabilities from ``pcfg``, else :func:`_probabilities_file`)."""
        if cfg is None:
            return grammar_of(_shipped_classes(), pcfg)
        c = Path(cfg)
        p = Path(pcfg) if pcfg is not None else c.with_suffix(".pcfg")
        try:
            text = c.read_text(encoding="utf-8")
        except OSError as exc:
            raise ValueError(f"{c}: cannot read the event grammar: {exc.strerror or exc}") from None
        return cls(text, _read_probabilities(p), str(c), pcfg_source=str(p) if p.is_file() else None)

    def __repr__(self) -> str:
        return f"EventGrammar({len(self.symbols)} symbols, {len(self.rules)} rules from {self.source or 'text'})"


def _probabilities_file(pcfg: str | Path | None = None) -> Path:
    """Where the rule probabilities come from: ``pcfg``; else ``events.pcfg`` in the user's data folder when
    ``motive learn`` wrote one there (:func:`motive.resources.learned_pcfg`); else the shipped one."""
    from ..resources import learned_pcfg  # noqa: PLC0415

    if pcfg is not None:
        return Path(pcfg)
    mine = learned_pcfg()
    return mine if mine.is_file() else EVENTS_PCFG


def _read_probabilities(p: Path) -> str | None:
    """The text of the probabilities file ``p``, or None when there is none."""
    if not p.is_file():
        return None
    try:
        return p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise _unreadable_probabilities(str(p), exc) from None


_SHIPPED_SET: Any = None


def _shipped_classes() -> Any:
    """The shipped library's classes (read once, and only when asked for)."""
    global _SHIPPED_SET
    if _SHIPPED_SET is None:
        _SHIPPED_SET = load_classes(LIBRARY_DIR)
    return _SHIPPED_SET


class GrammarError(ValueError):
    """A class's symbol or rules that do not make a grammar: the message names the class; ``class_name`` is
    that class and ``key`` the key of its table at fault (``"symbol"`` or ``"rules"``)."""

    def __init__(self, message: str, class_name: str, key: str):
        super().__init__(message)
        self.class_name, self.key = class_name, key


def unemitted(grammar: EventGrammar, emitted: set[str]) -> dict[str, list[str]]:
    """The events the rules of ``grammar`` use that are not in ``emitted`` (what the detectors emit), by the
    class whose rules use them (``""`` for rules no class owns), each class's in rule order."""
    out: dict[str, list[str]] = {}
    for r in grammar.rules:
        for x in r.rhs:
            if not isinstance(x, str) and x[1] not in emitted:
                got = out.setdefault(grammar.owners.get(r.lhs, ""), [])
                if x[1] not in got:
                    got.append(x[1])
    return out


def _rules_of(c: ClassDef) -> list[Rule]:
    """The productions of class ``c``'s ``rules``; a ValueError names the class and the rule at fault."""
    out: list[Rule] = []
    for i, line in enumerate(c.rules):
        try:
            got = read_rules(line)
        except ValueError as exc:
            raise GrammarError(f"class {c.name!r}: rules[{i}] {escape(line)[:80]!r}: {str(exc).splitlines()[0]}",
                               c.name, "rules") from None
        if not got:
            raise GrammarError(f"class {c.name!r}: rules[{i}] is no rule; write SYMBOL -> 'event' ... | OTHER", c.name,
                               "rules")
        out += got
    return out


def grammar_of(classes: Any, pcfg: str | Path | None = None) -> EventGrammar:
    """The event grammar of a set of classes: the rules each class brings, checked.

    Parameters
    ----------
    classes : iterable of ClassDef
        A :class:`~motive.recognition.classes.ClassSet` or any classes.
    pcfg : path, optional
        Rule probabilities (nltk PCFG text); default :func:`_probabilities_file`.

    A symbol a class names, or a rule uses, that none of the classes' rules
    define is taken from the shipped class that defines it (a class set may be
    a part of the shipped library, or an old database whose classes carry no
    rules); one that no class defines is a ``ValueError`` naming the class, with
    the closest symbol suggested. A symbol's rules belong to one class: two
    classes giving rules for the same symbol is a ``ValueError`` naming both.
    """
    own = list(classes)
    owner: dict[str, str] = {}
    rules: list[Rule] = []
    lines: list[str] = []
    used: dict[str, str] = {}  # symbol -> a class that needs it

    def take(c: ClassDef, only_missing: bool) -> None:
        for r in _rules_of(c):
            if owner.get(r.lhs, c.name) != c.name:  # another class gives this symbol's rules
                if only_missing:
                    continue
                raise GrammarError(f"classes {owner[r.lhs]!r} and {c.name!r} both give rules for {r.lhs}; a "
                                   f"symbol's rules belong to one class (the other names it as its symbol, or uses "
                                   f"it in a rule)", c.name, "rules")
            owner[r.lhs] = c.name
            rules.append(r)
            lines.append(_rule_text(r))
            for x in r.rhs:
                if isinstance(x, str):
                    used.setdefault(x, c.name)

    for c in own:
        take(c, False)
        if c.symbol:
            used.setdefault(c.symbol, c.name)
    shipped: dict[str, ClassDef] | None = None
    while True:
        missing = [x for x in used if x not in owner]
        if not missing:
            break
        if shipped is None:
            shipped = {}
            for sc in _shipped_classes():
                for r in _rules_of(sc):
                    shipped.setdefault(r.lhs, sc)
        found = False
        for x in missing:
            sc = shipped.get(x)
            if sc is not None:
                take(sc, True)
                found = True
        if not found:
            x = next(x for x in missing if x not in owner)
            known = sorted(set(owner) | set(shipped))
            who = used[x]
            raise GrammarError(f"class {who!r}: no class's rules define the symbol {x}{did_you_mean(x, known)}; "
                               f"give the class rules = [\"{x} -> 'event' ...\"]", who,
                               "symbol" if any(c.name == who and c.symbol == x for c in own) else "rules")
    names = sorted({c.name for c in own})
    src = f"the rules of {len(names)} classes" if len(names) != 1 else f"the rules of class {names[0]!r}"
    p = _probabilities_file(pcfg)
    key = ("\n".join(lines), str(p), p.stat().st_mtime_ns if p.is_file() else 0)
    hit = _GRAMMARS.get(key)
    if hit is None:
        text = _read_probabilities(p)
        hit = EventGrammar(key[0], text, src, pcfg_source=str(p) if text is not None else None, empty_ok=True,
                           owners=owner)
        if len(_GRAMMARS) > 32:
            _GRAMMARS.clear()
        _GRAMMARS[key] = hit
    return hit


#: Grammars built by :func:`grammar_of`, by their rules and probabilities file.
_GRAMMARS: dict[tuple, EventGrammar] = {}


def _rule_text(r: Rule) -> str:
    """One production in nltk's CFG notation."""
    def item(x: Any) -> str:
        if isinstance(x, str):
            return x
        return f'"{x[1]}"' if "'" in x[1] else f"'{x[1]}'"
    return f"{r.lhs} -> " + " ".join(item(x) for x in r.rhs)


def default_event_grammar() -> EventGrammar:
    """The event grammar of the shipped classes (:func:`grammar_of`)."""
    return grammar_of(_shipped_classes())


# ---------------------------------------------------------------------------
# the recogniser


def _sliced(traj: Trajectory, t0: float, t1: float) -> Trajectory:
    """The samples from ``t0`` to ``t1`` seconds (views, when the times ascend), or ``traj`` itself when
    that is all of them or fewer than two."""
    t = traj.times
    if np.any(t[1:] < t[:-1]):  # not ascending: pick them one by one
        k = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
        if k.sum() < 2 or k.all():
            return traj
        return Trajectory(t[k], traj.joints, traj.local[k], traj.orientations[k], traj.positions[k], traj.body,
                          traj.movement)
    lo = int(np.searchsorted(t, t0 - 1e-9, side="left"))
    hi = int(np.searchsorted(t, t1 + 1e-9, side="right"))
    if hi - lo < 2 or (lo == 0 and hi == t.size):
        return traj
    return Trajectory(t[lo:hi], traj.joints, traj.local[lo:hi], traj.orientations[lo:hi], traj.positions[lo:hi],
                      traj.body, traj.movement)


@dataclass
class _Found:
    """A class's best derivation in one stream: its events, derivation and times."""

    deriv: Derivation | None
    stream: list[Event]
    start: float | None
    end: float | None


def _rival_tables(classes: Any) -> tuple[dict[str, tuple[str, ...]], dict[str, tuple[str, ...]]]:
    """``(suppresses, explains)``: class -> the classes it names in its ``suppresses`` and ``explains``.

    Every name must be a class: one the loaded classes lack is allowed when it
    is a shipped class (the shipped classes name one another, and a class set
    may be a part of them); any other is a misspelling, which would make its
    rule silently do nothing: a :class:`ValueError` naming the class, the key
    and the name, with the closest class suggested.
    """
    loaded = {c.name for c in classes}
    tabs: tuple[dict[str, tuple[str, ...]], dict[str, tuple[str, ...]]] = ({}, {})
    bad: list[tuple[str, str, str]] = []
    shipped: set[str] | None = None
    for c in classes:
        for key, tab in (("suppresses", tabs[0]), ("explains", tabs[1])):
            names = getattr(c, key)
            if not names:
                continue
            tab[c.name] = tuple(names)
            for n in names:
                if n in loaded:
                    continue
                if shipped is None:
                    shipped = {x.name for x in _shipped_classes()}
                if n not in shipped:
                    bad.append((c.name, key, n))
    if bad:
        name, key, n = bad[0]
        more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
        raise ValueError(f"class {name!r}: {key}: {escape(n)!r} is no class"
                         f"{did_you_mean(n, sorted(loaded | (shipped or set())))}{more}")
    return tabs


class Recogniser:
    """Classes, detectors and the event grammar, ready to classify and spot.

    Parameters
    ----------
    classes : ClassSet, a source for :func:`~motive.recognition.classes.load_classes`, or None
        Default: the library (store, else shipped files).
    detectors : DetectorSet, optional
        Default: the shipped ``grammars/detectors.toml``.
    grammar : EventGrammar, optional
        Default: the rules of the classes (:func:`grammar_of`), probabilities from ``events.pcfg``.
    body : Body, optional
        For movements classified without one.
    rate : float
        Sample rate (Hz) for symbolic movements.
    """

    def __init__(self, classes: Any = None, detectors: DetectorSet | None = None, grammar: EventGrammar | None = None,
                 body: Body | None = None, rate: float = RATE, max_samples: int | None = MAX_SAMPLES):
        self.classes = load_classes(classes)
        probs = self.classes.check()
        if probs:
            raise ValueError("; ".join(probs))
        self.detectors = detectors or default_detectors()
        try:
            self.grammar = grammar or grammar_of(self.classes)
        except GrammarError as exc:
            raise GrammarError(f"{self.classes.at(exc.class_name, exc.key)}{exc}", exc.class_name, exc.key) from None
        self.body = body or default_body()
        self.rate = float(rate)
        #: Most samples :meth:`trajectory` takes of a movement (``None``: no limit); more is a SampleLimitError.
        self.max_samples = max_samples
        self.timings = Timings()
        unknown = sorted({c.symbol for c in self.classes if c.symbol and c.symbol not in self.grammar.symbols})
        if unknown:
            raise ValueError(f"classes name grammar symbols the event grammar lacks: {', '.join(unknown)}")
        missing = sorted(self.grammar.terminals - self.detectors.terminals)
        if missing:
            t = missing[0]
            who = sorted(c for c, ts in unemitted(self.grammar, self.detectors.terminals).items() if t in ts and c)
            at = self.classes.at(who[0], "rules") if who else ""
            where = (f"{at}class {who[0]!r}: rules" if at else f"the rules of class {who[0]!r}") if who \
                else self.grammar.source
            more = f" (and {len(missing) - 1} more: {', '.join(missing[1:8])})" if len(missing) > 1 else ""
            raise ValueError(f"{where}: no detector of {self.detectors.source or 'the detectors'} emits {t!r}"
                             f"{did_you_mean(t, sorted(self.detectors.terminals))}{more}")
        #: class -> the classes it wins over when both hold over overlapping times (its ``suppresses``)
        #: and those whose occurrences inside its own are part of it (its ``explains``).
        self.suppresses, self.explains = _rival_tables(self.classes)
        self._depth: dict[str, int] = {}
        for c in self.classes:
            self._depth_of(c.name)
        self._qualified = {(r, c.adverb) for c in self.classes for r in c.refines if c.adverb}
        #: class -> the library's classes that refine it with a manner (``raise_right_hand`` -> its ``_slowly``)
        self._mannered: dict[str, list[str]] = {}
        for c in self.classes:
            for r in (c.refines if c.adverb else ()):
                self._mannered.setdefault(r, []).append(c.name)
        self._needed = {e[:-1] if e[-1] in "+-" else e for e in self.grammar.terminals}
        self._adverbs: dict[tuple[str, str], Any] = {}
        self._joints_of: dict[str, list[str]] = {}
        #: Parses by (symbol, tokens, confidences, least evidence): see :meth:`_occurrences`.
        self._parses: dict[tuple, tuple[Derivation, ...]] = {}
        self._closures: dict[frozenset, frozenset] = {}

    def __repr__(self) -> str:
        return f"Recogniser({len(self.classes)} classes, {len(self.detectors)} detectors)"

    def _is_swing(self, detector: str) -> bool:
        """Whether the detector of that name is a swing detector (events of oscillation)."""
        d = self.detectors.detectors.get(detector)
        return d is not None and d.kind == "swing"

    def _depth_of(self, name: str) -> int:
        d = self._depth.get(name)
        if d is None:
            c = self.classes.classes.get(name)
            d = 1 + max((self._depth_of(r) for r in c.refines), default=0) if c else 1
            self._depth[name] = d
        return d

    # -- input -------------------------------------------------------------------------
    def trajectory(self, x: Any, initial: Pose | None = None, body: Body | None = None) -> Trajectory:
        """The trajectory of a closed movement (sampled at :attr:`rate` plus step boundaries) or ``x`` itself."""
        if isinstance(x, Trajectory):
            return x
        return sample(x, body or self.body, times=self._times_of(x), initial=initial, max_samples=self.max_samples)

    def trajectories(self, xs: Sequence[Any], initials: Sequence[Pose | None], body: Body | None = None) -> list[Trajectory]:
        """:meth:`trajectory` of each (trajectories as they are; the movements sampled together,
        :func:`~motive.kinematics.sample_many`)."""
        body = body or self.body
        out: list[Trajectory | None] = [x if isinstance(x, Trajectory) else None for x in xs]
        ks = [k for k, x in enumerate(xs) if out[k] is None]
        if ks:
            times = [self._times_of(xs[k]) for k in ks]
            for k, t in zip(ks, sample_many([xs[k] for k in ks], body, times, [initials[k] for k in ks],
                                            max_samples=self.max_samples)):
                out[k] = t
        return out  # type: ignore[return-value]

    def _times_of(self, x: Any) -> np.ndarray:
        """The sample times of a closed movement: :attr:`rate` Hz, every step's start and end, and a
        quarter second after the end (the final pose held)."""
        if isinstance(x, SimpleMovement):
            raise ValueError("classify: a simple movement has no joint; apply it to a joint in a super movement")
        if not isinstance(x, SuperMovement):
            raise TypeError(f"classify: expected a SuperMovement or a Trajectory, got {type(x).__name__}")
        if x.is_open:
            raise ValueError("classify: the movement is open (" + ", ".join(x.open_attributes()[:4])
                             + "); use classify_open for always/sometimes/never")
        end = x.end
        count = end * self.rate + 1
        check_sample_count(count, self.max_samples, f"a {end:g} s movement at {self.rate:g} Hz")  # before allocating
        n = max(2, int(math.ceil(end * self.rate)) + 1)
        return np.unique(np.concatenate([np.linspace(0.0, end, n), sample_times(x, 2), [end + 0.25]]))

    def events(self, traj: Trajectory) -> tuple[Features, list[Event]]:
        """The features and the time-ordered event stream of a trajectory.

        A trajectory may start inside a state (a capture's first frame need
        not be where the movement began; a movement may start from a pose
        that holds one): its entry is then assumed, at confidence
        :data:`ASSUMED_ENTRY`. The rule is the same for the sampling of a
        movement and for a capture, so that a movement, its sampled
        trajectory and its own BVH export read the same events (issue 21,
        point 3; the suite's and the library's classes did not change).
        """
        return self.events_many([traj])[0]

    def events_many(self, trajs: Sequence[Trajectory]) -> list[tuple[Features, list[Event]]]:
        """:meth:`events` of several trajectories, their per-sample detector states evaluated together
        (:func:`~motive.recognition.detectors.detect_many`); the same events as one at a time."""
        for t in trajs:  # before anything is worked out on them
            n = len(t.times)
            check_recording_length(n, float(t.times[-1] - t.times[0]) if n else 0.0)
        fs = [Features.from_trajectory(t, None, captured=True) for t in trajs]
        got = detect_many(fs, self.detectors, self._needed, assume_entry=ASSUMED_ENTRY)
        return [(f, sorted((e for v in by.values() for e in v), key=lambda e: e.order)) for f, by in zip(fs, got)]

    # -- parsing -----------------------------------------------------------------------
    def _stream(self, symbol: str, events: list[Event]) -> list[Event]:
        alpha = self.grammar.parser.terminals_of(symbol)
        return [e for e in events if e.token in alpha]

    def _occurrences(self, symbol: str, stream: list[Event], min_evidence: float = HOLD) -> list[Derivation]:
        """Every derivation of ``symbol`` over any span of ``stream`` with at least ``min_evidence``, best first."""
        if not stream:
            return []
        tokens = tuple(e.token for e in stream)
        conf = tuple(e.confidence for e in stream)
        # the parse depends on the tokens and confidences alone (derivations index the stream), so
        # movements whose streams agree share it
        key = (symbol, tokens, conf, min_evidence)
        hit = self._parses.get(key)
        if hit is not None:
            return list(hit)
        if not self.grammar.parser.can_start(symbol, tokens):
            out: list[Derivation] = []
        else:
            chart = self.grammar.parser.chart(tokens, conf, {symbol}, min_evidence)
            out = [c[symbol] for c in chart.values()]
            # the holding derivations first, the one that explains most of the stream (its longest span) first
            out.sort(key=lambda d: (-(d.log_evidence >= math.log(HOLD) - 1e-12), -(d.end - d.start), -d.logp))
        if len(self._parses) >= _PARSE_MEMO:
            self._parses.pop(next(iter(self._parses)))
        self._parses[key] = tuple(out)
        return out

    def _times(self, d: Derivation, stream: list[Event]) -> tuple[float, float]:
        """Start and end (seconds) of an occurrence: its events, and the way out of the states it holds.

        When the derivation does not use the exit of a state it holds (the
        grammar lets a gesture end either way), the exit that follows the
        hold still ends the occurrence: the hand lowered after a raise or a
        wave belongs to it.
        """
        used = d.events() or list(range(d.start, d.end))
        start = min(stream[k].start for k in used)
        end = max(stream[k].end for k in used)
        holds = {stream[k].token: stream[k].end for k in used
                 if stream[k].token == stream[k].detector and not stream[k].token.endswith(("+", "-"))}
        for e in stream[max(used) + 1:]:
            if e.token.endswith("-") and abs(holds.get(e.token[:-1], -1e9) - e.start) < SAME_MOMENT:
                end = max(end, e.end)
        return start, end

    @staticmethod
    def _core_end(d: Derivation, stream: list[Event]) -> float:
        """When the derivation's last state ends, not counting the way out of it (an exit's return to rest)."""
        used = d.events() or list(range(d.start, d.end))
        ends = [stream[k].end for k in used if not stream[k].token.endswith("-")]
        return max(ends) if ends else max(stream[k].start for k in used)

    def _absent(self, symbol: str, stream: list[Event], f: Features) -> tuple[list[str], bool]:
        """What is missing for ``symbol`` to parse, with the detectors' margins, and whether it came close.

        Close: some missing state detector has at most two conditions failing at
        its best sample, by at most 0.1 (body heights or radians), or some
        missing swing detector swung at least half its floor (a symbol's
        alternatives need different detectors: one close one is enough).
        """
        have = {e.token for e in stream}
        out: list[str] = []
        near = False
        for name in sorted({t.rstrip("+-") for t in self.grammar.parser.terminals_of(symbol)}):
            det = self.detectors.detectors.get(name)
            if det is None or any(t in have for t in det.tokens):
                continue
            if det.kind == "state" and det.when is not None:
                o = det.when.outcome(f, "some")
                if o.held:
                    out.append(f"{name}: inside from the start, never entered")
                    continue
                failing = [p for p in o.parts if not p.held] if o.parts else [o]
                near = near or (len(failing) <= 2 and all(p.score >= -0.1 for p in failing))
                why = "; ".join(p.detail for p in failing) if o.parts else o.detail
                out.append(f"{name} never entered: {why}")
            elif det.kind == "swing":
                from .detectors import swing_signal  # noqa: PLC0415

                sig = swing_signal(det, f)
                rng = float(sig.max() - sig.min()) if sig.size else 0.0
                near = near or rng >= 0.5 * det.floor
                out.append(f"{name}: no swing of at least {det.floor:g} (range {rng:.3g})")
            else:
                out.append(f"{name}: never detected")
        return out, near

    def _describe(self, d: Derivation, stream: list[Event], held: bool) -> list[str]:
        ins, dele = d.errors()
        out = [f"missing event {t}" for t in dele]
        out += [f"unexpected {stream[k].token} at {stream[k].start:.2f} s (a fidget)" for k in ins]
        for k in d.events():
            e = stream[k]
            if e.confidence < 0.999:
                out.append(f"weak {e.token} at {e.start:.2f} s ({e.amount:.3g}, confidence {e.confidence:.2f})")
        return out

    # -- classification ------------------------------------------------------------------
    def classify(self, x: Any, initial: Pose | None = None, body: Body | None = None, *, explain: bool = True,
                 near_misses: bool = False, classes: Iterable[str] | None = None) -> Result:
        """Classify a closed movement (applied to ``body`` from ``initial``) or a trajectory (see the module docstring)."""
        t0 = time.perf_counter()
        traj = self.trajectory(x, initial, body)
        t1 = time.perf_counter()
        f, events = self.events(traj)
        t2 = time.perf_counter()
        self.timings.sampling += t1 - t0
        self.timings.events += t2 - t1
        res = self._decide(traj, f, events, explain=explain, near_misses=near_misses, only=classes)
        self.timings.count += 1
        return res

    def classify_trajectory(self, traj: Trajectory, *, explain: bool = True, near_misses: bool = False,
                            classes: Iterable[str] | None = None) -> Result:
        """:meth:`classify` of a sampled or captured trajectory (the same as ``classify(traj)``)."""
        return self.classify(traj, explain=explain, near_misses=near_misses, classes=classes)

    def classify_many(self, movements: Sequence[Any], initial: Any = None, body: Body | None = None, *,
                      explain: bool = False, near_misses: bool = False, classes: Iterable[str] | None = None) -> list[Result]:
        """:meth:`classify` on each movement (``initial``: one pose for all, or one per movement): the same
        results, the detectors' per-sample states evaluated on all the movements at once (:meth:`events_many`)."""
        mvs = list(movements)
        if isinstance(initial, (list, tuple)) and len(initial) == len(mvs) and all(
                p is None or isinstance(p, (Pose, np.ndarray)) for p in initial):
            inits = list(initial)
        else:
            inits = [initial] * len(mvs)
        out: list[Result] = []
        for c0 in range(0, len(mvs), _BATCH):  # in batches, to bound the memory the trajectories take
            t0 = time.perf_counter()
            trajs = self.trajectories(mvs[c0:c0 + _BATCH], inits[c0:c0 + _BATCH], body)
            t1 = time.perf_counter()
            evs = self.events_many(trajs)
            self.timings.sampling += t1 - t0
            self.timings.events += time.perf_counter() - t1
            out += [self._decide(t, f, e, explain=explain, near_misses=near_misses, only=classes)
                    for t, (f, e) in zip(trajs, evs)]
        self.timings.count += len(out)
        return out

    def _found(self, c: ClassDef, events: list[Event], cache: dict, loose: bool = False) -> _Found:
        hit = cache.get(c.symbol)
        if hit is None:
            stream = self._stream(c.symbol, events)
            occ = self._occurrences(c.symbol, stream)
            if not occ and loose:
                # what came closest, for explanations: one error or weak event more than may hold
                occ = self._occurrences(c.symbol, stream, HOLD * 0.25)
            d = occ[0] if occ else None
            st, en = self._times(d, stream) if d is not None else (None, None)
            hit = cache[c.symbol] = _Found(d, stream, st, en)
        return hit

    def _decide(self, traj: Trajectory, f: Features, events: list[Event], *, explain: bool, near_misses: bool,
                only: Iterable[str] | None) -> Result:
        """The classes of the whole input, ranked: the occurrences that stand in :meth:`_settle` (the
        decision :meth:`find` reports as spans), a class's best one giving its match; then the classes
        without a symbol (manners) on what they refine, and the automatic manners."""
        t0 = time.perf_counter()
        names = list(only) if only is not None else list(self.classes.classes)
        on = _Slices(traj, f)
        settled = self._settle(traj, events, names, on)
        memo: dict[str, Match] = {}
        cache: dict[str, _Found] = {}

        def check(name: str) -> Match:
            m = memo.get(name)
            if m is not None:
                return m
            c = self.classes[name]
            failed = [r for r in c.refines if not check(r).held]
            m = Match(name, False, base=name, adverb=c.adverb, depth=self._depth_of(name), failed_refines=failed)
            memo[name] = m
            if failed and not near_misses:
                return m
            prob, ev, ok = 1.0, 1.0, True
            if c.symbol:
                live, gone = settled.of(name)
                # its own report first (the occurrence find gives), then one reported within another class's
                best, m.within = max(live, key=lambda x: (x[1] is None, x[0].probability, x[0].end - x[0].start),
                                     default=(None, None))
                why, stands = None, best is not None
                if best is None and gone:  # the occurrence that went, and why
                    best, why = max(gone, key=lambda g: (g[0].probability, g[0].end - g[0].start))
                if best is None and settled.failed.get(name):  # one whose criteria failed
                    best = max(settled.failed[name], key=lambda o: (o.probability, o.end - o.start))
                if best is None:
                    fd = self._found(c, events, cache, explain or near_misses)
                    ok, prob, ev = False, 0.0, 0.0
                    m.symbol = {"symbol": c.symbol, "found": False, "span": None}
                    if fd.deriv is not None:  # a derivation that did not hold (explanations only)
                        d = fd.deriv
                        m.symbol = {"symbol": c.symbol, "found": False, "span": [d.start, d.end],
                                    "probability": d.probability}
                        if explain or near_misses:
                            m.missing = lambda d=d, fd=fd: self._describe(d, fd.stream, False)
                            prob, ev = d.score, d.evidence
                    if near_misses:  # whether it came close decides the near misses
                        m.missing, m.near = self._absent(c.symbol, fd.stream, f)
                    elif explain and fd.deriv is None:  # only read when the explanation is
                        m.missing = lambda c=c, fd=fd: self._absent(c.symbol, fd.stream, f)[0]
                else:
                    d, stream = best.deriv, best.stream
                    prob, ev = best.probability, d.evidence
                    ok = stands
                    m.symbol = {"symbol": c.symbol, "found": True, "span": [d.start, d.end], "probability": d.probability}
                    # over the whole input: from its first occurrence to its last (of those its best is
                    # one of: its own reports, else those reported within another class's)
                    group = [o for o, w in live if (w is None) == (m.within is None)] if stands else [best]
                    m.start, m.end = min(o.start for o in group), max(o.end for o in group)
                    m.core_end, m.occurrences = max(o.core_end for o in group), len(group)
                    m.specificity, m.swings = best.used, best.swings
                    m.outcomes = list(best.outcomes)
                    if why is not None:
                        if why[0] == "refines":
                            m.failed_refines = [why[1]]
                        else:
                            m.suppressed_by = why[1]
                    if explain or near_misses:
                        m.missing = lambda d=d, stream=stream: self._describe(d, stream, True)
                    if explain:
                        m.symbol["tree"] = d.tree([e.token for e in stream]).pformat(margin=100)
            elif refined := [memo[r] for r in c.refines if memo[r].held]:
                # a refinement without a symbol of its own (a manner): the span of what it refines
                m.start = min(x.start for x in refined if x.start is not None) if any(x.start is not None for x in refined) else None
                m.end = max(x.end for x in refined if x.end is not None) if any(x.end is not None for x in refined) else None
                prob = min(x.probability for x in refined)
                ev = min(x.evidence for x in refined)
            if c.criteria and not c.symbol and (ok or explain or near_misses):
                # a class without a symbol: its criteria on the time of what it refines (all the input without)
                start, end = (m.start, m.end) if m.end is not None else (None, None)

                def outcomes(c: ClassDef = c, start: float | None = start, end: float | None = end) -> list[Outcome]:
                    ff = on(start, end)
                    return [cr.outcome(ff) for cr in c.criteria]

                if ok:
                    s = time.perf_counter()
                    m.outcomes = outcomes()
                    ok = all(o.held for o in m.outcomes)
                    self.timings.criteria += time.perf_counter() - s
                else:  # they cannot change the verdict: evaluated when the explanation is read
                    m.outcomes = outcomes
            m.probability, m.evidence, m.score = prob, ev, prob
            m.held = ok and not failed
            return m

        for n in names:
            check(n)
        # a refinement of a class that does not hold does not hold either
        for n in sorted(names, key=self._depth_of):
            m = memo[n]
            if m.held and any(not memo[r].held for r in self.classes[n].refines if r in memo):
                m.held = False
                m.failed_refines = [r for r in self.classes[n].refines if not memo[r].held]
        # a manner (a speed, no events of its own) of a class that a holding class with swings of its own
        # explains is that class's: the speed is measured on the limb over the whole movement, and the
        # swings are movement of the limb the explained class does not make (a raise in a wave: the waving
        # is quick and long, not the raising); the explainer carries its own manner. (A class explained by
        # one that only adds the other hand, or by the same events, keeps its manner: the reference's
        # "raise hand slowly".)
        explained = _explained(memo, self.explains)
        for n in sorted(names, key=self._depth_of):
            m, c = memo[n], self.classes[n]
            if m.held and c.adverb and not c.symbol:
                by = next((explained[r] for r in c.refines if r in explained), None)
                if by is not None:
                    m.held, m.manner_of = False, by
        # (every class checked, the ones asked for and what they refine, shallow classes first)
        _rank_explainers(memo, self.explains, self.classes, sorted(memo, key=self._depth_of))
        extra = self._qualify(memo, [n for n in names if n not in explained], f) \
            if any(memo[n].held for n in names) else []
        matches = self._ranked([memo[n] for n in names if memo[n].held] + extra)
        misses: list[Match] = []
        if near_misses:
            for n in names:
                m = memo[n]
                if m.held or m.failed_refines:
                    continue
                failing = len([o for o in m.outcomes if not o.held]) + len(m.missing) + (1 if m.suppressed_by else 0) \
                    + (1 if m.manner_of else 0)
                if m.near and 0 < failing <= 2:
                    misses.append(m)
            misses.sort(key=Match.rank_key)
        self.timings.parsing += time.perf_counter() - t0
        return Result(matches, misses, events, float(traj.times[-1] - traj.times[0]) if len(traj.times) else 0.0,
                      settled.spans)

    def _ranked(self, held: list[Match]) -> list[Match]:
        """The holding matches with their probabilities, in the list's order.

        Each reading (a class; a class in a manner, "salute slowly", or a
        library class that adds a manner, ``raise_right_hand_slowly``) gets
        its posterior against the others over its time and against chance
        (:func:`~motive.recognition.posterior.posteriors`). A class's
        probability is then its own reading's, its manners' (a slow salute is
        a salute) and, for a class another is reported within, theirs (a wave
        holds the raise it begins with: :meth:`find` reports the wave); a
        manner's is its own. The list runs by the classes reported on their
        own, most probable first, each followed by what is reported within it,
        each class's manners just before it (the most specific first).
        """
        post = posteriors([m.score for m in held], [m.specificity for m in held], [m.start for m in held],
                          [m.end for m in held])
        names = {m.name for m in held}
        base: list[str] = []  # the class each reading is a manner of, or itself
        for m in held:
            if m.adverb and m.base != m.name:  # an automatic manner of its class
                base.append(m.base)
            elif m.adverb and not self.classes[m.name].symbol:  # a library class that adds a manner
                base.append(next((r for r in self.classes[m.name].refines if r in names), m.name))
            else:
                base.append(m.name)
        # the class each one is reported within (a manner with its class), or its class
        within = {m.name: m.within for m in held if m.within in names}
        top = [within.get(b, within.get(m.name, b)) for m, b in zip(held, base)]
        total = pooled(post, [(m.name, b, t) for m, b, t in zip(held, base, top)])
        for m, b in zip(held, base):
            m.probability = min(1.0, total[m.name])
            if m.within is None and b in within:  # a manner of a class reported within another: there too
                m.within = within[b]
        order = sorted(range(len(held)), key=lambda k: (-round(total[top[k]], 4), top[k], base[k] != top[k],
                                                        -round(total[base[k]], 4), base[k], held[k].rank_key()))
        return [held[k] for k in order]

    def _qualify(self, memo: dict[str, Match], names: list[str], f: Features) -> list[Match]:
        """Speed qualifiers ("slowly", "quickly") of each matching class without an explicit refinement by that adverb.

        A manner is decided once for an occurrence, never two: where a class
        of the library that refines this one with a manner holds (the author's
        definition, ``raise_right_hand_slowly``), no automatic manner is
        added to it; and where both automatic manners hold (a short movement
        at a low peak speed: "quickly" by its duration, "slowly" by its
        speed), the evidence contradicts itself and neither is given.
        """
        extra = []
        for n in names:
            m = memo[n]
            if not m.held or m.adverb or any(x in memo and memo[x].held for x in self._mannered.get(n, ())):
                continue
            joints = self._class_joints(n)
            found = []
            for adv, crit in ADVERBS.items():
                if (n, adv) in self._qualified:
                    continue
                c2 = self._adverbs.get((n, adv))
                if c2 is None:
                    c2 = self._adverbs[(n, adv)] = replace(crit, joints=tuple(joints))
                o = c2.outcome(f)
                if o.held:
                    found.append(Match(f"{n} {adv}", True, m.probability, m.evidence, m.start, m.end, n, adv,
                                       m.depth + 1, [*m.outcomes, o], m.symbol, specificity=m.specificity + 0.5,
                                       within=m.within, occurrences=m.occurrences, score=m.score))
            if len(found) == 1:
                extra.extend(found)
        return extra

    def _class_joints(self, name: str) -> list[str]:
        """The sided limb joints of a class (from its symbol's detectors and criteria, and what it refines)."""
        got = self._joints_of.get(name)
        if got is None:
            got = self._joints_of[name] = self._find_class_joints(name)
        return list(got)

    def _find_class_joints(self, name: str) -> list[str]:
        c = self.classes[name]
        out: set[str] = set()
        stack = [c]
        while stack:
            k = stack.pop()
            out |= {j for j in k.joints(limb=True) if j.startswith(("right_", "left_"))}
            if k.symbol:
                for t in self.grammar.parser.terminals_of(k.symbol):
                    d = self.detectors.detectors.get(t.rstrip("+-"))
                    if d is not None:
                        out |= {j for j in d.joints if j.startswith(("right_", "left_"))}
            stack.extend(self.classes.classes[r] for r in k.refines if r in self.classes.classes)
        body = self.body
        full: set[str] = set()
        for j in out:
            x: str | None = j
            while x is not None and x in body and x.startswith(("right_", "left_")):
                full.add(x)
                x = body.parent(x)
        return sorted(j for j in full if not j.endswith("_hand"))

    # -- spotting -------------------------------------------------------------------------
    def find(self, x: Any, names: Iterable[str] | None = None, *, initial: Pose | None = None,
             body: Body | None = None) -> list[Span]:
        """Every occurrence of every class (or of ``names``) in a recording, in time order.

        Each class's symbol is parsed over every span of its events; the
        occurrences that hold (evidence at least :data:`HOLD`) are taken
        fewest errors first without overlapping one another. The classes
        asked for take part with what they refine and what suppresses them
        (the closure). Then, "over" meaning over half an occurrence's time:

        * a refinement's occurrence holds only over an occurrence of each class it refines;
        * suppression decides as :meth:`classify` does (one rule,
          :func:`_beats`): an occurrence goes when one of a class that
          suppresses it is over it, or staggered with it (one begun while the
          other went on, and going on after it ended: the limb went on from
          one into the other without coming to rest, one movement), and of two
          classes that suppress each other, one over the other, the one whose
          state lasts later stays (a raise that ends with the arm straight
          ahead is a raise, a point held after a raise is a point); an
          occurrence that went suppresses nothing, but its winner takes its
          time (what the winner suppresses goes over the loser's time too),
          and a general class's occurrence goes with a suppressed refinement
          over it (the same events, explained by the suppressor);
        * one occurrence, one report: an occurrence goes when a class asked
          for that refines it or explains it (the class's ``explains``: a raise
          inside a wave is the wave) is over it;
          a refinement that was not asked for takes nothing away.

        Classes without a symbol of their own (adverbs) are not spotted.
        """
        traj = self.trajectory(x, initial, body)
        f, events = self.events(traj)
        want = list(names) if names is not None else [c.name for c in self.classes]
        for n in want:
            if n not in self.classes.classes:
                raise ValueError(f"find: no class {n!r}; known: {', '.join(sorted(self.classes.classes))}")
        return self._settle(traj, events, want, _Slices(traj, f)).spans

    def _settle(self, traj: Trajectory, events: list[Event], want: Iterable[str], on: "_Slices") -> _Settled:
        """The one decision over a recording's occurrences, for :meth:`classify` and :meth:`find` alike.

        The classes ``want`` take part with what they refine and what
        suppresses them (the closure, :meth:`_involved`). Each one's symbol
        is spotted (:meth:`_spot`), its criteria checked on each occurrence's
        own time (``on``: the input's features by stretch), and the rules of
        :meth:`find` decide which occurrences stand (:meth:`_decision`).
        """
        want = list(want)
        involved = self._involved(want)
        occ: list[_Occurrence] = []
        failed: dict[str, list[_Occurrence]] = {}
        cache: dict[str, list[_Occurrence]] = {}
        for n in sorted(involved, key=self._depth_of):
            c = self.classes[n]
            if not c.symbol:
                continue
            got = cache.get(c.symbol)
            if got is None:
                got = cache[c.symbol] = self._spot(c.symbol, events)
            got = [replace(o, name=n) for o in got]
            if c.criteria:
                # the moment criteria, on the stretch the occurrence covers
                t0 = time.perf_counter()
                kept = []
                for o in got:
                    ff = on(o.start, o.end)
                    o = replace(o, outcomes=tuple(cr.outcome(ff) for cr in c.criteria))
                    if all(x.held for x in o.outcomes):
                        kept.append(o)
                    else:
                        failed.setdefault(n, []).append(o)
                got = kept
                self.timings.criteria += time.perf_counter() - t0
            occ += got
        occ, alive, why, spans, within = self._decision(occ, want, {n for n in involved if self.classes[n].symbol})
        return _Settled(occ, alive, why, failed, spans, within)

    def _resolve(self, occ: list["_Occurrence"], want: Iterable[str], spotted: Iterable[str]) -> list[Span]:
        """The spans :meth:`find` reports of the classes ``want`` among the occurrences ``occ`` of the
        classes ``spotted`` (see there; :meth:`_decision` in full)."""
        return self._decision(occ, want, spotted)[3]

    def _decision(self, occ: Sequence["_Occurrence"], want: Iterable[str], spotted: Iterable[str]
                  ) -> tuple[list[_Occurrence], set[int], dict[int, tuple[str, str]], list[Span], dict[int, str]]:
        """The rules of :meth:`find` over the occurrences ``occ`` of the classes ``spotted``: the
        occurrences (a winner's times grown over those it suppressed), the indices of those that stand,
        why each other one went, the spans reported for the classes ``want`` and the standing
        occurrences of those classes reported within another's (-> that class). A pure function of its
        arguments and the class and rival tables."""
        occ = list(occ)
        asked, seen = set(want), set(spotted) | {o.name for o in occ}
        by_name: dict[str, list[int]] = {}
        for i, o in enumerate(occ):
            by_name.setdefault(o.name, []).append(i)
        why: dict[int, tuple[str, str]] = {}

        def over_half(i: int, names: Iterable[str], among: set[int] | None = None) -> list[int]:
            """The occurrences of ``names`` (of ``among``, when given) over half of occurrence ``i``'s time."""
            s = occ[i]
            return [j for n in names for j in by_name.get(n, ()) if j != i and (among is None or j in among)
                    and _overlap(occ[j], s) >= 0.5 * max(1e-9, s.end - s.start)]

        def sharing(i: int, names: Iterable[str], among: set[int]) -> list[int]:
            """The occurrences of ``names`` among ``among`` that share some of occurrence ``i``'s time (those
            that may suppress it: :func:`_beats` decides)."""
            return [j for n in names for j in by_name.get(n, ()) if j != i and j in among and _overlap(occ[j], occ[i]) > 0]

        def over_half_of(i: int, names: Iterable[str], among: set[int]) -> list[int]:
            """The occurrences of ``names`` among ``among`` that occurrence ``i`` covers over half of."""
            s = occ[i]
            return [j for n in names for j in by_name.get(n, ()) if j != i and j in among
                    and _overlap(occ[j], s) >= 0.5 * max(1e-9, occ[j].end - occ[j].start)]

        # a refinement holds only where what it refines holds
        alive = set(range(len(occ)))
        for n in sorted(by_name, key=self._depth_of):
            for i in by_name[n]:
                r = next((r for r in self.classes[n].refines if r in seen and not over_half(i, [r], alive)), None)
                if r is not None:
                    alive.discard(i)
                    why[i] = ("refines", r)
        # suppression, the decision classify makes (_beats): an occurrence that one of a class suppressing
        # it is over, or staggered with, is dropped (over it, for two classes that suppress each other: then
        # the one whose state lasts later stays); a dropped occurrence suppresses nothing
        sup = self.suppresses
        suppressors = {n: [a for a, losers in sup.items() if n in losers] for n in by_name}
        live = sorted(alive)
        pos = {i: k for k, i in enumerate(live)}
        # each one's rivals, the one over most of its time first (then the earliest): the winner it is
        # credited to, whose time grows over it below, does not depend on the order of ``occ``
        rivals = [[pos[j] for j in sorted(sharing(i, suppressors[occ[i].name], alive),
                                          key=lambda j, i=i: (-_overlap(occ[j], occ[i]), occ[j].start, occ[j].end,
                                                              occ[j].name))] for i in live]
        beaten = _suppressed([occ[i] for i in live], sup, rivals)
        lost = {live[k] for k in beaten}
        for k, w in beaten.items():
            why[live[k]] = ("suppressed", occ[live[w]].name)
        alive -= lost
        # the winners explain a loser's events: what a winner's class suppresses goes over the loser's
        # time too (a punch that wins over a boxing guard takes the raise the guard held)
        taken: set[int] = set()
        for i in sorted(lost):
            for w in sharing(i, suppressors[occ[i].name], alive):
                if _beats(occ[w], occ[i], sup):
                    for j in over_half_of(i, sup.get(occ[w].name, ()), alive):
                        if j not in taken:
                            taken.add(j)
                            why[j] = ("suppressed", occ[w].name)
        alive -= taken
        # and a general class's occurrence goes with a suppressed refinement's over most of its time: the
        # refinement read the same events, and the suppressor explains them (a clap's two hands held up
        # in front are neither a both-hands raise nor a one-hand raise)
        gone = lost | taken
        for i in sorted(alive):
            by = over_half(i, [c.name for c in self.classes if occ[i].name in c.refines], gone)
            if by:
                alive.discard(i)
                why[i] = ("suppressed", why.get(by[0], ("suppressed", occ[by[0]].name))[1])
        # a winner's occurrence runs over the time of those it suppressed: the limb went on from one into
        # the other, one movement (a slash's first wind-up, read as a raise, is the slash's)
        # (never into another standing occurrence of its own class: each grows from the times _spot gave;
        # and not over a loser that holds another standing occurrence, over most of that one's time and
        # outside the winner's: its time is then more than one movement, as an arm circle read across a
        # raise, a drink and the start of a wave is)
        first = list(occ)

        def spans_another(i: int, j: int) -> bool:
            return any(m != j and _overlap(first[m], occ[i]) >= 0.5 * max(1e-9, first[m].end - first[m].start)
                       and _overlap(first[m], first[j]) < 0.5 * max(1e-9, first[m].end - first[m].start)
                       for m in alive)

        for k, w in sorted(beaten.items()):
            i, j = live[k], live[w]
            if j in alive and not spans_another(i, j):
                mates = [first[m] for m in by_name[occ[j].name] if m != j and m in alive]
                lo = max([m.end for m in mates if m.end <= first[j].start], default=-math.inf)
                hi = min([m.start for m in mates if m.start >= first[j].end], default=math.inf)
                occ[j] = replace(occ[j], start=min(occ[j].start, max(lo, occ[i].start)),
                                 end=max(occ[j].end, min(hi, occ[i].end)))
        # one occurrence, one report: a class asked for that refines or explains another, over most of its time
        out = []
        under: dict[int, int] = {}
        within: dict[int, str] = {}
        for i in sorted(alive):
            n = occ[i].name
            if n not in asked:
                continue
            over = [c.name for c in self.classes if n in c.refines and c.name in asked]
            over += [a for a, inner in self.explains.items() if n in inner and a in asked]
            by = over_half(i, over, alive)
            if by:
                under[i] = by[0]
            else:
                out.append(i)
        top: dict[int, int] = {}
        for i, j in under.items():  # the report it is in: what it is within may be within another in turn
            seen_: set[int] = {i}
            while j in under and j not in seen_:
                seen_.add(j)
                j = under[j]
            within[i], top[i] = occ[j].name, j
        # each reported occurrence's probability, as classify gives its matches: its posterior against the
        # others over its time and against chance, with those of the occurrences reported within it (the
        # raise a wave begins with)
        standing = out + sorted(under)
        post = posteriors([occ[i].probability for i in standing], [occ[i].used for i in standing],
                          [occ[i].start for i in standing], [occ[i].end for i in standing])
        total = pooled(post, [(i, top[i]) if i in top else (i,) for i in standing])
        spans = [replace(occ[i].span(), probability=min(1.0, total[i])) for i in out]
        return occ, alive, why, sorted(spans, key=lambda s: (s.start, s.end, s.name)), within

    def _involved(self, want: Iterable[str]) -> frozenset[str]:
        """The classes whose occurrences decide those of ``want``: what each refines, and what suppresses
        each (closed under both: a class suppressed in its turn suppresses nothing). Cached per set asked:
        the class tables do not change after construction."""
        key = frozenset(want)
        hit = self._closures.get(key)
        if hit is None:
            hit = self._closures[key] = frozenset(self._closure(key))
        return hit

    def _closure(self, want: Iterable[str]) -> set[str]:
        out, todo = set(), list(want)
        sup = self.suppresses
        while todo:
            n = todo.pop()
            if n in out:
                continue
            out.add(n)
            todo += [r for r in self.classes[n].refines if r in self.classes.classes]
            todo += [a for a, losers in sup.items() if n in losers and a in self.classes.classes]
        return out

    def _spot(self, symbol: str, events: list[Event]) -> list["_Occurrence"]:
        """The occurrences of ``symbol`` in ``events``: holding derivations, fewest errors first, that
        neither skip an exit nor hold a gap, none overlapping another. For a symbol whose derivations
        repeat a cycle (:meth:`~.parser.EventParser.repeats`: steps, swings, jabs, strokes), those that
        abut (the next begun within :data:`SAME_MOMENT` of the last one's end: the limb went on from one
        into the next) are joined into one occurrence: the gesture made again and again without a pause
        is one movement, not one per cycle (its derivations split where a sensor's noise broke the
        cycle's pattern). Joining those up to :data:`MAX_GAP` apart was tried and not kept: it joins
        separate gestures (spotting recall 0.960 to 0.933, the Kinect style suite 0.350 to 0.310)."""
        stream = self._stream(symbol, events)
        if not stream:
            return []
        chosen: list[_Occurrence] = []
        for d in _fewest_errors_first(self._occurrences(symbol, stream), stream):
            if _skips_an_exit(d, stream) or _has_a_gap(d, stream):
                continue
            a, b = self._times(d, stream)
            if any(not (b <= o.start or a >= o.end) for o in chosen):
                continue
            used = d.events()
            chosen.append(_Occurrence(symbol, a, b, self._core_end(d, stream), d.score, d, stream, used=len(used),
                                      swings=sum(self._is_swing(stream[k].detector) for k in used)))
        chosen.sort(key=lambda o: o.start)
        if not self.grammar.parser.repeats(symbol):  # a gesture made once (a drink, a nod): each is its own
            return chosen
        out: list[_Occurrence] = []
        for o in chosen:
            last = out[-1] if out else None
            if last is not None and o.start <= last.end + SAME_MOMENT:
                # one movement: its probability the parts' mean over their time, its derivation the best part's
                wa, wb = max(1e-9, last.end - last.start), max(1e-9, o.end - o.start)
                best = last if last.deriv_probability >= o.deriv_probability else o
                out[-1] = replace(best, start=last.start, end=max(last.end, o.end),
                                  core_end=max(last.core_end, o.core_end),
                                  probability=(last.probability * wa + o.probability * wb) / (wa + wb),
                                  used=last.used + o.used, swings=last.swings + o.swings,
                                  parts=last.parts + o.parts)
            else:
                out.append(o)
        return out

    # -- open movements -----------------------------------------------------------------------
    def classify_open(self, movement: SuperMovement, initial: Pose | None = None, body: Body | None = None, *,
                      members: int = 24, seed: int = 0) -> list[OpenVerdict]:
        """Always / sometimes / never per class, decided on the corner members and ``members`` seeded random ones.

        ``members`` is 0 to :data:`motive.movement.MAX_MEMBERS` (``MovementError`` otherwise, before any work).
        """
        check_member_count(members, "classify_open: members")
        mems = open_members(movement, members, seed)
        counts: dict[str, list[int]] = {n: [] for n in self.classes.classes}
        for i, m in enumerate(mems):
            for n in self.classify(m, initial, body, explain=False).names:
                counts.setdefault(n, []).append(i)
        N = len(mems)
        out = []
        for n, ins in counts.items():
            k = len(ins)
            verdict = "always" if k == N else ("never" if k == 0 else "sometimes")
            inside = set(ins)
            ex_out = next((i for i in range(N) if i not in inside), None)
            out.append(OpenVerdict(n, verdict, k, N, ins[0] if ins else None, ex_out))
        order = {"always": 0, "sometimes": 1, "never": 2}
        out.sort(key=lambda v: (order[v.verdict], -v.members_in, v.name))
        return out


@dataclass(frozen=True)
class _Occurrence:
    """A class's occurrence while :meth:`Recogniser._settle` decides: its times, when its last state ends
    (``core_end``, as :attr:`Match.core_end`), its probability, and the derivation it comes from (with
    the stream the derivation indexes and the class's criteria on its time)."""

    name: str
    start: float
    end: float
    core_end: float
    probability: float
    deriv: Derivation | None = field(default=None, compare=False, repr=False)
    stream: Sequence[Event] = field(default=(), compare=False, repr=False)
    outcomes: tuple[Outcome, ...] = field(default=(), compare=False, repr=False)
    #: The events its derivations use (summed over the parts it joins), how many of them are swings, and
    #: how many derivations it joins (a gesture made again and again, each part its own derivation).
    used: int = field(default=0, compare=False)
    swings: int = field(default=0, compare=False)
    parts: int = field(default=1, compare=False)

    @property
    def deriv_probability(self) -> float:
        """The score of the derivation it keeps (its best part's)."""
        return self.deriv.score if self.deriv is not None else self.probability

    def span(self) -> Span:
        return Span(self.name, self.start, self.end, self.probability)


class _Slices:
    """The features of an input's stretches, each worked out once per classify or find call: ``on(start,
    end)`` from ``start`` to ``end`` seconds (the whole input's ``f`` without times, or when the stretch
    is all of it)."""

    def __init__(self, traj: Trajectory, f: Features):
        self.traj, self.f = traj, f
        self._got: dict[tuple[float, float], Features] = {}

    def __call__(self, start: float | None, end: float | None) -> Features:
        if start is None or end is None:
            return self.f
        ff = self._got.get((start, end))
        if ff is None:
            sl = _sliced(self.traj, start, end)
            ff = self._got[(start, end)] = self.f if sl is self.traj else Features.from_trajectory(sl, None, captured=True)
        return ff


@dataclass
class _Settled:
    """What :meth:`Recogniser._settle` decided: every occurrence of the classes involved, which of them
    stand (``alive``), why each other one went (``why``: index -> ``("refines", CLASS)`` or
    ``("suppressed", CLASS)``), the occurrences whose criteria failed (``failed``: class -> occurrences)
    the spans reported for the classes asked for (one occurrence, one report) and, for each standing
    occurrence not reported, the class it is reported within."""

    occ: list[_Occurrence]
    alive: set[int]
    why: dict[int, tuple[str, str]]
    failed: dict[str, list[_Occurrence]]
    spans: list[Span]
    #: standing occurrence -> the class asked for that refines or explains it over most of its time
    #: (its report is that class's)
    within: dict[int, str] = field(default_factory=dict)

    def of(self, name: str) -> tuple[list[tuple[_Occurrence, str | None]], list[tuple[_Occurrence, tuple[str, str]]]]:
        """The standing occurrences of class ``name`` with the class each is reported within (None: its
        own report), and the dropped ones with why they went."""
        live, gone = [], []
        for i, o in enumerate(self.occ):
            if o.name == name:
                if i in self.alive:
                    live.append((o, self.within.get(i)))
                else:
                    gone.append((o, self.why.get(i, ("suppressed", "?"))))
        return live, gone


def _beats(k: Any, m: Any, sup: dict[str, tuple[str, ...]]) -> bool:
    """Whether ``k`` suppresses ``m`` (each a :class:`Match` or an occurrence: ``name``, ``start``, ``end``,
    ``core_end``, ``probability``): ``k``'s class suppresses ``m``'s and their times overlap.

    ``k`` must cover over half of ``m``'s time, or, when ``m``'s class does not suppress ``k``'s in turn
    (a hard negative over the gesture its events resemble), the two must be staggered: one begun while
    the other was going on and going on after it ended. An occurrence runs from where the limb began to
    move to where it came to rest, so the limb went on from one into the other without coming to rest:
    one movement, the hard negative's (a slash wound up twice, the first stroke stopping short of the
    body, is not a raise and then a slash; a slash whose hand stays ahead after the stroke is not a
    point). A hard negative inside a gesture's time (a hand that goes to the head while still raised at
    the end of a wave) takes it only when it covers over half its time. Of two
    classes that suppress each other (a raise and a point, which one arm passes through on the way to
    the other), the one whose state lasts later (the movement goes on in it), then the more probable,
    wins."""
    if m.name not in sup.get(k.name, ()) or k.start is None:
        return False
    mutual = k.name in sup.get(m.name, ())
    if m.start is not None:
        share = _overlap(k, m)
        if share <= 0:
            return False
        if share < 0.5 * max(1e-9, m.end - m.start):
            # under half: only a class m's does not suppress, one of the two begun while the other went
            # on and going on after it ended (neither holds the other)
            staggered = ((k.start > m.start + SAME_MOMENT and k.end > m.end + SAME_MOMENT)
                         or (k.start < m.start - SAME_MOMENT and k.end < m.end - SAME_MOMENT))
            if mutual or not staggered:
                return False
    if mutual:  # the one the movement goes on in (its state lasts later) wins
        ck = k.core_end if k.core_end is not None else -1.0
        cm = m.core_end if m.core_end is not None else -1.0
        return (round(ck, 3), k.probability, m.name) > (round(cm, 3), m.probability, k.name)
    return True


def _suppressed(items: Sequence[Any], sup: dict[str, tuple[str, ...]],
                rivals: Sequence[Sequence[int]] | None = None) -> dict[int, int]:
    """Which of ``items`` are suppressed, and by which (indices): an item is dropped when an item that
    is not dropped beats it (:func:`_beats`), iterated to a fixed point. ``rivals[i]``: the items that
    may beat item ``i`` (default all)."""
    n = len(items)
    cand = [[j for j in (range(n) if rivals is None else rivals[i]) if j != i and _beats(items[j], items[i], sup)]
            for i in range(n)]
    dropped: dict[int, int] = {}
    for _ in range(n + 1):
        now = {}
        for i in range(n):
            by = next((j for j in cand[i] if j not in dropped), None)
            if by is not None:
                now[i] = by
        if now == dropped:
            break
        dropped = now
    return dropped


def _explaining(memo: dict[str, Match], explains: dict[str, tuple[str, ...]]) -> Iterator[tuple[Match, Match]]:
    """``(explainer, explained)`` for every holding class that explains another holding one over
    overlapping times (the classes' ``explains``), in the table's order."""
    for a, inner in explains.items():
        m = memo.get(a)
        if m is None or not m.held:
            continue
        for b in inner:
            k = memo.get(b)
            if k is not None and k.held and (k.start is None or m.start is None or _overlap(m, k) > 0):
                yield m, k


def _explained(memo: dict[str, Match], explains: dict[str, tuple[str, ...]]) -> dict[str, str]:
    """Holding classes that another holding class explains over overlapping times (the classes' ``explains``) with
    more swings in its derivation -> ``"EXPLAINER, which explains CLASS"`` (the first such explainer in
    the table's order)."""
    out: dict[str, str] = {}
    for m, k in _explaining(memo, explains):
        if k.name not in out and m.swings > k.swings:
            out[k.name] = f"{m.name}, which explains {k.name}"
    return out


def _rank_explainers(memo: dict[str, Match], explains: dict[str, tuple[str, ...]], classes: Any,
                     order: list[str]) -> None:
    """A holding class that explains another holding one over overlapping times (the classes' ``explains``: both
    hands waving explain one hand waving, however many swings that hand made) is at least as specific
    as it plus one, so that it ranks first; a refinement (with ``classes``, over ``order``: shallow classes
    first) ranks above what it refines, by a whole step when it has events of its own (both hands over one)
    and half of one for a manner alone (a speed, no symbol), so that it stays below every class that already
    outranks its base; the two rules raise each other, to a fixed point. In place, on ``memo``'s matches."""
    for _ in range(1 + len(memo)):  # each round only raises; a cycle of explains and refines stops at the cap
        changed = False
        for m, k in _explaining(memo, explains):
            if k.specificity + 1 > m.specificity:
                m.specificity, changed = k.specificity + 1, True
        for n in order:
            c, m = classes[n], memo[n]
            step = 1 if c.symbol else 0.5
            top = max([m.specificity] + [memo[r].specificity + step for r in c.refines if r in memo])
            if top > m.specificity:
                m.specificity, changed = top, True
        if not changed:
            return


def _skips_an_exit(d: Derivation, stream: list[Event]) -> bool:
    """Whether ``d`` tolerates as a fidget the exit (``NAME-``) of a state whose hold (``NAME``) it uses:
    the state it relies on ended inside the occurrence, so its later events belong to another
    gesture (in a long recording, a raise and the swings of the next wave are not one wave)."""
    ins, _ = d.errors()
    if not ins:
        return False
    held = {stream[k].token for k in d.events() if not stream[k].token.endswith(("+", "-"))}
    return any(stream[k].token.endswith("-") and stream[k].token[:-1] in held for k in ins)


#: Seconds within which two events' starts (or ends) are one moment: an exit that follows a hold, the
#: two sides' events of a movement made with both at once.
SAME_MOMENT = 0.05


def _other_side(token: str) -> str:
    """``token`` of the other side's limb (``right_`` and ``left_`` swapped), or ``token``."""
    for a, b in (("right_", "left_"), ("left_", "right_")):
        if token.startswith(a):
            return b + token[len(a):]
    return token


#: Longest stillness (seconds) between the events of one occurrence in a recording: nothing detected,
#: no state held. A gesture's events abut (an exit ends where the limb came to rest, an entry starts
#: where it began to move, a held pose is an event); seconds of nothing between two are two gestures.
MAX_GAP = 1.5


def _has_a_gap(d: Derivation, stream: list[Event], gap: float = MAX_GAP) -> bool:
    """Whether more than ``gap`` seconds pass between the events ``d`` uses with none of them going on."""
    used = sorted(d.events() or range(d.start, d.end), key=lambda k: stream[k].start)
    reach = stream[used[0]].end
    for k in used[1:]:
        if stream[k].start - reach > gap:
            return True
        reach = max(reach, stream[k].end)
    return False


def _fewest_errors_first(occ: list[Derivation], stream: list[Event]) -> list[Derivation]:
    """The holding derivations of ``occ``, those with the fewest tolerated errors (insertions and
    deletions) first, then the longest: in a long recording, one gesture parsed cleanly is a better
    occurrence than two neighbours joined by a derivation that skips the events between them.

    An insertion that is the other side's same event at the same moment as an event the derivation
    uses (both fists come up together, and the punch's rule follows the fist that jabs) is not
    counted: the stream has to interleave the two sides' simultaneous events, so a derivation that
    follows one side steps over the other's, and that is no fidget."""
    hold = [d for d in occ if d.log_evidence >= math.log(HOLD) - 1e-12]

    def errors(d: Derivation) -> int:
        ins, dele = d.errors()
        used = [stream[k] for k in d.events()] if ins else []

        def mirrored(e: Event) -> bool:
            other = _other_side(e.token)
            return other != e.token and any(u.token == other and abs(u.start - e.start) < SAME_MOMENT
                                            and abs(u.end - e.end) < SAME_MOMENT for u in used)

        return len(dele) + sum(1 for k in ins if not mirrored(stream[k]))

    return sorted(hold, key=lambda d: (errors(d), -(d.end - d.start), -d.logp))


def _overlap(a: Any, b: Any) -> float:
    """Seconds two matches, spans or occurrences share (0 when either has no time)."""
    if a.start is None or b.start is None:
        return 0.0
    return max(0.0, min(a.end, b.end) - max(a.start, b.start))  # type: ignore[type-var]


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
    """Corner members (open ranges all low, all high, all middle) then ``count`` seeded random members
    (``count`` from 0 to :data:`motive.movement.MAX_MEMBERS`)."""
    check_member_count(count, "open_members: count")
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


#: This process's recognisers by class source (``None``: the default classes), built once each;
#: the most recent :data:`_CACHE_SIZE` are kept.
_RECOGNISERS: dict[Any, Recogniser] = {}
_CACHE_SIZE = 16


def _files_stamp(classes: Any) -> tuple:
    """``(file, mtime, size)`` of the library files a folder or file source names (empty for others):
    a source edited since its recogniser was built gets a new one."""
    if not isinstance(classes, (str, Path)):
        return ()
    try:
        p = Path(classes)
        if not p.exists():  # a store URL
            return ()
        from ..notation.reader import library_files  # noqa: PLC0415

        return tuple((str(f), st.st_mtime_ns, st.st_size) for f in library_files([p]) for st in [f.stat()])
    except (OSError, ValueError):
        return ()


def default_recogniser() -> Recogniser:
    """A shared :class:`Recogniser` over the default classes, detectors and grammar (built once)."""
    return recogniser_for(None)


def recogniser_for(classes: Any = None) -> Recogniser:
    """The recogniser over ``classes``: ``None`` the default classes, a :class:`Recogniser` itself, a
    source :func:`~motive.recognition.classes.load_classes` reads (a folder, a file, a store URL) built
    once per process and shared (again when a source file or folder has changed since); a source that
    cannot be a key (a ``ClassSet``) is built each time."""
    if isinstance(classes, Recogniser):
        return classes
    try:
        key = None if classes is None else ("source", str(classes) if isinstance(classes, Path) else classes,
                                            _files_stamp(classes))
        hash(key)
    except TypeError:
        return Recogniser(classes)
    rec = _RECOGNISERS.get(key)
    if rec is None:
        if len(_RECOGNISERS) >= _CACHE_SIZE:
            _RECOGNISERS.pop(next(k for k in _RECOGNISERS if k is not None))
        rec = _RECOGNISERS[key] = Recogniser(classes)
    return rec
