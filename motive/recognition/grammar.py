"""The movement grammar: production rules over the lexer's terminals (nltk).

The rules are plain text in ``grammars/movement.cfg`` (read with
:meth:`nltk.CFG.fromstring`; never ``nltk.data.load``, which nltk 3.10 refuses
outside its data folders). Their probabilities live beside them in
``grammars/movement.pcfg`` (:meth:`nltk.PCFG.fromstring`), estimated from the
library's exemplars by :func:`learn` (``motive learn``); without that file every
alternative of a nonterminal is equally likely.

Parsing
-------
* **Is symbol X in the movement?** One bottom-up chart parse of the
  terminals (:class:`nltk.parse.BottomUpLeftCornerChartParser`) finds every
  complete constituent of every nonterminal over every span; a class with
  ``symbol = X`` holds when some span parses as ``X`` (the rest of the
  movement may be anything: other gestures, noise, rests). Results are cached
  by terminal sequence, so a library of movements with the same shape is
  parsed once.
* **Which parse?** Ambiguous spans are ranked with the PCFG: the tree shown
  is the most probable parse of the widest span (:class:`nltk.ViterbiParser`
  with ``X`` as the start symbol), computed only when an explanation asks for it.

Every parser gets a time budget (``max_time``, seconds; nltk's default is 5 s);
a parse that exceeds it is reported as such, never raised.

Terminals the grammar does not name are mapped by :meth:`MovementGrammar.terminals`:
a single unknown token becomes ``'noise'``; unknown parts of a group are
dropped (a group left with one part becomes that part, with none ``'noise'``).
Coverage is checked with ``grammar.productions(rhs=token)`` before parsing,
so nltk's ``ValueError`` on unknown words never occurs.
"""

from __future__ import annotations

import math
import os
from collections import Counter, OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import nltk
from nltk.grammar import PCFG, Nonterminal, ProbabilisticProduction
from nltk.parse import BottomUpLeftCornerChartParser, ViterbiParser

from .._files import write_text_atomic
from .lexer import Token

__all__ = ["MovementGrammar", "GRAMMAR_DIR", "default_grammar", "learn", "write_pcfg", "Analysis"]

#: The shipped grammars (located by :mod:`motive.resources`: the checkout's or the wheel's).
from ..resources import GRAMMAR_DIR  # noqa: E402
NOISE = "noise"


@dataclass
class Analysis:
    """What one chart parse found: for each nonterminal the spans it covers.

    Attributes
    ----------
    terminals : tuple of str
    spans : dict
        ``symbol -> [(start, end), ...]`` of complete constituents (terminal indices).
    timed_out : bool
    """

    terminals: tuple[str, ...]
    spans: dict[str, list[tuple[int, int]]] = field(default_factory=dict)
    timed_out: bool = False
    chart: object = None

    def has(self, symbol: str) -> bool:
        return bool(self.spans.get(symbol))

    def widest(self, symbol: str) -> tuple[int, int] | None:
        s = self.spans.get(symbol)
        if not s:
            return None
        return max(s, key=lambda ab: (ab[1] - ab[0], -ab[0]))


