"""The user's boundary refuses, with the physical reason, what would crash, hang or give
a meaningless answer (each case crashed, hung or answered silently before): bad CLI
values, files that are not UTF-8 or carry a byte-order mark, empty or NaN or
non-periodic tables, sampling below the Nyquist rate, swapped B-H columns, unbounded
counts, wrong-length designs, duplicate sweep points, output folders under a file, and
worker processes that outlive a killed parent."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings

import numpy as np
import pytest
from tiny_machine import machine_text, write_machine

from ams.__main__ import main
from ams.core import files, limits
from ams.core import loads as mech
from ams.core.params import ROOT
from ams.design.machine import MachineFileError, load_machine
from ams.fem import materials
from ams.ocp import OcpConfig
from ams.springs.kinds import AdaptiveSpring, NoSpring, SineSpring

MACHINE = machine_text()


def _machine(tmp_path, text: str = MACHINE, torque=None):
    return write_machine(tmp_path, text, torque)


# ------------------------------------------------------------------ files
def test_a_byte_order_mark_is_accepted_and_non_utf8_is_named(tmp_path):
    path = _machine(tmp_path)
    plain = load_machine(path)
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    csv = tmp_path / "tiny.csv"
    csv.write_bytes(b"\xef\xbb\xbf" + csv.read_bytes())
    assert load_machine(path).setup == plain.setup  # a spreadsheet's BOM: same machine
    path.write_bytes(path.read_bytes().replace(b"tiny\"", b"t\xe9st\""))  # Latin-1
    with pytest.raises(MachineFileError, match=r"tiny.toml.*not UTF-8.*byte"):
        load_machine(path)
    _machine(tmp_path)
    csv.write_bytes(csv.read_bytes() + b"# \xff\n")
    with pytest.raises(MachineFileError, match=r"tiny.csv.*not UTF-8"):
        load_machine(path)


def test_the_design_cli_exits_2_naming_the_file(tmp_path, capsys):
    path = _machine(tmp_path)
    path.write_bytes(b"\xff\xfe" + path.read_bytes())
    assert main(["design", str(path), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    assert "tiny.toml" in capsys.readouterr().err


@pytest.mark.parametrize("change, match", [
    (lambda t: "mechanism = 5\n" + t.replace(
        '[mechanism]\nkind = "table"\ntable = "tiny.csv"\nharmonics = 4\n', ""),
     r"mechanism = 5: expected a section"),
    (lambda t: t.replace("revolutions = 1.0", "revolutions = 1e6"), r"horizon N"),
    (lambda t: t.replace("sample_time = 0.01", "sample_time = 0.04").replace(
        "rpm = [60.0]", "rpm = [600.0]"), r"Nyquist"),
])
def test_malformed_machine_files_are_refused_before_any_work(tmp_path, change, match, capsys):
    path = _machine(tmp_path, change(MACHINE))
    with pytest.raises(MachineFileError, match=match):
        load_machine(path)
    assert main(["design", str(path), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    assert not (tmp_path / "r").exists()


def test_empty_nan_and_non_periodic_tables_are_named(tmp_path):
    path = _machine(tmp_path)
    (tmp_path / "tiny.csv").write_text("")
    with pytest.raises(MachineFileError, match="tiny.csv.*empty"):
        load_machine(path)
    (tmp_path / "tiny.csv").write_text("angle,inertia,torque,damping\n")
    with pytest.raises(MachineFileError, match="tiny.csv: no rows"):
        load_machine(path)
    torque = 0.05 * np.sin(mech.grid(32))
    torque[7] = np.nan
    _machine(tmp_path, torque=torque)
    with pytest.raises(MachineFileError, match=r"row 8 below the header \(line 9\)"):
        load_machine(path)
    _machine(tmp_path, torque=np.linspace(0.0, 1.0, 32))  # a ramp: not periodic
    with pytest.raises(MachineFileError, match=r"tiny.csv: table torque.*misses row (0|31) .*"
                                                r"not periodic"):
        load_machine(path)


def test_the_table_rules_are_the_library_s():
    th = mech.grid(64)
    with pytest.raises(ValueError, match=r"row 63 .*\d+ % of the column's range"):
        mech.TableLoad(tuple(0.1 + 0 * th), tuple(th), tuple(0 * th), 8)
    bad = 0.1 + 0 * th
    bad[5] = np.inf
    with pytest.raises(ValueError, match=r"inertia.*row 5 \(angle 0.4909 rad\)"):
        mech.TableLoad(tuple(bad), tuple(0 * th), tuple(0 * th), 8)
    # a trigonometric polynomial within the harmonics passes
    mech.TableLoad(tuple(1 + 0.3 * np.cos(2 * th)), tuple(np.sin(5 * th)), tuple(0 * th), 8)


def test_b_h_curves_outside_physics_are_refused(tmp_path):
    curve = materials.load_bh_curve()
    with pytest.raises(ValueError, match=r"polarisation.*columns are swapped"):
        materials.BHCurve("swapped", curve.h, curve.b)
    src = materials.MATERIALS / "m19_bh.csv"
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + src.read_bytes())
    assert materials.load_bh_curve(bom).b == curve.b
    bom.write_bytes(src.read_bytes() + b"# \xe9\n")
    with pytest.raises(ValueError, match=r"bom.csv.*not UTF-8"):
        materials.load_bh_curve(bom)


# ---------------------------------------------------------- sampling, bounds
def test_sampling_below_nyquist_is_refused_and_coarse_sampling_warned():
    with pytest.raises(ValueError,
                       match=r"rpm = 600 \(RPM\) gives 2.5 samples per revolution.*Nyquist"):
        OcpConfig(sample_time=0.04)  # 600 RPM: the issue's -83 % RMS case
    with pytest.warns(RuntimeWarning, match=r"8.33 per period of the spring order 2"):
        OcpConfig(sample_time=0.006)
    with pytest.raises(ValueError, match="spring order 10"):
        OcpConfig(sample_time=0.006, spring=SineSpring(order=10))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        OcpConfig()  # the paper's 0.5 ms: 100 samples per period
        OcpConfig(sample_time=0.04, spring=NoSpring(), revolutions=1.0)  # nothing to alias
    assert limits.samples_per_period(600.0, 5e-4, 2) == pytest.approx(100.0)


def test_counts_and_amplitudes_are_bounded():
    with pytest.raises(ValueError, match=r"starts = 1000000 is above the bound 1000"):
        OcpConfig(starts=10**6)
    with pytest.raises(ValueError, match=r"unit_amplitude.*at most 100000"):
        AdaptiveSpring(unit_amplitude=1e9)
    th = mech.grid(limits.MAX_TABLE_ROWS + 2)
    with pytest.raises(ValueError, match=r"table samples = 100002 is above the bound"):
        mech.TableLoad(tuple(0 * th), tuple(0 * th), tuple(0 * th), 4)
    with pytest.warns(RuntimeWarning, match="cores"):
        assert files.worker_count("--jobs", 1000) == os.cpu_count()


def test_a_large_input_is_hashed_not_copied():
    from ams.repro import cache

    big = np.arange(10_000.0)
    c = cache.canonical({"table": big, "small": (1.0, 2.0)})
    assert set(c["table"]["data"]) == {"__sha256__", "length"}
    assert c["small"] == [1.0, 2.0]
    other = big.copy()
    other[-1] += 1
    assert cache.canonical(other) != cache.canonical(big)


def test_a_design_vector_of_the_wrong_length_is_refused():
    from ams.drivetrain.model import DrivetrainConfig, simulate_reduced

    cfg = DrivetrainConfig(spring=AdaptiveSpring())
    torque = np.zeros(4)
    with pytest.raises(ValueError, match=r"design \(of the adaptive spring: 2 values\)"):
        simulate_reduced(torque, [0.1], cfg, 1e-3)
    with pytest.raises(ValueError, match="2 entries"):
        simulate_reduced(torque, [0.1, 0.2, 0.3], cfg, 1e-3)
    assert simulate_reduced(torque, [0.1, 0.2], cfg, 1e-3).shape == (5, 2)
    # the spring kinds themselves: a 1-entry adaptive design was an IndexError, a 3-entry
    # one was cut to two silently
    for kind in (AdaptiveSpring(), SineSpring()):
        for p in ([0.1], [0.1, 0.2, 0.3]):
            with pytest.raises(ValueError, match=f"design p of the {kind.name} spring must "
                                                 "have 2 entries"):
                kind.torque(0.3, p)
            with pytest.raises(ValueError, match="2 entries"):
                kind.resultant(p)


def test_duplicate_sweep_points_are_merged_with_a_note(tmp_path):
    from ams.adaptive import sweep

    small = OcpConfig(revolutions=1.0, starts=1, spring=NoSpring())
    other = OcpConfig(revolutions=1.0, starts=1, spring=NoSpring(), theta_init=3.0)
    with pytest.warns(RuntimeWarning, match=r"1 duplicate sweep point\(s\) merged \(point 2 = 0"):
        out = sweep.run([small, other, small], root=tmp_path, progress=False)
    assert out.solved == 2 and len(out.table) == 3  # solved once, rows line up with configs
    assert out.table.cost[2] == out.table.cost[0] and out.configs[2] == small
    assert all(w != i for i, w in enumerate(out.table.warm_source))  # never its own source
    assert out.table.warm_source[0] == -1


# --------------------------------------------------------------- the CLI
@pytest.mark.parametrize("argv, flag", [
    (["sweep", "--rpm", "2pi/0"], "--rpm"),
    (["sweep", "--theta-init", "pi/0"], "--theta-init"),
])
def test_cli_values_that_crashed_exit_2(argv, flag, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert flag in err and "divides by zero" in err


def test_an_output_folder_under_a_file_is_refused_before_any_work(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for flag in ("--out", "--cache"):
        with pytest.raises(SystemExit) as info:
            main(["sweep", flag, str(blocker / "sub"), "--quiet"])
        assert info.value.code == 2
        assert f"{flag}: " in capsys.readouterr().err
    path = _machine(tmp_path)
    with pytest.raises(SystemExit) as info:
        main(["design", str(path), "--out", str(blocker / "r"), "--quiet"])
    assert info.value.code == 2 and "which is a file" in capsys.readouterr().err


# ---------------------------------------------------------------- orphans
WORKER_SCRIPT = textwrap.dedent("""
    import os, sys, time
    from joblib import Parallel, delayed
    from ams.core.workers import die_with_parent

    def task(i, arm):
        if arm:
            die_with_parent()
        open(os.path.join(sys.argv[1], f"w{os.getpid()}"), "w").close()
        time.sleep(120)

    Parallel(n_jobs=2)(delayed(task)(i, sys.argv[2] == "1") for i in range(2))
