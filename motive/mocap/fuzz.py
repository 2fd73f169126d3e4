"""The entry point for fuzzing motive's BVH handling: :func:`fuzz_target`.

A fuzzer (``tests/test_bvh_fuzz.py`` in the suite, ``scripts/fuzz.py`` for
long runs) hands it arbitrary bytes; it runs them through everything a BVH
file meets in motive and checks the result. The contract it checks:

* the only exception that escapes for bad input is
  :class:`~motive.mocap.bvh_types.BVHError`, naming ``name`` and, for
  anything found in the text, the line (and column where there is one);
* what is read (strictly, or leniently when strict reading refuses it) is
  consistent: finite numbers within :data:`~motive.mocap.bvh_types.VALUE_LIMIT`,
  one column per channel, parents before children, unique joint names, a
  frame time within the stated bounds, finite forward
  kinematics, and an exact write/read round trip.

Any other exception, or an :class:`AssertionError` raised here, is a bug.
Time and memory are the caller's to measure (the promise: under 2 s and 1 GB
for an input under 1 MB).
"""

from __future__ import annotations

import warnings

import numpy as np

from .bvh_fk import forward_kinematics
from .bvh_parse import decode_bvh, parse_bvh
from .bvh_types import BVH, MAX_FRAME_TIME, MIN_FRAME_TIME, VALUE_LIMIT, BVHError
from .bvh_write import format_bvh

__all__ = ["fuzz_target", "FUZZ_JOINT_FRAMES"]

#: The forward-kinematics limit the fuzz target uses (``frames * joints``):
#: about 200 MB at most, so one case stays well under 1 GB.
FUZZ_JOINT_FRAMES = 2**20


def _check(cond: bool, what: str) -> None:
    if not cond:
        raise AssertionError(f"fuzz_target: {what}")


def _check_error(err: BVHError, name: str) -> BVHError:
    _check(err.source == name, f"BVHError does not name the file {name!r}: {err}")
    _check(err.line is not None or "joint-frames" in err.message, f"BVHError names no line: {err}")
    return err


def fuzz_target(data: bytes, name: str = "<fuzz>") -> BVH:
    """Read ``data`` as a BVH file the ways motive does and check everything it promises.

    Parameters
    ----------
    data : bytes
        File contents (decoded as :func:`~motive.mocap.bvh_parse.read_bvh` does).
    name : str
        The file name errors must carry.

    Returns
    -------
    BVH
        The strict reading, or the lenient one (``strict=False``) when strict
        reading refused the input, after all checks passed.

    Raises
    ------
    BVHError
        The input is refused (strictly and leniently); ``source == name`` and,
        where the fault is in the text, ``line`` is set.
    AssertionError
        A promise was broken: a bug.
    """
    text = decode_bvh(bytes(data))
    try:
        b = parse_bvh(text, source=name)
    except BVHError as e:
        _check_error(e, name)
        with warnings.catch_warnings():  # what strict reading refuses, lenient reading may take
            warnings.simplefilter("ignore")
            try:
                b = parse_bvh(text, source=name, strict=False)
            except BVHError as e2:
                raise _check_error(e2, name) from None
    _check(b.motion.shape == (b.n_frames, sum(len(j.channels) for j in b.joints)), "motion shape")
    _check(bool(np.all(np.abs(b.motion) <= VALUE_LIMIT)), "motion values out of range")
    _check(all(0 <= j.parent + 1 <= i for i, j in enumerate(b.joints)), "parents")
    _check(len(set(b.names)) == b.n_joints, "joint names not unique")
    _check(MIN_FRAME_TIME <= b.frame_time <= MAX_FRAME_TIME, "frame time out of bounds")
    try:
        g, p = forward_kinematics(b, max_joint_frames=FUZZ_JOINT_FRAMES)
    except BVHError as e:  # the size limit is about the whole file: no line to name
        raise BVHError(e.message, source=name) from None
    _check(bool(np.isfinite(g).all() and np.isfinite(p).all()), "forward kinematics not finite")
    _check(parse_bvh(format_bvh(b), source=name) == b, "write/read round trip differs")
    return b
