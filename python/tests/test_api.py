"""mdle from Python: every function with the exact figures of the C++ tests.

Each test says in one line what a user relies on.
"""

import json
import math
import pickle
import threading
import time

import numpy as np
import pytest

import mdle
from conftest import CASES, run_cli

# The README's first program: forward 1 m, a quarter turn, cruise until y > 0.5.
HELLO = """model unicycle
start (x = 0, y = 0, theta = 0)
lambda 0.1

atom forward u = (v = 1, omega = 0) for 1
atom turn    u = (v = 0, omega = 1) for 1.5707963267948966
atom cruise  u = (v = 1, omega = 0) until y > 0.5 for 2

plan {
  forward
  turn
  cruise
}
"""
FREE = {"format": "mdle-disks/1",
        "disks": [{"center": [0.5, 0], "radius": 0.75}, {"center": [1, 0.5], "radius": 0.6}],
        "links": [[0, 1]]}


def straight(start, T, u="1"):
    """A one-atom unicycle program driving straight at v = u for T seconds from `start`."""
    return mdle.Program.from_json({
        "format": "mdle-plan/1", "model": "unicycle", "start": start,
        "alphabet": {"go": {"u": [u, "0"], "T": T}}, "plan": [[{"atom": "go", "alpha": 1, "beta": 1}]]})


def arc_pose(x, y, th, v, w, t):
    """The exact unicycle arc from (x, y, th) under (v, w) for t seconds."""
    if w == 0:
        return x + v * t * math.cos(th), y + v * t * math.sin(th), th
    return (x + v / w * (math.sin(th + w * t) - math.sin(th)),
            y - v / w * (math.cos(th + w * t) - math.cos(th)), th + w * t)


# Scaled atoms (alpha U, beta T) end at the analytic arc poses (executor_test's first test).
def test_execute_matches_analytic_arcs():
    p = mdle.load_program("""model unicycle
start (x = 0.5, y = -1, theta = 0.3)
lambda 0.1
atom arc  u = (v = 1, omega = 0.5) for 2
atom line u = (v = 0.8, omega = 0) for 1
plan { arc(alpha = 1.5, beta = 0.7) line(alpha = -1, beta = 2.5) arc(alpha = -0.4) }
""")
    r = p.execute()
    x = arc_pose(0.5, -1.0, 0.3, 1.5, 0.75, 1.4)
    x = arc_pose(*x, -0.8, 0.0, 2.5)
    x = arc_pose(*x, -0.4, -0.2, 2.0)
    assert r.final["x"] == pytest.approx(x[0], abs=1e-9)
    assert r.final["y"] == pytest.approx(x[1], abs=1e-9)
    assert r.final["theta"] == pytest.approx(x[2], abs=1e-9)
    assert r.length == 3 and r.duration == pytest.approx(1.4 + 2.5 + 2.0, abs=1e-12)
    assert [a["name"] for a in r.executed] == ["arc", "line", "arc"]
    assert [a["alpha"] for a in r.executed] == [1.5, -1.0, -0.4]
    assert [a["beta"] for a in r.executed] == [0.7, 2.5, 1.0]


# drive_until: interrupts at x = 2 (t = 2) and theta = pi/2, a skipped atom, a timer cut short at y > 1.
def test_execute_interrupts_skips_and_performance():
    r = mdle.load_program(CASES / "plans" / "drive_until.mdle").execute()
    assert [a["name"] for a in r.executed] == ["drive", "turn", "climb"]
    assert [a["ended_by"] for a in r.executed] == ["interrupt", "interrupt", "interrupt"]
    assert r.executed[0]["duration"] == pytest.approx(2.0, abs=1e-9)
    assert r.executed[1]["duration"] == pytest.approx(math.pi / 2, abs=1e-9)
    assert r.executed[2]["duration"] == pytest.approx(2.0, abs=1e-9)
    assert r.skipped == 1 and r.length == 3
    assert r.duration == pytest.approx(4 + math.pi / 2, abs=1e-9)
    assert r.performance == pytest.approx(4 + math.pi / 2 + 0.1 * 3, abs=1e-9)
    assert r.final["x"] == pytest.approx(2.0, abs=1e-9) and r.final["y"] == pytest.approx(1.0, abs=1e-9)


