"""Rule probabilities of the event grammar, learned from the library's exemplars (``motive learn``).

Every exemplar of every class with a grammar symbol is turned into events
(sampled and detected exactly as :func:`motive.classify` does) and parsed as
its class's symbol; the productions of its best holding derivation are
counted, every rule of the grammar once more (add-one smoothing), and each
left-hand side's counts are normalised into probabilities (what
:func:`nltk.induce_pcfg` computes from the same productions).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nltk.grammar import Nonterminal, ProbabilisticProduction

from .._files import write_text_atomic
from .parser import Derivation
from .recogniser import EventGrammar, Recogniser

__all__ = ["Learned", "learn_event_grammar", "write_event_pcfg"]


@dataclass
class Learned:
    """What :func:`learn_event_grammar` estimated.

    Attributes
    ----------
    productions : list of ProbabilisticProduction
    parsed : list of (class, exemplar)
    unparsed : list of (class, exemplar, reason)
    """

    productions: list[ProbabilisticProduction]
    parsed: list[tuple[str, str]] = field(default_factory=list)
    unparsed: list[tuple[str, str, str]] = field(default_factory=list)

    def text(self, header: str = "") -> str:
        """nltk PCFG text (``LHS -> RHS [p]``), in the grammar's order."""
        lines = [header.rstrip("\n")] if header else []
        for p in self.productions:
            rhs = " ".join(str(x) if isinstance(x, Nonterminal) else repr(x) for x in p.rhs())
            lines.append(f"{p.lhs()} -> {rhs} [{p.prob():.6g}]")
        return "\n".join(lines) + "\n"

    def report(self) -> dict[str, Any]:
        return {"exemplars": len(self.parsed) + len(self.unparsed), "parsed": len(self.parsed),
                "unparsed": [{"class": c, "exemplar": e, "reason": r} for c, e, r in self.unparsed],
                "productions": len(self.productions)}


def _count(d: Derivation, counts: Counter) -> None:
    if d.production is not None:
        counts[d.production.key()] += 1
    for kind, v in d.children:
        if kind == "rule":
            _count(v, counts)


def learn_event_grammar(rec: Recogniser) -> Learned:
    """Estimate the rule probabilities of ``rec``'s event grammar from its classes' exemplars."""
    grammar: EventGrammar = rec.grammar
    counts: Counter = Counter()
    out = Learned([])
    for c in rec.classes:
        if not c.symbol:
            continue
        for ex in c.exemplars:
            got = rec.classes.exemplars.get(ex)
            if got is None:
                out.unparsed.append((c.name, ex, "no closed movement of that name"))
                continue
            mv, pose, body = got
            try:
                traj = rec.trajectory(mv, pose, body)
            except ValueError as exc:
                out.unparsed.append((c.name, ex, str(exc)))
                continue
            _, events = rec.events(traj)
            stream = rec._stream(c.symbol, events)
            occ = rec._occurrences(c.symbol, stream)
            if not occ:
                out.unparsed.append((c.name, ex, f"its events do not parse as {c.symbol}"))
                continue
            _count(occ[0], counts)
            out.parsed.append((c.name, ex))
    by_lhs: dict[Any, list] = {}
    # nltk's productions of the same text, in the same order as the grammar's rules
    for p, r in zip(grammar.cfg.productions(), grammar.cfg_rules, strict=True):
        by_lhs.setdefault(p.lhs(), []).append((p, r))
    prods = []
    for lhs, pr in by_lhs.items():
        ps = [p for p, _ in pr]
        n = [counts[r.key()] + 1 for _, r in pr]
        tot = sum(n)
        prods += [ProbabilisticProduction(p.lhs(), p.rhs(), prob=k / tot) for p, k in zip(ps, n)]
    out.productions = prods
    return out


def write_event_pcfg(learned: Learned, path: str | Path, cfg_name: str = "the classes' rules") -> Path:
    """Write the learned probabilities atomically (temporary file, then rename)."""
    from .._text import count_of  # noqa: PLC0415

    header = (f"# Rule probabilities for {cfg_name}, estimated by `motive learn` from "
              f"{count_of(len(learned.parsed), 'exemplar')} with add-one smoothing. Do not edit: edit {cfg_name} and re-run `motive learn`.")
    return write_text_atomic(Path(path), learned.text(header))