""")


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _orphans_after_kill(tmp_path, arm: bool) -> list[int]:
    folder = tmp_path / ("armed" if arm else "plain")
    folder.mkdir()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    parent = subprocess.Popen([sys.executable, "-c", WORKER_SCRIPT, str(folder),
                               "1" if arm else "0"], env=env)
    deadline = time.monotonic() + 60
    while len(list(folder.iterdir())) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    pids = [int(p.name[1:]) for p in folder.iterdir()]
    assert len(pids) == 2, "the workers did not start"
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    # armed workers must be gone within 10 s; the unarmed control is shown alive after 2 s
    deadline = time.monotonic() + (10 if arm else 2)
    while any(map(_alive, pids)) and time.monotonic() < deadline:
        time.sleep(0.1)
    alive = [p for p in pids if _alive(p)]
    for p in alive:  # the processes this test started
        os.kill(p, signal.SIGKILL)
    return alive


@pytest.mark.skipif(sys.platform != "linux", reason="prctl(PR_SET_PDEATHSIG) is Linux's")
def test_workers_die_within_10_s_of_a_sigkill_of_their_parent(tmp_path):
    assert _orphans_after_kill(tmp_path, arm=True) == []
    assert len(_orphans_after_kill(tmp_path, arm=False)) == 2  # without it they stay


def test_the_sweep_tasks_arm_the_parent_death_signal(monkeypatch):
    from ams.adaptive import points
    from ams.core.params import default_setup

    calls = []
    monkeypatch.setattr(points, "die_with_parent", lambda: calls.append(1))
    assert points.run_chain(None, [], default_setup(), False) == []
    assert calls == [1]


# ------------------------------------------------------------- diagnosis
def test_a_failed_solve_names_a_limit_only_on_evidence():
    from ams.ocp import diagnose
    from ams.ocp.bounds import speed_bounds
    from ams.ocp.transcription import Layout

    cfg = OcpConfig(revolutions=1.0, spring=NoSpring())
    layout = Layout(cfg.n, n_p=0)
    w = np.zeros(layout.n_w)
    lb, ub = speed_bounds(cfg)
    w[layout.omega()] = 0.5 * (lb + ub)  # inside the speed bounds
    w[layout.torque()] = 0.1 * cfg.torque_limit
    note = diagnose.likely_causes(cfg, layout, w, "Maximum_Iterations_Exceeded")
    assert "no limit binds" in note and "torque_limit =" not in note
    assert "Maximum_Iterations_Exceeded" in note
    w[layout.torque()[: cfg.n // 2]] = cfg.torque_limit
    note = diagnose.likely_causes(cfg, layout, w, "Infeasible_Problem_Detected")
    assert "torque_limit = 20 N m (the last iterate holds 50 %" in note
    assert "speed bounds (" not in note


def test_a_machine_no_torque_can_drive_exits_1_at_once(tmp_path, capsys):
    path = _machine(tmp_path, MACHINE.replace("coulomb = 0.02", "coulomb = 1e9"))
    t0 = time.perf_counter()
    assert main(["design", str(path), "--out", str(tmp_path / "r"), "--quiet"]) == 1
    assert time.perf_counter() - t0 < 30
    err = capsys.readouterr().err
    assert "cannot be driven" in err and "Coulomb friction (1e+09 N m)" in err
    _machine(tmp_path, torque=np.full(32, 1e7))
    path.write_text(MACHINE)
    with pytest.raises(MachineFileError, match=r"torque up to 1.*expected N m, at most 100000"):
        load_machine(path)


def test_a_half_revolution_fourier_input_names_the_gap():
    from ams.springs import fourier

    th = np.linspace(0.0, np.pi, 50)
    with pytest.raises(ValueError, match=r"gap of 3.142 rad .* whole revolution"):
        fourier.decompose(th, np.sin(2 * th))


def test_a_budget_for_a_set_without_one_is_refused():
    from ams.convex import feasible_sets, fixed_motion

    motion = fixed_motion.constant_speed_motion(600.0)
    plain = feasible_sets.SpringSet("orders", (2,), (None,))
    with pytest.raises(ValueError, match=r"budget = 1.0 J was given.*no magnet-energy budget"):
        fixed_motion.size_spring(motion, plain, budget=1.0)


def test_a_sweep_caps_its_workers_to_the_cores(tmp_path):
    from ams.adaptive import sweep

    small = OcpConfig(revolutions=1.0, starts=1, spring=NoSpring())
    with pytest.warns(RuntimeWarning, match=rf"jobs = 1000 is more than the {os.cpu_count()} "):
        out = sweep.run([small], jobs=1000, root=tmp_path, progress=False)
    assert out.table.success[0]