# The trajectory is a float64 (N, 1 + n) array: t then the states, from the start to the final state.
def test_trajectory_dtype_shape_and_ends():
    p = mdle.load_program(CASES / "plans" / "square.mdle")
    r = p.execute(sample_dt=0.01)
    assert r.trajectory.dtype == np.float64 and r.trajectory.ndim == 2
    assert r.trajectory.shape[1] == 1 + len(p.state_names) == 4
    assert r.columns == ["t", "x", "y", "theta"]
    assert r.trajectory.shape[0] > 4 * (1 + math.pi / 2) / 0.01
    assert np.all(np.diff(r.trajectory[:, 0]) >= 0)
    np.testing.assert_allclose(r.trajectory[0, 1:], [0, 0, 0], atol=0)
    np.testing.assert_allclose(r.trajectory[-1, 1:], [r.final["x"], r.final["y"], r.final["theta"]], atol=0)
    assert r.final["theta"] == pytest.approx(2 * math.pi, abs=1e-9)
    assert math.hypot(r.final["x"], r.final["y"]) < 1e-9


# execute(start=...) starts elsewhere; the retrace of the square comes back to that start.
def test_execute_start_and_retrace():
    p = mdle.load_program(CASES / "plans" / "square.mdle")
    r = p.execute(start=[1.0, 2.0, 0.5], retrace=True)
    assert r.retrace is not None
    assert r.retrace.miss < 1e-9
    assert r.retrace.final["x"] == pytest.approx(1.0, abs=1e-9)
    assert r.retrace.final["y"] == pytest.approx(2.0, abs=1e-9)
    assert r.retrace.length == r.length == 8
    assert [a["alpha"] for a in r.retrace.executed] == [-1.0] * 8


# The Python figures are the command's: mdle exec --json gives the same numbers to the last bit.
def test_execute_equals_mdle_exec_json():
    path = CASES / "plans" / "nested.mdle"
    cli = json.loads(run_cli("exec", path, "--json").stdout)
    r = mdle.load_program(path).execute()
    assert r.final == cli["final"]
    assert (r.length, r.duration, r.performance, r.skipped) == (
        cli["length"], cli["duration"], cli["performance"], cli["skipped"])
    assert [(a["name"], a["alpha"], a["beta"], a["duration"], a["ended_by"]) for a in r.executed] == [
        (a["atom"], a["alpha"], a["beta"], a["duration"], a["ended_by"]) for a in cli["executed"]]


# Text and JSON round-trip: to_text and to_json read back to the same program.
def test_program_round_trips():
    p = mdle.load_program(HELLO)
    assert p.model == "unicycle" and p.state_names == ["x", "y", "theta"]
    assert p.control_names == ["v", "omega"] and p.start == [0, 0, 0] and p.atoms == 3
    doc = p.to_json()
    assert doc["format"] == "mdle-plan/1" and set(doc["alphabet"]) == {"forward", "turn", "cruise"}
    assert mdle.Program.from_json(doc) == p
    assert mdle.Program.from_json(json.dumps(doc)) == p
    assert mdle.load_program(p.to_text()) == p


