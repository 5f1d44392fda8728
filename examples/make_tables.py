"""Write the load tables of the example machines from their kinematics (see
ams.design.examples for the formulas): ``press_load.csv`` (slider-crank press,
forming-force pulse) and ``pick_and_place_load.csv`` (cycloidal cam law).

Run from the repository root: ``python examples/make_tables.py``.
"""

from pathlib import Path

from ams.design import examples as mex

HERE = Path(__file__).resolve().parent

if __name__ == "__main__":
    mex.write_table(HERE / "press_load.csv", mex.slider_crank_table())
    mex.write_table(HERE / "pick_and_place_load.csv", mex.cam_table())
    print(f"wrote {HERE / 'press_load.csv'} and {HERE / 'pick_and_place_load.csv'}")
