"""The computed scorecard equals the committed reference, so that no number moves
without a visible change of ``data/scorecard_reference.json`` in the same commit."""

import dataclasses
import json

import pytest

from ams.repro import reference as scorecard_reference
from ams.repro import scorecard


@pytest.mark.results
def test_scorecard_matches_the_committed_reference():
    rows = scorecard.scorecard()
    diff = scorecard_reference.differences(rows, scorecard_reference.load_reference())
    assert not diff, (
        "the scorecard moved:\n  " + "\n  ".join(diff) + "\nIf intended, run `python -m ams "
        "scorecard --update-reference` and commit data/scorecard_reference.json with it.")


def test_reference_comparison_catches_a_changed_number(tmp_path):
    row = scorecard.Row("a.x", "", 1.0, 2.5, "N m", "", "", "ok", "paper", "result")
    timing = dataclasses.replace(row, id="a.solve_seconds", ours=0.2)
    path = tmp_path / "ref.json"
    scorecard_reference.write_reference([row, timing], path)
    ref = scorecard_reference.load_reference(path)
    assert ref == {"a.x": 2.5} and json.loads(path.read_text())["rows"] == ref
    assert scorecard_reference.differences([row, dataclasses.replace(timing, ours=9.0)],
                                           ref) == []
    moved = dataclasses.replace(row, ours=2.5 * (1 + 1e-9))
    assert scorecard_reference.differences([moved], ref) == [
        f"a.x: ours = {moved.ours!r}, reference = 2.5"]
    assert "new row" in scorecard_reference.differences(
        [row, dataclasses.replace(row, id="a.y")], ref)[0]
    assert "no longer" in scorecard_reference.differences([], ref)[0]


def test_every_timing_row_is_left_out_of_the_reference(tmp_path):
    """Rows whose id ends in ``seconds`` are timings, ``design.seconds`` as much as
    ``fem.nonlinear_solve_seconds``: neither written nor compared."""
    assert all(scorecard_reference.is_timing(rid) for rid in
               ("design.seconds", "fem.nonlinear_solve_seconds", "a.solve_seconds"))
    assert not scorecard_reference.is_timing("design.rms")
    row = scorecard.Row("a.x", "", 1.0, 2.5, "N m", "", "", "ok", "paper", "result")
    timing = dataclasses.replace(row, id="design.seconds", ours=21.3)
    path = tmp_path / "ref.json"
    scorecard_reference.write_reference([row, timing], path)
    assert scorecard_reference.load_reference(path) == {"a.x": 2.5}
    # an older reference that still holds the timing: not a difference either way
    old = {"a.x": 2.5, "design.seconds": 20.0}
    assert scorecard_reference.differences([row, timing], old) == []
    assert scorecard_reference.differences([row], old) == []