# Bad input raises InputError naming the file, line and column (text) or the field (JSON).
def test_input_errors_name_where():
    with pytest.raises(mdle.InputError) as e:
        mdle.load_program("model unicycle\nstart (x = 0, y = 0, theta = 0)\natom a u = (v = 1 omega = 0) for 1\n")
    assert e.value.file == "<string>" and e.value.line == 3 and e.value.column > 0
    assert str(e.value).startswith("<string>:3:")
    assert isinstance(e.value, ValueError)
    with pytest.raises(mdle.InputError) as e:
        mdle.Program.from_json({"format": "mdle-plan/1", "model": "unicycle", "start": [0, 0, 0],
                                "alphabet": {"go": {"u": ["1", "0"], "T": -1}},
                                "plan": [[{"atom": "go"}]]}, file="p.json")
    assert e.value.file == "p.json" and "alphabet.go.T" in e.value.field
    with pytest.raises(mdle.InputError) as e:
        mdle.load_program("/nonexistent/plan.mdle")
    assert e.value.file == "/nonexistent/plan.mdle"
    with pytest.raises(mdle.InputError) as e:
        mdle.load_case(CASES / "plans" / "square.json")
    assert e.value.file.endswith("square.json")
    with pytest.raises(mdle.InputError) as e:
        mdle.Disks([[0, 0]], [-1.0])
    assert "radius" in e.value.field
    with pytest.raises(mdle.InputError) as e:
        mdle.load_program(HELLO).execute(start=[0, 0])
    assert e.value.field == "start"
    with pytest.raises(mdle.InputError) as e:
        mdle.verify(mdle.load_program(HELLO), mdle.Disks.from_json(FREE), initial_box=[0.1])
    assert e.value.field == "initial_box"
    with pytest.raises(mdle.InputError) as e:
        mdle.verify(mdle.load_program(HELLO), mdle.Disks.from_json(FREE), timing="sometimes")
    assert e.value.field == "timing"
    with pytest.raises(mdle.InputError):
        mdle.Program.from_json("{not json")
    with pytest.raises(mdle.InputError) as e:
        mdle.recheck({"format": "mdle-cert/1"})
    with pytest.raises(mdle.InputError) as e:
        mdle.optimise(mdle.load_program(HELLO), [1, 2], backend="simplex")
    assert e.value.field == "backend"
    with pytest.raises(mdle.InputError) as e:
        mdle.sense(CASES / "worlds" / "corridor.json", (5, 1, 0))
    assert e.value.field == "pose" and "obstacle" in e.value.message


# A straight segment from (-1, 0) to (1, 0) in the disk of radius 2: certified, margin just under 1.
def test_verify_certified_with_analytic_margin():
    cert = mdle.verify(straight([-1, 0, 0], 2), mdle.Disks([[0, 0]], [2.0]))
    assert cert.verdict == "certified" and cert.ok and cert.witness is None
    assert 0.99 < cert.min_margin <= 1.0


# Driving 3 m out of the unit disk is violated, with a witness at y = 0 beyond x = 1, x(t) = t.
def test_verify_violated_with_witness():
    cert = mdle.verify(straight([0, 0, 0], 3), mdle.Disks([[0, 0]], [1.0]))
    assert cert.verdict == "violated" and not cert.ok
    w = cert.witness
    assert w["point"][0] > 1.0 and w["point"][1] == pytest.approx(0.0, abs=1e-12)
    assert w["t"] == pytest.approx(w["point"][0], abs=1e-9)


# The README's program is certified for every start within 2 cm and 0.01 rad, and re-checks.
def test_verify_save_and_recheck(tmp_path):
    cert = mdle.verify(mdle.load_program(HELLO), mdle.Disks.from_json(FREE), initial_box=[0.02, 0.02, 0.01])
    assert cert.verdict == "certified" and cert.min_margin > 0
    doc = cert.to_json()
    assert doc["format"] == "mdle-cert/2" and doc["verdict"] == "certified"
    path = tmp_path / "cert.json"
    cert.save(path)
    for source in (path, str(path), doc, cert):
        r = mdle.recheck(source)
        assert r.valid and r.claimed == "certified" and r.pieces_checked > 0 and not r.failures
    assert json.loads(run_cli("recheck", path, "--json").stdout)["valid"] is True
    doc["disks"]["disks"][1]["radius"] = 0.3  # a tampered certificate fails
    assert not mdle.recheck(doc).valid


# verify figures equal mdle verify --json's.
def test_verify_equals_cli(tmp_path):
    plan = tmp_path / "hello.mdle"
    plan.write_text(HELLO)
    disks = tmp_path / "free.json"
    disks.write_text(json.dumps(FREE))
    cli = json.loads(run_cli("verify", plan, "--disks", disks, "--initial-box", "0.02,0.02,0.01", "--json").stdout)
    cert = mdle.verify(mdle.load_program(plan), mdle.Disks.load(disks), initial_box=[0.02, 0.02, 0.01])
    assert cert.verdict == cli["verdict"] and cert.min_margin == cli["min_margin"]


