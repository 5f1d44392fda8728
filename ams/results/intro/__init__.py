"""The model's inputs as the scorecard checks them against the paper: Table 1
(:mod:`~ams.results.intro.table1`) and the OCP settings of Sec. 3.3
(:mod:`~ams.results.intro.ocp_settings`)."""