class _Recogniser:
    """Every complete constituent ``(symbol, span)`` of a CFG without empty productions over a sequence.

    The same constituents a bottom-up chart parse finds (every nonterminal
    ``A`` and span ``[i, j)`` with ``A =>+ w[i:j]``; an exhaustive bottom-up
    parser such as :class:`nltk.parse.BottomUpLeftCornerChartParser` finds
    exactly these), without building nltk edges: a CYK over dotted rules.
    Spans end by end, each end's starts right to left; within a span the
    unary rules are closed over. ``None`` when the time budget runs out.
    """

    def __init__(self, productions: Sequence) -> None:
        self.rhs: list[tuple] = []
        self.lhs: list[object] = []
        self.by_first: dict[object, list[int]] = {}
        for k, p in enumerate(productions):
            self.rhs.append(tuple(p.rhs()))
            self.lhs.append(p.lhs())
            self.by_first.setdefault(p.rhs()[0], []).append(k)

    def __call__(self, w: Sequence[str], max_time: float = math.inf) -> dict[str, list[tuple[int, int]]] | None:
        import time  # noqa: PLC0415

        deadline = time.perf_counter() + max_time
        n = len(w)
        rhs, lhs, by_first = self.rhs, self.lhs, self.by_first
        # complete[i][j]: symbols over [i, j); active[i][j]: (production, matched) with more to match
        complete: list[dict[int, set]] = [dict() for _ in range(n + 1)]
        active: list[dict[int, list]] = [dict() for _ in range(n + 1)]
        found: dict[str, list[tuple[int, int]]] = {}
        for j in range(1, n + 1):
            if time.perf_counter() > deadline:
                return None
            for i in range(j - 1, -1, -1):
                C: set = set()
                act: list = []
                agenda: list = []
                if j == i + 1:
                    C.add(w[i])
                    agenda.append(w[i])
                for m in range(i + 1, j):
                    items = active[i].get(m)
                    if not items:
                        continue
                    right = complete[m].get(j)
                    if not right:
                        continue
                    for p, d in items:
                        if rhs[p][d] in right:
                            if d + 1 == len(rhs[p]):
                                a = lhs[p]
                                if a not in C:
                                    C.add(a)
                                    agenda.append(a)
                            else:
                                act.append((p, d + 1))
                while agenda:
                    x = agenda.pop()
                    for p in by_first.get(x, ()):
                        if len(rhs[p]) == 1:
                            a = lhs[p]
                            if a not in C:
                                C.add(a)
                                agenda.append(a)
                        else:
                            act.append((p, 1))
                if C:
                    complete[i][j] = C
                    for a in C:
                        if isinstance(a, Nonterminal):
                            found.setdefault(str(a), []).append((i, j))
                if act:
                    active[i][j] = list(dict.fromkeys(act))
        return found