# Turn then straight to (3, 4): the optimum T = atan2(4, 3) / 1.5 + 5, Pi = T + 0.2 (optimise_test).
def test_optimise_known_optimum():
    p = mdle.load_program(CASES.parent / "examples" / "turn_straight.mdle")
    expected = math.atan2(4.0, 3.0) / 1.5 + 5.0
    for backend in ("ipopt", "nlopt"):
        r = mdle.optimise(p, (3, 4), backend=backend)
        assert r.ok and r.status == "optimal", r.message
        assert r.duration == pytest.approx(expected, abs=1e-6)
        assert r.performance == pytest.approx(expected + 0.2, abs=1e-6)
        assert r.length == 2 and r.word == ["turn", "straight"]
        assert abs(r.alpha[0]) == pytest.approx(1.5, abs=1e-6) and r.alpha[1] == pytest.approx(1.0, abs=1e-6)
        assert r.final["x"] == pytest.approx(3.0, abs=1e-6) and r.final["y"] == pytest.approx(4.0, abs=1e-6)
        e = r.program.execute()
        assert e.final["x"] == pytest.approx(3.0, abs=1e-6) and e.performance == pytest.approx(r.performance, abs=1e-9)


# With disks too small to hold the path the answer is not called optimal.
def test_optimise_with_disks_is_certified_or_not_optimal():
    p = mdle.load_program(CASES.parent / "examples" / "turn_straight.mdle")
    r = mdle.optimise(p, (3, 4), disks=mdle.Disks([[0, 0], [1.5, 2]], [0.5, 0.5]))
    assert r.status in ("infeasible", "uncertified") and not r.ok


# Disks go to and from numpy (centres (n, 2), radii (n,)) and mdle-disks/1 files; links are computed.
def test_disks_numpy_and_files(tmp_path):
    d = mdle.Disks(np.array([[0.5, 0.0], [1.0, 0.5], [5.0, 5.0]]), np.array([0.75, 0.6, 0.1]))
    assert len(d) == 3 and d.links == [(0, 1)]
    assert d.centres.dtype == np.float64 and d.centres.shape == (3, 2)
    assert d.radii.dtype == np.float64 and d.radii.shape == (3,)
    np.testing.assert_array_equal(d.radii, [0.75, 0.6, 0.1])
    path = tmp_path / "d.json"
    d.save(path)
    back = mdle.Disks.load(path)
    np.testing.assert_array_equal(back.centres, d.centres)
    assert back.links == d.links and back.to_json()["format"] == "mdle-disks/1"
    assert mdle.Disks([[0, 0]], [1], links=[]).links == []


# The corridor's readings at (5, 2, 0): eye ray i at phi = -45 + 11.25 i deg reads min(2, 0.5 / |sin phi|).
def test_sense_corridor_analytic_readings():
    s = mdle.sense(mdle.load_case(CASES / "worlds" / "corridor.json"), (5, 2, 0))
    assert s["eye"].dtype == np.float64 and s["eye"].shape == (9,)
    assert s["body"].shape == (6,) and s["tail"].shape == (3,)
    for i in range(9):
        phi = math.radians(-45.0 + 11.25 * i)
        expect = 2.0 if phi == 0 else min(2.0, 0.5 / abs(math.sin(phi)))
        assert s["eye"][i] == pytest.approx(expect, abs=1e-12)
    side = [0.5 / math.sin(math.pi / 3), 0.5, 0.5 / math.sin(math.pi / 3)]
    for i in range(6):
        assert s["body"][i] == pytest.approx(side[i % 3], abs=1e-12)
    assert s["tail"][0] == pytest.approx(1.0, abs=1e-12)
    assert s["ofd"] == pytest.approx(0.5, abs=1e-12)


# plan() gives, run by run, the figures of mdle run --json (and reaches the corridor's goal).
def test_plan_equals_mdle_run_json():
    path = CASES / "corridor.json"
    cli = json.loads(run_cli("run", path, "--runs", "2", "--json").stdout)
    runs = mdle.plan(path, runs=2)
    assert len(runs) == 2 == len(cli["runs"])
    for r, c in zip(runs, cli["runs"]):
        traj = np.array(c.pop("trajectory"))
        for key, value in c.items():
            if key not in ("wall_ms", "planner_ms"):
                assert r.figures[key] == value, key
        assert r.trajectory.dtype == np.float64 and r.trajectory.shape == traj.shape
        np.testing.assert_array_equal(r.trajectory, traj)
    assert runs[0].reached and runs[0].status == "reached"
    assert runs[-1].executed is not None and runs[-1].certificate_disks is not None


