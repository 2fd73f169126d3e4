"""motive._lazy.Lazy: a field holding a value, or a function building it on the first read."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

from motive._lazy import Lazy
from motive.recognition import Match
from motive.recognition.criteria import Outcome


@dataclass
class Holder:
    value: Any = Lazy()
    items: Any = Lazy(empty=list)


def test_lazy_builds_once_on_first_read_and_keeps_assignments():
    calls = []
    h = Holder(lambda: calls.append(1) or "built")
    assert calls == []  # nothing built until read
    assert h.value == "built" and h.value == "built" and calls == [1]
    h.value = "set"
    assert h.value == "set"
    assert h.items == [] and Holder(items=lambda: [1, 2]).items == [1, 2]
    assert Holder().value is None and Holder(items=[3]) == Holder(items=[3])
    lazy = Holder(items=lambda: [4])
    assert not Lazy.is_built(lazy, "items") and lazy.items == [4] and Lazy.is_built(lazy, "items")


def test_explanation_fields_keep_their_public_names():
    """Match and Outcome are public dataclasses: their fields are set by keyword, replaced and converted by name."""
    m = Match("a", True, outcomes=lambda: ["built"], missing=["x"])
    assert m.outcomes == ["built"] and m.missing == ["x"]
    assert replace(m, missing=["y"]).missing == ["y"] and Match("b", False).outcomes == []
    d = asdict(Match("c", True, missing=lambda: ["late"]))
    assert d["missing"] == ["late"] and "outcomes" in d and not any(k.startswith("_") for k in d)
    o = Outcome(True, None, detail=lambda: "line")
    assert o.detail == "line" and o.parts == [] and replace(o, detail="other").detail == "other"
