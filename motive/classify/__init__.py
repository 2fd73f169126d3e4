"""Classification of movements (Chapter 4 of the reference).

* :mod:`.criteria` -- orientation, direction, relation, speed and oscillation
  criteria, stored as plain data in the library's class entries;
* :mod:`.features` -- what a movement does to a body at a few sample times;
* :mod:`.lexer` -- a movement as grammar terminals (anatomical names);
* :mod:`.grammar` -- production rules (``grammars/*.cfg``/``*.pcfg``, nltk);
* :mod:`.classes` -- class definitions and where they load from;
* :mod:`.classifier` -- :func:`classify`, :func:`classify_trajectory`, :func:`classify_open`;
  :meth:`Classifier.classify_many` for many movements at once;
* :mod:`.batch` -- the criteria evaluated over groups of movements on stacked arrays.
"""

from .classes import ADVERBS, ClassDef, ClassSet, load_classes
from .classifier import (Classifier, Match, OpenVerdict, Result, classify, classify_open, classify_trajectory,
                         default_classifier)
from .criteria import (AllOf, AnyOf, Criterion, JointAngle, Not, Oscillation, OrientationNear, Relation,
                       SegmentDirection, Speed, criterion_from_dict)
from .features import Features, sample_features
from .grammar import MovementGrammar, default_grammar, learn
from .lexer import Token, anatomical_name, lex

__all__ = [
    "ADVERBS", "ClassDef", "ClassSet", "load_classes",
    "Classifier", "Match", "OpenVerdict", "Result", "classify", "classify_open", "classify_trajectory",
    "default_classifier",
    "AllOf", "AnyOf", "Criterion", "JointAngle", "Not", "Oscillation", "OrientationNear", "Relation",
    "SegmentDirection", "Speed", "criterion_from_dict",
    "Features", "sample_features", "MovementGrammar", "default_grammar", "learn",
    "Token", "anatomical_name", "lex",
]
