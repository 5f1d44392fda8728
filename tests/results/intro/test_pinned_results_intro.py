"""The model-input rows (Table 1 and the OCP settings) are the loaded values, in SI units
(the speed tolerance in %)."""

from __future__ import annotations

import pytest

from ams.core.params import default_setup
from ams.ocp import OcpConfig
from ams.results.intro import ocp_settings, table1
from ams.springs.kinds import AdaptiveSpring


def test_ocp_rows_are_the_defaults():
    cfg = OcpConfig()
    rows = ocp_settings.scorecard_values()
    assert rows == ocp_settings.ocp_inputs()
    assert rows["ocp.speed_tolerance"] == pytest.approx(100.0 * cfg.bounds.tolerance)
    assert rows["ocp.speed_tolerance"] == pytest.approx(10.0)  # Sec. 3.3: +-10 %
    assert rows["ocp.intervals"] == float(cfg.n)
    assert rows["design.unit_amplitude"] == AdaptiveSpring().unit_amplitude


def test_table1_rows_are_the_setup():
    s = default_setup()
    rows = table1.scorecard_values()
    assert rows == table1.table1()
    assert rows["table1.crank_length"] == s.linkage.crank_length
    assert rows["table1.load_damping"] == s.load.damping
    assert len(rows) == 14
