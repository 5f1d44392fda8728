"""The rig's settings objects at the edges of what they accept, and frozen once built
(a configuration checked when built must not change afterwards)."""

from __future__ import annotations

import dataclasses

import pytest

from ams.rig.plant import Mismatches
from ams.rig.preset import PresetManoeuvre
from ams.rig.run import RigSettings


def test_substeps_and_encoder_counts_at_their_bounds():
    assert RigSettings(substeps=1024).substeps == 1024
    with pytest.raises(ValueError, match="substeps"):
        RigSettings(substeps=1025)
    assert RigSettings(cpr=2**31).cpr == 2**31
    with pytest.raises(ValueError, match="cpr"):
        RigSettings(cpr=2**31 + 1)


def test_unit_scale_must_be_positive():
    assert Mismatches(unit_scale=(1e-3, 2.0)).unit_scale == (1e-3, 2.0)
    with pytest.raises(ValueError, match="unit_scale"):
        Mismatches(unit_scale=(0.0, 1.0))


@pytest.mark.parametrize(("obj", "name", "value"), [
    (Mismatches(), "stiffness", 1.0), (PresetManoeuvre(), "duration", 1.0),
    (RigSettings(), "rate", 1.0)])
def test_settings_are_frozen(obj, name, value):
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(obj, name, value)
