"""Compiled stage functions: several processes building one new structure at once on an
empty cache directory all succeed and load the same correct library."""

import os
import subprocess
import sys
import time

from ams.core.params import ROOT

CHILD = r"""
import sys, time
import casadi as ca
import numpy as np
from pathlib import Path
from ams.core import stagewise

directory, key, start = Path(sys.argv[1]), sys.argv[2], float(sys.argv[3])
x = ca.SX.sym("x", 40)
expr = x
for k in range(12):  # some thousand operations: a source file of some size
    expr = ca.sin(expr * (1 + k / 100)) + ca.cos(ca.vertcat(expr[1:], expr[:1]))
fn = ca.Function("ams_race", [x], [ca.sum1(expr)])
time.sleep(max(0.0, start - time.time()))  # staggered by 10 ms: writes meet compiles
compiled = stagewise.compile_function(fn, directory=directory, reverse=True, key=key)
point = np.linspace(0.0, 1.0, 40)
assert compiled is not fn, "no C compiler"
assert abs(float(compiled(point)) - float(fn(point))) < 1e-9
print("ok")
"""


def test_concurrent_builds_of_one_new_structure(tmp_path):
    directory = tmp_path / "jit"  # empty: every process finds no library
    key = f"race-{os.getpid()}-{time.time()}"
    start = time.time() + 3.0
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    procs = [subprocess.Popen([sys.executable, "-c", CHILD, str(directory), key,
                               str(start + 0.01 * i)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
             for i in range(3)]  # three processes: each build meets the others' writes
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (out, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0 and out.strip() == "ok", err[-3000:]
    libs = sorted(directory.glob("*.so"))
    assert len(libs) == 1 and libs[0].with_suffix(".c").is_file()
    leftovers = [p.name for p in directory.iterdir() if p.suffix not in (".so", ".c")
                 or p.name.count(".") > 1]
    assert not leftovers, leftovers
