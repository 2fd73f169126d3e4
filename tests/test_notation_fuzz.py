"""Mutated library files: a NotationError naming the file, or a correct result; nothing else (issue 13).

Hypothesis draws the mutations of ``scripts/fuzz.py`` (byte flips,
truncation, deleted, duplicated and swapped lines, huge, tiny and non-finite
numbers, deep nesting, odd strings, inserted bytes) over the shipped library
files; each case is read, sampled, built for the classifier and written back
by the same checks the script runs thousands of times
(``python scripts/fuzz.py --kind library --cases 5000``). Time and memory
limits are measured by the script, not here.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _scripts import load_script


def _load_fuzz():
    return load_script("fuzz", "motive_fuzz_script")


fuzz = _load_fuzz()
LIB = fuzz.Library.load()
NAMES = sorted(LIB.files)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


def _run(data: bytes, workdir: Path) -> str:
    try:
        return fuzz.check_library(data, workdir / "case.toml", LIB)
    except fuzz.Finding as exc:
        pytest.fail(f"{exc}\n--- input ---\n{data.decode('utf-8', 'replace')[:3000]}")


@settings(max_examples=250, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture, HealthCheck.data_too_large])
@given(st.data())
def test_mutated_library_file_is_error_or_result(workdir, data):
    name = data.draw(st.sampled_from(NAMES), label="file")
    mutated, ops = fuzz.mutate(LIB.files[name], lambda lo, hi: data.draw(st.integers(lo, hi)), "library")
    outcome = _run(mutated, workdir)
    assert outcome in ("NotationError", "read", "sample refused", "class refused")


@pytest.mark.parametrize("name", NAMES)
def test_unmutated_library_files_read_sample_and_round_trip(workdir, name):
    assert _run(LIB.files[name], workdir) == "read"


@pytest.mark.parametrize("line", [
    'neck = ' + "[" * 600 + "]" * 600,
    'neck = [{angle = ' + "9" * 400 + ', axis = "x", interp = "linear", duration = 1}]',
    'neck = [{angle = nan, axis = "x", interp = "linear", duration = 1}]',
    'neck = [{angle = 1, axis = [inf, 0, 0], interp = "linear", duration = 1}]',
    'neck = [{angle = 1, axis = "x", interp = [1e308, 1e308, -1e308], duration = 1}]',
    'neck = [{angle = 1, axis = "x", interp = "linear", duration = 5e-324}]',
    'neck = [{angle = 1, axis = "x", interp = {kind = "combined", first = "linear", second = "ease_in", alpha = nan}, duration = 1}]',
    'neck = [{path = {kind = "cone", half_angle = 1e308, turns = 1e308}, interp = "linear", duration = 1}]',
    'neck = [{path = {kind = "waypoints", orientations = [{quat = [0, 0, 0, 0]}]}, interp = "linear", duration = 1}]',
    'neck = [{angle = 1, axis = "x", interp = "linear", duration = 999999, delay = 999999}]',
    'neck = [{angle = 1, axis = "x", interp = "linear", duration = {range = [1e308, -1e308]}}]',
    'neck = [{angle = 1, axis = "x", interp = "linear", duration = {choice = []}}]',
    'right_elbbow = [{angle = 1, axis = "x", interp = "linear", duration = 1}]',
    '"\\u0000" = [{angle = 1, axis = "x", interp = "linear", duration = 1}]',
    'neck = [{angle = 0.9, axis = [0, 250000, -1], interp = [1, 0, 0], duration = 0.75}]',  # found: round trip moved a bit
])
def test_named_bad_values(workdir, line):
    """Values the fuzzer found or the issue names, as fixed cases: each a NotationError naming the file, or a result."""
    assert _run(f"[movement.m]\n{line}\n".encode(), workdir) in ("NotationError", "read", "sample refused")


#: Inputs ``scripts/fuzz.py`` found (issue 23's 2,000-case run, seed 1), as edits of the shipped files.
FOUND = {
    # a body offset 250000 times longer than its neighbours: the body keeps a segment as length and
    # direction and writes their product, which comes back a few units in the last place off
    "body offset of 250000 m round-trips within round-off": ("body.toml", "[0.18, -0.03, 0]", "[0.18, -0.03, 250000]"),
}


@pytest.mark.parametrize("case", sorted(FOUND))
def test_fuzz_findings_are_errors_or_results(workdir, case):
    name, old, new = FOUND[case]
    data = LIB.files[name]
    assert old.encode() in data
    assert _run(data.replace(old.encode(), new.encode(), 1), workdir) in ("NotationError", "read", "sample refused")
