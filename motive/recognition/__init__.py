"""Recognition of movement classes: detectors, events, a probabilistic grammar (Chapter 4 of the reference).

* :mod:`.detectors` -- named detectors (``grammars/detectors.toml``) turn a
  trajectory into timed events;
* :mod:`.parser` -- an error-tolerant Viterbi chart parser of event streams;
* :mod:`.recogniser` -- :class:`Recogniser`: classes as grammar symbols over
  the events, ranked by probability; spotting in long recordings;
* :mod:`.criteria` -- orientation criteria (per sample, with hysteresis):
  the conditions of state detectors and the moment criteria of classes;
* :mod:`.features` -- joint positions and orientations the criteria read;
* :mod:`.classes` -- class definitions and where they load from;
* :mod:`.learning` -- ``motive learn``: the event grammar's rule probabilities
  from the classes' exemplars;
* :mod:`.api` -- :func:`classify` and :func:`find`, also ``motive.classify``
  and ``motive.find``.
"""

from .api import classify, classify_open, classify_trajectory, find
from .classes import ADVERBS, ClassDef, ClassSet, load_classes
from .criteria import (AllOf, AnyOf, Criterion, JointAngle, Not, OrientationNear, Relation, SegmentDirection,
                       Speed, criterion_from_dict)
from .detectors import Detector, DetectorSet, Event, load_detectors
from .features import Features
from .recogniser import (EventGrammar, Match, OpenVerdict, Recogniser, Result, Span, default_event_grammar, grammar_of,
                         default_recogniser)

#: The recogniser under the name the commands and earlier versions use.
Classifier = Recogniser
default_classifier = default_recogniser

__all__ = [
    "classify", "classify_open", "classify_trajectory", "find",
    "ADVERBS", "ClassDef", "ClassSet", "load_classes",
    "AllOf", "AnyOf", "Criterion", "JointAngle", "Not", "OrientationNear", "Relation",
    "SegmentDirection", "Speed", "criterion_from_dict",
    "Detector", "DetectorSet", "Event", "load_detectors", "Features",
    "EventGrammar", "Match", "OpenVerdict", "Recogniser", "Result", "Span", "default_event_grammar", "grammar_of",
    "default_recogniser", "Classifier", "default_classifier",
]
