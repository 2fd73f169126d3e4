"""``motive learn``: re-estimate the event grammar's rule probabilities from the library's exemplars.

motive learn [--db URL | --classes PATH...] [--grammar CFG] [--out PCFG] [--dry-run] [--json]

Classes and exemplars come from --classes, else the library every command
reads (--db, else $MOTIVE_DB, else the default database; until that exists,
the shipped library files, with a note). Every exemplar of every class is sampled, turned into events and
parsed as its class's grammar symbol (the rules of the classes' tables); the rules of the
parses are counted with add-one smoothing and the probabilities written
atomically to events.pcfg in the user's data folder (on Linux
$XDG_DATA_HOME/motive; or --out), which the recogniser then reads instead of
the shipped one. With no exemplar that parses,
nothing is written. Exemplars that do not parse are named.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..cli import CommandError, emit
from ._dbopts import DB_HELP
from ._source import Source, class_source


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("learn", parents=[common], help="re-estimate grammar rule probabilities from the exemplars",
                       description=__doc__.split("\n\n")[1] if __doc__ else None)
    p.add_argument("--db", metavar="URL", default=None, help=DB_HELP)
    p.add_argument("--classes", metavar="PATH", action="append", help="library files or folders instead")
    p.add_argument("--grammar", metavar="CFG", default=None, help="event grammar rules of your own (nltk CFG text; default: the rules of the classes)")
    p.add_argument("--out", metavar="PCFG", default=None, help="where to write (default: events.pcfg in the user's data folder, which classify "
                        "and find then use; with --grammar, beside those rules)")
    p.add_argument("--dry-run", action="store_true", help="estimate and report, but write nothing")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..recognition.classes import load_classes  # noqa: PLC0415
    from ..recognition.learning import learn_event_grammar, write_event_pcfg  # noqa: PLC0415
    from ..recognition.recogniser import EventGrammar, Recogniser, grammar_of  # noqa: PLC0415

    cfg = Path(args.grammar) if args.grammar else None
    if args.out:
        out = Path(args.out)
    elif cfg is not None:  # the user's own rules: their probabilities beside them
        out = cfg.with_suffix(".pcfg")
    else:  # never into the installed package: the user's data folder, where the recogniser looks first
        from ..resources import learned_pcfg  # noqa: PLC0415

        out = learned_pcfg()
    try:
        if args.classes:
            cs = load_classes([Path(p) for p in args.classes])
        else:  # the library the rule picks (--db, $MOTIVE_DB, the default database, else the shipped files)
            with Source(args.db) as src:
                cs = load_classes(class_source(None, src))
        if cfg is not None:
            grammar = EventGrammar(cfg.read_text(encoding="utf-8"), None, str(cfg))
        else:  # the classes' own rules, without probabilities: learning estimates them afresh
            grammar = EventGrammar(grammar_of(cs).cfg_text, None, "the classes' rules")
        rec = Recogniser(cs, grammar=grammar)
    except (OSError, ValueError) as exc:
        raise CommandError(f"learn: {exc}") from None
    learned = learn_event_grammar(rec)
    report = {**learned.report(), "classes": cs.source or "library", "rules": str(cfg) if cfg else "the classes' rules",
              "out": str(out)}
    lines = [f"  not parsed: {c} exemplar {e}: {r}" for c, e, r in learned.unparsed]
    if not learned.parsed:
        report["written"] = False
        emit(args, report, "\n".join([f"learn: no exemplar parsed ({report['exemplars']} found in {report['classes']}); "
                                      f"{out} left unchanged"] + lines))
        return 1
    report["written"] = not args.dry_run
    if not args.dry_run:
        try:
            if not args.out and not args.grammar:
                out.parent.mkdir(parents=True, exist_ok=True)  # the user's data folder, made on first use
            write_event_pcfg(learned, out, cfg.name if cfg else "the classes' rules")
        except OSError as exc:
            raise CommandError(f"learn: cannot write {out}: {exc.strerror or exc}; nothing written") from None
    head = (f"{'estimated (dry run, nothing written)' if args.dry_run else 'wrote'} {out}: {report['productions']} rules "
            f"from {len(learned.parsed)} of {report['exemplars']} exemplars")
    emit(args, report, "\n".join([head] + lines))
    return 0
