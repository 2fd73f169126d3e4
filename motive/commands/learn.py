"""``motive learn``: re-estimate the grammar's rule probabilities from the library's exemplars.

Every exemplar of every class is lexed and parsed with ``grammars/movement.cfg``;
the productions of its parse (the one that contains its class's symbol, when it
has one) are counted, every rule once more (add-one smoothing), and
:func:`nltk.induce_pcfg` turns the counts into probabilities. The result is
written atomically to ``grammars/movement.pcfg`` (or ``--out``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..cli import emit


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("learn", parents=[common], help="re-estimate grammar rule probabilities from the exemplars",
                       description=__doc__.split("\n\n")[1] if __doc__ else None)
    p.add_argument("--db", metavar="URL", default=None, help="library database to read classes and exemplars from")
    p.add_argument("--classes", metavar="PATH", action="append", help="library files or folders instead")
    p.add_argument("--grammar", metavar="CFG", default=None, help="grammar rules (default grammars/movement.cfg)")
    p.add_argument("--out", metavar="PCFG", default=None, help="where to write (default beside the rules, .pcfg)")
    p.add_argument("--dry-run", action="store_true", help="estimate and report, but write nothing")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..recognition.classes import LIBRARY_DIR, load_classes  # noqa: PLC0415
    from ..recognition.grammar import GRAMMAR_DIR, MovementGrammar, learn, write_pcfg  # noqa: PLC0415
    from ..recognition.lexer import lex  # noqa: PLC0415

    cfg = Path(args.grammar) if args.grammar else GRAMMAR_DIR / "movement.cfg"
    out = Path(args.out) if args.out else cfg.with_suffix(".pcfg")
    if args.classes:
        cs = load_classes([Path(p) for p in args.classes])
    elif args.db:
        cs = load_classes(args.db if "://" in args.db else f"sqlite:///{args.db}")
    else:
        cs = load_classes(LIBRARY_DIR)
    g = MovementGrammar.from_files(cfg)
    samples = []
    for c in cs:
        for ex in c.exemplars:
            if ex not in cs.exemplars:
                continue
            mv = cs.exemplars[ex][0]
            terms, _ = g.terminals(lex(mv))
            samples.append((terms, c.symbol))
    new, report = learn(g, samples)
    report.update({"rules": str(cfg), "out": str(out), "written": not args.dry_run})
    if not args.dry_run:
        write_pcfg(new, out, header=f"# Rule probabilities for {cfg.name}, estimated by `motive learn` from "
                                    f"{report['exemplars']} exemplar(s) with add-one smoothing. Do not edit: edit {cfg.name} and re-run.")
    emit(args, report, f"{'estimated' if args.dry_run else 'wrote'} {out}: {report['productions']} rules from "
                       f"{report['exemplars']} exemplars ({report['unparsed']} not parsed)")
    return 0
