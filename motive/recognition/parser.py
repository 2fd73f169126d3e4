"""A probabilistic, error-tolerant chart parser over event streams.

The event grammar (the rules of the classes' tables in ``library/classes.toml``, probabilities in
``grammars/events.pcfg``) is an nltk PCFG whose terminals are detector events.
:class:`EventParser` finds, for one nonterminal and a sequence of events, the
most probable derivation of every span (a Viterbi chart over dotted rules, in
log space), with two kinds of error (Ivanov and Bobick 2000; Moore and Essa
2002):

* **insertion** -- an event inside a constituent that the rule does not
  expect (a fidget) is skipped at probability ``p_insert`` each;
* **deletion** -- a terminal the rule expects but the stream lacks (a swing too
  small to detect) is assumed at probability ``p_delete`` each; never the
  first symbol of a rule, so every constituent starts on a real event.

Each event's confidence multiplies the probability of the terminal it
matches. A derivation's *probability* is the product of its rule
probabilities, event confidences and error probabilities; its *evidence* is
the product of the last two (1 for a clean parse of sure events), which
decides whether a class holds.

Without errors (``p_insert = p_delete = 0``) and with sure events the best
derivation and its probability equal :class:`nltk.ViterbiParser`'s; the
tests check it.

Cost: ``O(n^2 L |G|)`` for ``n`` events and spans of at most ``L`` events
(``max_span``), so long recordings parse in linear time in ``n``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

__all__ = ["EventParser", "Derivation", "Rule", "read_rules", "P_INSERT", "P_DELETE"]

#: Probability of one unexpected event inside a constituent.
P_INSERT = 0.75
#: Probability of one expected terminal that is missing.
P_DELETE = 0.25

_NEG = -math.inf


@dataclass(frozen=True)
class Rule:
    """One production of the grammar.

    ``rhs`` holds a nonterminal as its name (``str``) and a terminal as
    ``("'", token)``, the parser's own form; ``prob`` is its probability
    (``None`` in a grammar read without probabilities).
    """

    lhs: str
    rhs: tuple
    prob: float | None = None

    def key(self) -> tuple:
        """``(lhs, rhs)``: the production without its probability."""
        return (self.lhs, self.rhs)


# The plain form of nltk's grammar text that the shipped grammars use: one rule a line, ``LHS -> ...``,
# alternatives split by ``|``, terminals quoted, a probability ``[p]`` after each alternative (PCFG).
# Anything else (continued lines, directives, a malformed line) is read by nltk itself (read_rules).
_NT = r"[\w/][\w/^<>-]*+"  # possessive, as nltk reads a nonterminal: as long as it goes
_LINE = re.compile(rf"({_NT})\s*->\s*")
_TOKEN = re.compile(rf"(?:({_NT})|'([^']{{1,200}})'|\"([^\"]{{1,200}})\"|\[(\d*\.?\d+)\]|(\|))\s*")


def _read_plain(text: str, probabilistic: bool) -> list[Rule] | None:
    """The rules of plain grammar text (see :func:`read_rules`), or ``None`` for anything else."""
    out: list[Rule] = []
    sums: dict[str, float] = {}
    for line in text.split("\n"):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        m = _LINE.match(line)
        if m is None or line.endswith("\\"):
            return None
        lhs, pos = m.group(1), m.end()
        alts: list[list] = [[]]
        probs: list[float | None] = [None]
        while pos < len(line):
            t = _TOKEN.match(line, pos)
            if t is None:
                return None
            nt, q1, q2, pr, bar = t.groups()
            if bar is not None:
                alts.append([])
                probs.append(None)
            elif pr is not None:
                if not probabilistic or probs[-1] is not None or float(pr) > 1.0:
                    return None
                probs[-1] = float(pr)
            elif probs[-1] is not None:  # an item after its alternative's probability
                return None
            else:
                alts[-1].append(nt if nt is not None else ("'", q1 if q1 is not None else q2))
            pos = t.end()
        if probabilistic and any(x is None for x in probs):
            return None
        for rhs, pr in zip(alts, probs):
            out.append(Rule(lhs, tuple(rhs), pr))
            sums[lhs] = sums.get(lhs, 0.0) + (pr or 0.0)
    if not out or (probabilistic and not all(0.99 < x < 1.01 for x in sums.values())):  # nltk's PCFG.EPSILON
        return None
    return out


def read_rules(text: str, probabilistic: bool = False) -> list[Rule]:
    """The productions of grammar text in nltk's CFG (or, ``probabilistic``, PCFG) format, in order.

    The plain form (one rule a line, the form of the classes' ``rules`` and
    ``events.pcfg``) is read here, without importing nltk, to the productions
    ``nltk.CFG.fromstring`` / ``nltk.PCFG.fromstring`` give; any other text is
    read by nltk, whose ``ValueError`` names the line at fault.
    """
    plain = _read_plain(text, probabilistic)
    if plain is not None:
        return plain
    from nltk.grammar import CFG, PCFG, Nonterminal  # noqa: PLC0415

    g = (PCFG if probabilistic else CFG).fromstring(text)
    return [Rule(str(p.lhs()), tuple(str(x) if isinstance(x, Nonterminal) else ("'", x) for x in p.rhs()),
                 p.prob() if probabilistic else None) for p in g.productions()]


@dataclass(frozen=True)
class Derivation:
    """The best derivation of a symbol over a span of the event sequence.

    Attributes
    ----------
    symbol : str
    start, end : int
        Half-open span of event indices.
    logp : float
        log probability (rules, confidences, errors).
    log_evidence : float
        log of the confidences and error probabilities alone.
    children : tuple
        ``(kind, value)`` pairs: ``("rule", Derivation)``, ``("event", index)``,
        ``("insert", index)``, ``("delete", terminal)``.
    production : Rule
        The production used.
    """

    symbol: str
    start: int
    end: int
    logp: float
    log_evidence: float
    children: tuple
    production: Any = None

    @property
    def probability(self) -> float:
        """The derivation's probability: rules times confidences times errors."""
        return math.exp(self.logp)

    def rules(self) -> int:
        """How many productions the derivation applies."""
        return 1 + sum(v.rules() for kind, v in self.children if kind == "rule")

    @property
    def score(self) -> float:
        """Evidence times the geometric mean of the rule probabilities: in ``[0, 1]``, comparable between
        derivations of different lengths (what a match reports as its probability)."""
        rules = self.logp - self.log_evidence
        return math.exp(self.log_evidence + rules / max(1, self.rules()))

    @property
    def evidence(self) -> float:
        return math.exp(self.log_evidence)

    def errors(self) -> tuple[list[int], list[str]]:
        """``(inserted event indices, deleted terminals)`` anywhere in the derivation."""
        ins: list[int] = []
        dele: list[str] = []
        for kind, v in self.children:
            if kind == "rule":
                a, b = v.errors()
                ins += a
                dele += b
            elif kind == "insert":
                ins.append(v)
            elif kind == "delete":
                dele.append(v)
        return ins, dele

    def events(self) -> list[int]:
        """Indices of the events the derivation uses (not the inserted ones)."""
        out: list[int] = []
        for kind, v in self.children:
            if kind == "rule":
                out += v.events()
            elif kind == "event":
                out.append(v)
        return out

    def tree(self, tokens: Sequence[str]) -> Any:
        """An ``nltk.Tree``; inserted events appear as ``(INSERTED tok)``, deleted terminals as ``(MISSING tok)``.
        (nltk is imported here, for explanations only.)"""
        from nltk.tree import Tree  # noqa: PLC0415

        kids: list[Any] = []
        for kind, v in self.children:
            if kind == "rule":
                kids.append(v.tree(tokens))
            elif kind == "event":
                kids.append(tokens[v])
            elif kind == "insert":
                kids.append(Tree("INSERTED", [tokens[v]]))
            else:
                kids.append(Tree("MISSING", [v]))
        return Tree(self.symbol, kids)