# Cases load, round-trip through JSON, and generate the same world from the same seed.
def test_cases_load_and_generate(tmp_path):
    c = mdle.load_case(CASES / "corridor.json")
    assert c.name == "corridor" and c.model == "unicycle" and c.start == [1, 6.5, 0]
    assert c.bounds == [0, 0, 14, 8] and c.goal[:2] == [13, 6.5]
    assert mdle.Case.from_json(c.to_json()).to_json() == c.to_json()
    a, b = mdle.generate_case(seed=7, width=8, height=8, obstacles=4), mdle.generate_case(seed=7, width=8, height=8, obstacles=4)
    assert a.to_json() == b.to_json() and a.to_json() != mdle.generate_case(seed=8, width=8, height=8, obstacles=4).to_json()
    a.save(tmp_path / "a.json")
    assert mdle.load_case(tmp_path / "a.json").to_json() == a.to_json()


# Every object pickles (through its JSON form) and comes back equal.
def test_pickling():
    p = mdle.load_program(HELLO)
    assert pickle.loads(pickle.dumps(p)) == p
    d = pickle.loads(pickle.dumps(mdle.Disks.from_json(FREE)))
    assert d.to_json() == mdle.Disks.from_json(FREE).to_json()
    c = mdle.load_case(CASES / "corridor.json")
    assert pickle.loads(pickle.dumps(c)).to_json() == c.to_json()
    e = pickle.loads(pickle.dumps(p.execute()))
    assert e.length == 3 and e.trajectory.shape[1] == 4
    cert = pickle.loads(pickle.dumps(mdle.verify(p, mdle.Disks.from_json(FREE))))
    assert cert.verdict == "certified"
    r = pickle.loads(pickle.dumps(mdle.plan(CASES / "corridor.json", runs=1)[0]))
    assert r.reached and r.executed is not None and len(r.certificate_disks) > 0
    try:
        mdle.load_program("model unicycle\nstart (x = 0, y = 0, theta = 0)\natom a u = (v = 1 omega = 0) for 1\n")
    except mdle.InputError as e:
        err = pickle.loads(pickle.dumps(e))
    assert isinstance(err, mdle.InputError) and (err.file, err.line, err.column) == ("<string>", 3, 19)
    assert str(err).startswith("<string>:3:19: ")


def _twenty_atom_plan():
    """20 scaled atoms (forward, left) on the unicycle in a disk of radius 4: certified."""
    items = [{"atom": "fwd" if k % 2 == 0 else "left", "alpha": 1, "beta": 1} for k in range(20)]
    return mdle.Program.from_json({
        "format": "mdle-plan/1", "model": "unicycle", "start": [0, -1, 0],
        "alphabet": {"fwd": {"u": ["1", "0"], "T": 0.3}, "left": {"u": ["0", "1"], "T": 0.6283185307179586}},
        "plan": [items]})


def _long_plan(n=400):
    """n atoms, half with a time-varying turn rate (validated integration): ~50 ms to certify."""
    items = [{"atom": "fwd" if k % 2 == 0 else "wave", "alpha": 1, "beta": 1} for k in range(n)]
    return mdle.Program.from_json({
        "format": "mdle-plan/1", "model": "unicycle", "start": [0, -1, 0],
        "alphabet": {"fwd": {"u": ["1", "0"], "T": 0.3}, "wave": {"u": ["1", "0.8*cos(t)"], "T": 1.0}},
        "plan": [items]})