class MovementGrammar:
    """A CFG over movement terminals with optional rule probabilities.

    Parameters
    ----------
    cfg_text : str
        nltk CFG text.
    pcfg_text : str, optional
        nltk PCFG text over the same productions; missing productions get
        the uniform share of their left-hand side.
    max_time : float
        Budget per parse, seconds.
    cache_size : int
        Chart analyses kept, by terminal sequence.
    """

    def __init__(self, cfg_text: str, pcfg_text: str | None = None, *, max_time: float = 2.0, cache_size: int = 4096,
                 analysis_root: str | None = "GESTURE"):
        self.cfg_text = cfg_text
        self.cfg = nltk.CFG.fromstring(cfg_text)
        self.max_time = float(max_time)
        self._parser = BottomUpLeftCornerChartParser(self.cfg, max_time=self.max_time)
        # the analysis parser: only what the gestures need (no fillers), so the
        # chart holds no S/ITEMS edges over every span; terminals it lacks cut
        # the input into segments parsed separately
        reach = _reachable(self.cfg, Nonterminal(analysis_root)) if analysis_root else None
        if reach:
            sub = [p for p in self.cfg.productions() if p.lhs() in reach]
            self._sub = nltk.CFG(Nonterminal(analysis_root), sub)
            self._sub_parser = BottomUpLeftCornerChartParser(self._sub, max_time=self.max_time)
            self._sub_terms = {t for p in sub for t in p.rhs() if isinstance(t, str)}
            self._recogniser = _Recogniser(sub) if all(p.rhs() for p in sub) else None
        else:
            self._sub = self._sub_parser = None
            self._sub_terms = set()
            self._recogniser = None
        self._seg_cache: dict[tuple[str, ...], dict] = {}
        self._terms_cache: dict[tuple, tuple] = {}
        self._cache: OrderedDict[tuple[str, ...], Analysis] = OrderedDict()
        self._cache_size = cache_size
        self._known: dict[str, bool] = {}
        self._all_terms = {t for p in self.cfg.productions() for t in p.rhs() if isinstance(t, str)}
        self._viterbi: dict[str, ViterbiParser] = {}
        self._tree_cache: dict[tuple, tuple] = {}
        probs: dict[tuple, float] = {}
        if pcfg_text:
            for p in PCFG.fromstring(pcfg_text).productions():
                probs[(p.lhs(), p.rhs())] = p.prob()
        self.probabilistic = bool(probs)
        by_lhs = Counter(p.lhs() for p in self.cfg.productions())
        prods = []
        for lhs in by_lhs:
            items = self.cfg.productions(lhs=lhs)
            raw = [probs.get((p.lhs(), p.rhs()), 0.0) for p in items]
            total = sum(raw)
            if total <= 0 or any(r <= 0 for r in raw):
                # unseen productions: share what is left (or everything) evenly
                missing = sum(1 for r in raw if r <= 0)
                rest = max(0.0, 1.0 - total)
                fill = (rest / missing) if (missing and rest > 1e-9) else (1.0 / len(items))
                raw = [r if r > 0 else fill for r in raw]
                total = sum(raw)
            for p, r in zip(items, raw):
                prods.append(ProbabilisticProduction(p.lhs(), p.rhs(), prob=r / total))
        self.productions = prods
        self.pcfg = PCFG(self.cfg.start(), prods)
        self.symbols = sorted({str(p.lhs()) for p in self.cfg.productions()})

    # -- construction ------------------------------------------------------------
    @classmethod
    def from_files(cls, cfg_path: str | os.PathLike, pcfg_path: str | os.PathLike | None = None, **kw) -> "MovementGrammar":
        """Read the rules (and, when the file exists, the probabilities) from text files."""
        cfg_text = Path(cfg_path).read_text(encoding="utf-8")
        pcfg_text = None
        if pcfg_path is not None and Path(pcfg_path).exists():
            pcfg_text = Path(pcfg_path).read_text(encoding="utf-8")
        return cls(cfg_text, pcfg_text, **kw)

    # -- terminals ---------------------------------------------------------------
    def knows(self, terminal: str) -> bool:
        """Whether ``terminal`` appears on the right of some production."""
        k = self._known.get(terminal)
        if k is None:
            # productions(rhs=t) indexes the first symbol of a right-hand side only
            k = self._known[terminal] = bool(self.cfg.productions(rhs=terminal)) or terminal in self._all_terms
        return k

    def terminals(self, tokens: Iterable[Token]) -> tuple[tuple[str, ...], list[str]]:
        """``(terminals, unknown)``: the grammar's input for ``tokens`` and the parts it did not know."""
        tokens = tuple(tokens)
        key = tuple((t.text, t.parts) for t in tokens)
        hit = self._terms_cache.get(key)
        if hit is not None:
            return hit[0], list(hit[1])
        terms, unknown = self._terminals(tokens)
        if len(self._terms_cache) > self._cache_size:
            self._terms_cache.clear()
        self._terms_cache[key] = (terms, tuple(unknown))
        return terms, unknown

    def _terminals(self, tokens: Sequence[Token]) -> tuple[tuple[str, ...], list[str]]:
        out: list[str] = []
        unknown: list[str] = []
        for tok in tokens:
            if not tok.parts:
                if self.knows(tok.text):
                    out.append(tok.text)
                else:
                    unknown.append(tok.text)
                    out.append(NOISE)
                continue
            known = [p for p in tok.parts if self.knows(p)]
            unknown.extend(p for p in tok.parts if not self.knows(p))
            if not known:
                out.append(NOISE)
            elif len(known) == 1:
                out.append(known[0])
            else:
                out.extend(("{", *known, "}"))
        # runs of noise say nothing more than one
        squeezed: list[str] = []
        for t in out:
            if t == NOISE and squeezed and squeezed[-1] == NOISE:
                continue
            squeezed.append(t)
        return tuple(squeezed), unknown

    # -- parsing -----------------------------------------------------------------
    def analyse(self, terminals: Sequence[str]) -> Analysis:
        """Chart-parse ``terminals`` (cached); see the module docstring."""
        key = tuple(terminals)
        a = self._cache.get(key)
        if a is not None:
            self._cache.move_to_end(key)
            return a
        a = Analysis(key)
        if key and self._sub_parser is not None:
            # segments between terminals the gestures do not use
            start = 0
            for i in range(len(key) + 1):
                if i == len(key) or key[i] not in self._sub_terms:
                    if i > start:
                        seg = self._segment(key[start:i])
                        if seg is None:
                            a.timed_out = True
                        else:
                            for sym, spans in seg.items():
                                a.spans.setdefault(sym, []).extend((x + start, y + start) for x, y in spans)
                    start = i + 1
        elif key:
            try:
                chart = self._parser.chart_parse(list(key))
                for edge in chart.select(is_complete=True):
                    lhs = edge.lhs()
                    if isinstance(lhs, Nonterminal):
                        a.spans.setdefault(str(lhs), []).append(edge.span())
                a.chart = chart
            except TimeoutError:
                a.timed_out = True
        self._cache[key] = a
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return a

    def _segment(self, seg: tuple[str, ...]) -> dict | None:
        hit = self._seg_cache.get(seg)
        if hit is not None:
            return hit
        out: dict[str, list[tuple[int, int]]] = {}
        if self._recogniser is not None:
            found = self._recogniser(seg, self.max_time)
            if found is None:
                return None
            for sym, spans in found.items():
                out[sym] = spans
        else:
            try:
                chart = self._sub_parser.chart_parse(list(seg))
            except TimeoutError:
                return None
            for edge in chart.select(is_complete=True):
                lhs = edge.lhs()
                if isinstance(lhs, Nonterminal):
                    out.setdefault(str(lhs), []).append(edge.span())
        if len(self._seg_cache) > self._cache_size:
            self._seg_cache.clear()
        self._seg_cache[seg] = out
        return out

    def best_tree(self, symbol: str, terminals: Sequence[str]) -> tuple[nltk.Tree | None, float, tuple[int, int] | None]:
        """The most probable tree of ``symbol`` over its widest span: ``(tree, probability, span)``.

        Uses :class:`nltk.ViterbiParser` with ``symbol`` as the start symbol and
        this grammar's time budget; on a timeout, the first chart tree of the
        span with its probability under the PCFG.
        """
        a = self.analyse(terminals)
        span = a.widest(symbol)
        if span is None:
            return None, 0.0, None
        key = (symbol, a.terminals[span[0]:span[1]])
        hit = self._tree_cache.get(key)
        if hit is not None:
            return hit[0], hit[1], span
        words = list(key[1])
        tree, prob = None, 0.0
        vp = self._viterbi.get(symbol)
        if vp is None:
            vp = self._viterbi[symbol] = ViterbiParser(PCFG(Nonterminal(symbol), self.productions), max_time=self.max_time)
        try:
            for t in vp.parse(words):
                tree, prob = t, float(t.prob())
                break
        except TimeoutError:
            tree = None
        if tree is None and self._sub_parser is not None:
            try:
                chart = self._sub_parser.chart_parse(words)
                for edge in chart.select(is_complete=True, lhs=Nonterminal(symbol), start=0, end=len(words)):
                    for t in chart.trees(edge):
                        tree, prob = t, self.tree_probability(t)
                        break
                    break
            except TimeoutError:
                pass
        self._tree_cache[key] = (tree, prob)
        return tree, prob, span

    def tree_probability(self, tree: nltk.Tree) -> float:
        """Product of the PCFG probabilities of the tree's productions."""
        table = {(p.lhs(), p.rhs()): p.prob() for p in self.productions}
        logp = 0.0
        for p in tree.productions():
            pr = table.get((p.lhs(), p.rhs()), 0.0)
            if pr <= 0:
                return 0.0
            logp += math.log(pr)
        return math.exp(logp)

    def parse_trees(self, symbol: str, terminals: Sequence[str], limit: int = 64) -> list[nltk.Tree]:
        """Up to ``limit`` trees of ``symbol`` spanning all of ``terminals`` (full grammar, any order)."""
        try:
            chart = self._parser.chart_parse(list(terminals))
        except (TimeoutError, ValueError):
            return []
        out = []
        for edge in chart.select(is_complete=True, lhs=Nonterminal(symbol), start=0, end=len(terminals)):
            for t in chart.trees(edge):
                out.append(t)
                if len(out) >= limit:
                    return out
        return out

    def to_pcfg_text(self) -> str:
        """The grammar with its probabilities, one production per line (nltk PCFG text)."""
        lines = []
        start = self.cfg.start()
        order = [start] + [lhs for lhs in dict.fromkeys(p.lhs() for p in self.productions) if lhs != start]
        for lhs in order:
            for p in (q for q in self.productions if q.lhs() == lhs):
                rhs = " ".join(repr(x) if isinstance(x, str) else str(x) for x in p.rhs())
                lines.append(f"{lhs} -> {rhs} [{p.prob():.6g}]")
        return "\n".join(lines) + "\n"