class EventParser:
    """Viterbi chart parsing with insertions and deletions (see the module docstring).

    Parameters
    ----------
    grammar : sequence of Rule, or nltk.PCFG
        The productions with their probabilities (:func:`read_rules`; an nltk
        PCFG's are taken as they are).
    p_insert, p_delete : float
        Error probabilities (0 turns an error kind off).
    max_span : int
        Longest span, in events.
    """

    def __init__(self, grammar: Any, *, p_insert: float = P_INSERT, p_delete: float = P_DELETE, max_span: int = 40):
        self.l_ins = math.log(p_insert) if p_insert > 0 else None
        self.l_del = math.log(p_delete) if p_delete > 0 else None
        self.max_span = int(max_span)
        if hasattr(grammar, "productions"):  # an nltk PCFG (its nonterminals have a symbol(), terminals are str)
            grammar = [Rule(str(p.lhs()), tuple(str(x) if hasattr(x, "symbol") else ("'", x) for x in p.rhs()), p.prob())
                       for p in grammar.productions()]
        self.prods: list[Rule] = list(grammar)
        self.rhs = [r.rhs for r in self.prods]
        self.lhs = [r.lhs for r in self.prods]
        self.lp = [math.log(r.prob) if r.prob > 0 else _NEG for r in self.prods]
        self._by_lhs: dict[str, list[int]] = {}
        for k, s in enumerate(self.lhs):
            self._by_lhs.setdefault(s, []).append(k)
        # per rule and dot position: the nonterminal wanted there (or None) and the terminal (or None)
        self._nts = [tuple(x if isinstance(x, str) else None for x in r) + (None,) for r in self.rhs]
        self._terms = [tuple(x[1] if not isinstance(x, str) else None for x in r) + (None,) for r in self.rhs]
        self._size = [len(r) for r in self.rhs]
        self.by_first: dict[Any, list[int]] = {}
        for k, r in enumerate(self.rhs):
            self.by_first.setdefault(r[0], []).append(k)
        self._reach: dict[str, frozenset] = {}
        self._repeats: dict[str, bool] = {}
        self._first: dict[str, frozenset | None] = {}
        self._by_first_of: dict[frozenset, dict[Any, list[int]]] = {}
        self._lc: dict[frozenset, frozenset] = {}

    def _terminals_below(self, symbol: str, first_only: bool) -> frozenset:
        """The terminals reached from ``symbol`` through every right-hand side (or only their first symbols)."""
        seen: set[str] = set()
        terms: set[str] = set()
        stack = [symbol]
        while stack:
            s = stack.pop()
            if s in seen:
                continue
            seen.add(s)
            for k in self._by_lhs.get(s, ()):
                for x in self.rhs[k][:1] if first_only else self.rhs[k]:
                    if isinstance(x, str):
                        stack.append(x)
                    else:
                        terms.add(x[1])
        return frozenset(terms)

    def terminals_of(self, symbol: str) -> frozenset:
        """The terminals ``symbol`` can derive (its alphabet)."""
        out = self._reach.get(symbol)
        if out is None:
            out = self._reach[symbol] = self._terminals_below(symbol, first_only=False)
        return out

    def _reachable(self, starts: Iterable[str], first_only: bool = False) -> set[str]:
        """``starts`` and every nonterminal reached from them through the rules (``first_only``: through
        the first symbol of each rule alone, the left corners)."""
        seen: set[str] = set()
        stack = list(starts)
        while stack:
            x = stack.pop()
            if x in seen:
                continue
            seen.add(x)
            stack.extend(y for k in self._by_lhs.get(x, ()) for y in (self.rhs[k][:1] if first_only else self.rhs[k])
                         if isinstance(y, str))
        return seen

    def _below(self, symbol: str) -> set[str]:
        """The nonterminals reached from ``symbol`` through one rule or more (``symbol`` only when recursive)."""
        return self._reachable(y for k in self._by_lhs.get(symbol, ()) for y in self.rhs[k] if isinstance(y, str))

    def repeats(self, symbol: str) -> bool:
        """Whether ``symbol`` derives a cycle made again and again: some nonterminal at or below it is
        recursive (``JABS -> JAB | JAB JABS``), so a derivation can be one cycle or any number of them."""
        out = self._repeats.get(symbol)
        if out is None:
            out = self._repeats[symbol] = any(x in self._below(x) for x in {symbol} | self._below(symbol))
        return out

    def first_terminals(self, symbol: str) -> frozenset | None:
        """The terminals a derivation of ``symbol`` can begin with (every constituent begins on a real event),
        or ``None`` when the grammar has empty rules (then any may)."""
        if symbol not in self._first:
            self._first[symbol] = self._terminals_below(symbol, first_only=True) if all(self.rhs) else None
        return self._first[symbol]

    def _left_corners(self, symbols: frozenset) -> frozenset:
        """``symbols`` and every nonterminal that can begin a derivation of one of them."""
        out = self._lc.get(symbols)
        if out is None:
            seen = self._reachable(symbols, first_only=True)
            if len(self._lc) > 4096:
                self._lc.clear()
            out = self._lc[symbols] = frozenset(seen)
        return out

    def _first_index(self, symbols: frozenset) -> dict[Any, list[int]]:
        """:attr:`by_first` restricted to the rules reachable from ``symbols``."""
        idx = self._by_first_of.get(symbols)
        if idx is None:
            seen = self._reachable(symbols)
            idx = {tok: [k for k in ks if self.lhs[k] in seen] for tok, ks in self.by_first.items()}
            idx = self._by_first_of[symbols] = {tok: ks for tok, ks in idx.items() if ks}
        return idx

    def can_start(self, symbol: str, tokens: Sequence[str]) -> bool:
        """Whether some token can begin a derivation of ``symbol`` (when not, :meth:`chart` finds none)."""
        first = self.first_terminals(symbol)
        return first is None or any(t in first for t in tokens)

    def chart(self, tokens: Sequence[str], confidences: Sequence[float] | None = None,
              symbols: set[str] | None = None, min_evidence: float = 0.0) -> dict[tuple[int, int], dict[str, Derivation]]:
        """Best derivation of every nonterminal over every span ``(i, j)`` with ``j - i <= max_span``.

        ``symbols`` (optional) keeps only those nonterminals in the returned
        chart. ``min_evidence`` prunes partial derivations whose evidence
        (confidences and errors, which only ever fall as a derivation grows)
        is already below it: the result is exact for every derivation at or
        above it, and the parse much faster on long, noisy streams.
        """
        n = len(tokens)
        conf = [1.0] * n if confidences is None else list(confidences)
        lconf = [math.log(max(c, 1e-12)) for c in conf]
        rhs, lhs, lp, by_first = self.rhs, self.lhs, self.lp, self.by_first
        l_ins, l_del = self.l_ins, self.l_del
        # complete[i][j]: {symbol: Derivation}; active[i][j]: {(p, d): (logp, logev, children)}
        complete: list[dict[int, dict[str, Derivation]]] = [dict() for _ in range(n + 1)]
        active: list[dict[int, dict[tuple[int, int], tuple]]] = [dict() for _ in range(n + 1)]
        L = self.max_span

        floor = math.log(min_evidence) - 1e-12 if min_evidence > 0 else _NEG

        if symbols is not None:
            # only the rules the symbols can use: derivations of the others never take part in theirs
            by_first = self._first_index(frozenset(symbols))
        nts, terms, size = self._nts, self._terms, self._size
        prods = self.prods
        ends_at: list[list[int]] = [[] for _ in range(n + 1)]  # ends_at[j]: the i of complete[i][j], descending
        # a deletion can keep a derivation at or above the floor only when some evidence can reach
        # l_del above it (evidence is at most the sum of the confidences' positive logs: 0 for confidences <= 1)
        deleting = l_del is not None and l_del + sum(x for x in lconf if x > 0.0) >= floor
        # top-down filter (with ``symbols``): a rule may start at i only when its symbol can be used there,
        # by a derivation of one of ``symbols`` or by an item that ends at i (all known by then)
        targets = None if symbols is None else self._left_corners(frozenset(symbols))
        pred: list[frozenset | None] = [None] * (n + 1)
        for j in range(1, n + 1):
            for i in range(j - 1, max(-1, j - L - 1), -1):
                ai = active[i]
                if not ai and j != i + 1:
                    continue  # nothing starts at i: no item to extend and no event to seed
                if targets is not None and pred[i] is None:
                    wanted = {nts[p][d] for k in range(max(0, i - L), i) for (p, d) in active[k].get(i, ())}
                    wanted.discard(None)
                    pred[i] = targets | self._left_corners(frozenset(wanted)) if wanted else targets
                ok = pred[i]
                C: dict[str, Derivation] = {}
                act: dict[tuple[int, int], tuple] = {}
                get = act.get
                # 1. extend active items of [i, m) by a constituent or an event over [m, j): only the m
                #    where a constituent ends at j, and j - 1 (an event), in ascending order
                ms = ends_at[j]  # descending, all above i
                cand = ms[::-1] if ms and ms[0] == j - 1 else ms[::-1] + [j - 1]
                for m in cand:
                    items = ai.get(m)
                    if not items:
                        continue
                    right = complete[m].get(j)
                    last = j == m + 1
                    if not right and not last:
                        continue
                    tok = tokens[m] if last else None
                    for (p, d), (a_lp, a_ev, kids) in items.items():
                        # the item's next symbol: a completed constituent m..j, else the event at m
                        if right:
                            want = nts[p][d]
                            if want is not None and want in right:
                                r = right[want]
                                lev = a_ev + r.log_evidence
                                if lev >= floor:
                                    lpv = a_lp + r.logp
                                    old = get((p, d + 1))
                                    if old is None or lpv > old[0]:
                                        act[(p, d + 1)] = (lpv, lev, kids + (("rule", r),))
                                continue
                        if last and terms[p][d] == tok:
                            lev = a_ev + lconf[m]
                            if lev >= floor:
                                lpv = a_lp + lconf[m]
                                old = get((p, d + 1))
                                if old is None or lpv > old[0]:
                                    act[(p, d + 1)] = (lpv, lev, kids + (("event", m),))
                    # insertion: skip the event at m (only inside a constituent, and j == m + 1;
                    # every active item is inside its rule)
                    if l_ins is not None and last:
                        for key, (a_lp, a_ev, kids) in items.items():
                            lev = a_ev + l_ins
                            if lev >= floor:
                                lpv = a_lp + l_ins
                                old = get(key)
                                if old is None or lpv > old[0]:
                                    act[key] = (lpv, lev, kids + (("insert", m),))
                # 2. a single event starts rules over [i, i + 1)
                if j == i + 1:
                    tok = ("'", tokens[i])
                    lc = lconf[i]
                    if lc >= floor:
                        for p in by_first.get(tok, ()):
                            if ok is not None and lhs[p] not in ok:
                                continue
                            lpv = lp[p] + lc
                            old = get((p, 1))
                            if old is None or lpv > old[0]:
                                act[(p, 1)] = (lpv, lc, (("event", i),))
                if not act:
                    continue
                # 3. deletions, completions and unary closure until nothing improves
                changed = True
                rounds = 0
                while changed and rounds < 8:
                    changed = False
                    rounds += 1
                    if deleting:
                        for (p, d), (a_lp, a_ev, kids) in list(act.items()):
                            while d < size[p] and nts[p][d] is None:
                                d += 1
                                a_lp += l_del
                                a_ev += l_del
                                kids = kids + (("delete", terms[p][d - 1]),)
                                if a_ev < floor:
                                    break
                                old = get((p, d))
                                if old is None or a_lp > old[0]:
                                    act[(p, d)] = (a_lp, a_ev, kids)
                    for (p, d), (a_lp, a_ev, kids) in list(act.items()):
                        if d == size[p]:
                            sym = lhs[p]
                            old = C.get(sym)
                            if old is None or a_lp > old.logp:
                                C[sym] = Derivation(sym, i, j, a_lp, a_ev, kids, prods[p])
                                changed = True
                                for q in by_first.get(sym, ()):
                                    if ok is not None and lhs[q] not in ok:
                                        continue
                                    key = (q, 1)
                                    v = (lp[q] + a_lp, a_ev, (("rule", C[sym]),))
                                    o2 = get(key)
                                    if o2 is None or v[0] > o2[0]:
                                        act[key] = v
                if C:
                    complete[i][j] = C
                    ends_at[j].append(i)
                live = {k: v for k, v in act.items() if k[1] < size[k[0]]}
                if live:
                    ai[j] = live
        out: dict[tuple[int, int], dict[str, Derivation]] = {}
        for i in range(n + 1):
            for j, C in complete[i].items():
                keep = C if symbols is None else {s: x for s, x in C.items() if s in symbols}
                if keep:
                    out[(i, j)] = keep
        return out

    def best(self, symbol: str, tokens: Sequence[str], confidences: Sequence[float] | None = None,
             min_evidence: float = 0.0) -> Derivation | None:
        """The most probable derivation of ``symbol`` over the whole sequence (``None`` when there is none)."""
        c = self.chart(tokens, confidences, {symbol}, min_evidence).get((0, len(tokens)), {})
        return c.get(symbol)