# The GIL is released inside verify: Python threads run while it works, and two
# verify calls in two threads both finish (their timing: bench/python_bench.py).
def test_threads_run_in_parallel():
    import os
    p, disks, box = _long_plan(), mdle.Disks([[0, 0]], [100.0]), [0.01, 0.01, 0.01]
    assert mdle.verify(p, disks, initial_box=box).verdict == "certified"

    # A Python thread counts while the main thread verifies: with the GIL held it could not.
    stop, count = [False], [0]

    def spin():
        while not stop[0]:
            count[0] += 1

    spinner = threading.Thread(target=spin)
    spinner.start()
    time.sleep(0.01)
    before = count[0]
    t0 = time.perf_counter()
    for _ in range(3):
        mdle.verify(p, disks, initial_box=box)
    busy = time.perf_counter() - t0
    during = count[0] - before
    stop[0] = True
    spinner.join()
    assert during > 1000, during  # (a held GIL lets the spinner run only every 5 ms switch interval)

    # Two verify calls in two threads both finish, each with its own verdict.
    # (How long they take together against one is a timing, measured in
    # bench/python_bench.py, not asserted here.)
    out = []
    threads = [threading.Thread(target=lambda: out.append(mdle.verify(p, disks, initial_box=box).verdict))
               for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == ["certified", "certified"]


# help() reads well: every public function and type has a docstring.
def test_docstrings():
    for name in mdle.__all__:
        assert getattr(mdle, name).__doc__, name
    assert "certified" in mdle.verify.__doc__ and "initial_box" in mdle.verify.__doc__
    assert issubclass(mdle.InputError, ValueError) and issubclass(mdle.InternalError, RuntimeError)
    assert "file" in mdle.InputError.__doc__ and "bug" in mdle.InternalError.__doc__


# docs/PYTHON.md's five minutes: the README's program ends at (1, 0.5, pi/2) after 1.5 + pi/2 s, 3 atoms.
def test_python_md_five_minutes():
    r = mdle.load_program(HELLO).execute()
    assert r.final["x"] == pytest.approx(1.0, abs=1e-9) and r.final["y"] == pytest.approx(0.5, abs=1e-9)
    assert r.final["theta"] == pytest.approx(math.pi / 2, abs=1e-12)
    assert r.length == 3 and r.duration == pytest.approx(1.5 + math.pi / 2, abs=1e-9)
    assert r.performance == pytest.approx(r.duration + 0.3, abs=1e-12)
    assert r.executed[2]["name"] == "cruise" and r.executed[2]["ended_by"] == "interrupt"
    assert r.executed[2]["duration"] == pytest.approx(0.5, abs=1e-9)


# execute(world=case): the sensors read the case's world, as mdle exec --case does.
def test_execute_in_a_world_equals_cli(tmp_path):
    world = CASES / "worlds" / "corridor.json"
    doc = mdle.load_program(CASES / "plans" / "sensor_interrupts.mdle").to_json()
    doc["start"] = [0.5, 2, 0]  # the corridor's start, between its walls
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(doc))
    cli = json.loads(run_cli("exec", plan, "--case", world, "--json").stdout)
    p = mdle.load_program(plan)
    r = p.execute(world=mdle.load_case(world))
    assert r.final == cli["final"] and r.length == cli["length"] and r.duration == cli["duration"]
    assert [a["ended_by"] for a in r.executed] == [a["ended_by"] for a in cli["executed"]]
    assert "interrupt" in [a["ended_by"] for a in r.executed]
    assert r.final != p.execute().final  # without a world the sensors read +inf


# verify(world=case) proves the disks against the case's obstacles, as mdle verify --case; the
# planner's executed plan and disks written from Python read back in the command.
def test_verify_with_world_equals_cli(tmp_path):
    case = mdle.load_case(CASES / "corridor.json")
    last = mdle.plan(case, runs=1)[-1]
    plan, disks = tmp_path / "plan.json", tmp_path / "disks.json"
    plan.write_text(json.dumps(last.executed.to_json()))
    last.certificate_disks.save(disks)
    for world in (None, case):
        args = ["verify", plan, "--disks", disks, "--json"] + ([] if world is None else ["--case", case.file])
        cli = json.loads(run_cli(*args, check=False).stdout)
        cert = mdle.verify(last.executed, last.certificate_disks, world=world)
        assert cert.verdict == cli["verdict"] and cert.min_margin == cli["min_margin"]
        assert cert.report == cli


# plan(**options) overrides the case's planner keys, checked as the file's keys are.
def test_plan_options():
    path = CASES / "corridor.json"
    assert mdle.plan(path, runs=1, max_time=2)[0].status == "time-limit"
    cli = json.loads(run_cli("run", path, "--json").stdout)
    assert mdle.plan(path, runs=1, lambda_=0.1)[0].path_length == cli["runs"][0]["path_length"]
    with pytest.raises(mdle.InputError) as e:
        mdle.plan(path, runs=1, bogus=1)
    assert e.value.field == "planner.bogus"