def _reachable(cfg: nltk.CFG, root: Nonterminal) -> set:
    """Nonterminals reachable from ``root`` (empty when ``root`` has no productions)."""
    if not cfg.productions(lhs=root):
        return set()
    seen = {root}
    stack = [root]
    while stack:
        n = stack.pop()
        for p in cfg.productions(lhs=n):
            for x in p.rhs():
                if isinstance(x, Nonterminal) and x not in seen:
                    seen.add(x)
                    stack.append(x)
    return seen


def _normalise_pcfg(productions: list[ProbabilisticProduction]) -> list[ProbabilisticProduction]:
    total: Counter = Counter()
    for p in productions:
        total[p.lhs()] += p.prob()
    return [ProbabilisticProduction(p.lhs(), p.rhs(), prob=p.prob() / total[p.lhs()]) for p in productions]


def learn(grammar: MovementGrammar, samples: Iterable[tuple[Sequence[str], str | None]], *, smoothing: int = 1) -> tuple[MovementGrammar, dict]:
    """Re-estimate rule probabilities from exemplars (nltk :func:`~nltk.induce_pcfg`).

    Parameters
    ----------
    grammar : MovementGrammar
    samples : iterable of ``(terminals, symbol)``
        Each exemplar's terminals and the symbol of its class (``None``: any).
        An exemplar contributes the productions of one parse of the whole
        sequence from ``S``: the first whose tree contains ``symbol`` (else the
        first parse).
    smoothing : int
        Every production of the grammar is counted this many extra times
        (add-one smoothing), so rules no exemplar uses keep a small probability.

    Returns
    -------
    (MovementGrammar, report)
        The grammar with the new probabilities, and counts of what was used.
    """
    prods: list = []
    for _ in range(smoothing):
        prods.extend(grammar.cfg.productions())
    used = skipped = 0
    for terms, symbol in samples:
        trees = grammar.parse_trees(str(grammar.cfg.start()), terms, limit=64)
        if not trees:
            skipped += 1
            continue
        chosen = trees[0]
        if symbol:
            for t in trees:
                if any(st.label() == symbol for st in t.subtrees()):
                    chosen = t
                    break
        prods.extend(chosen.productions())
        used += 1
    pcfg = nltk.induce_pcfg(grammar.cfg.start(), prods)
    text = "\n".join(f"{p.lhs()} -> {' '.join(repr(x) if isinstance(x, str) else str(x) for x in p.rhs())} [{p.prob():.6g}]"
                     for p in pcfg.productions())
    new = MovementGrammar(grammar.cfg_text, text, max_time=grammar.max_time,
                          analysis_root=str(grammar._sub.start()) if grammar._sub is not None else None)
    return new, {"exemplars": used, "unparsed": skipped, "productions": len(new.productions)}


def write_pcfg(grammar: MovementGrammar, path: str | os.PathLike, header: str = "") -> Path:
    """Write the grammar's PCFG text to ``path`` atomically (temporary file, then rename)."""
    path = Path(path)
    text = (header if header.endswith("\n") or not header else header + "\n") + grammar.to_pcfg_text()
    return write_text_atomic(path, text)


_DEFAULT: MovementGrammar | None = None


def default_grammar(directory: str | os.PathLike | None = None) -> MovementGrammar:
    """The shipped grammar (``grammars/movement.cfg`` + ``movement.pcfg``), loaded once."""
    global _DEFAULT
    if directory is not None:
        d = Path(directory)
        return MovementGrammar.from_files(d / "movement.cfg", d / "movement.pcfg")
    if _DEFAULT is None:
        _DEFAULT = MovementGrammar.from_files(GRAMMAR_DIR / "movement.cfg", GRAMMAR_DIR / "movement.pcfg")
    return _DEFAULT
