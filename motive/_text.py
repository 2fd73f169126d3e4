"""Values quoted in messages."""

from __future__ import annotations

__all__ = ["brief"]


def brief(value: object, limit: int = 80) -> str:
    """``repr(value)`` cut to ``limit`` characters: a message never echoes a whole large or deeply nested value.

    >>> brief(list(range(100)), 20)
    '[0, 1, 2, 3, 4 ...>'
    """
    try:
        text = repr(value)
    except (RecursionError, ValueError):  # nested too deep to print, or an integer too long to print
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 5] + " ...>"
