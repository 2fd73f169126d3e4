"""One way to keep a value that is costly to build until it is read: :class:`Lazy`."""

from __future__ import annotations

from typing import Any, Callable

__all__ = ["Lazy"]


class Lazy:
    """A dataclass field that holds a value, or a zero-argument function that builds it on the first read.

    ``outcomes: Any = Lazy(empty=list)`` in a dataclass (as the field's
    default itself, not inside :func:`dataclasses.field`, so that Python
    names it): the constructor
    (``Match(..., outcomes=[...])``), :func:`dataclasses.replace` and plain
    assignment set it, with a value or a function; reading ``obj.outcomes``
    calls a stored function once and keeps what it returns. Left out, it
    reads as ``empty()`` (or ``None`` without ``empty``). What explanations
    need (the criteria of a failed class, detail lines) is built this way,
    so classifying without explanations formats no text.
    """

    def __init__(self, empty: Callable[[], Any] | None = None):
        self.empty = empty
        self.store = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.store = f"_lazy_{name}"

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return None  # the dataclass default: nothing stored, read as empty()
        v = obj.__dict__.get(self.store)
        if callable(v):
            v = v()
            obj.__dict__[self.store] = v
        return self.empty() if v is None and self.empty is not None else v

    def __set__(self, obj: Any, value: Any) -> None:
        obj.__dict__[self.store] = value

    @staticmethod
    def is_built(obj: Any, name: str) -> bool:
        """Whether ``obj.name`` (a :class:`Lazy` field) holds its value, not a function still to be called."""
        return not callable(obj.__dict__.get(f"_lazy_{name}"))
