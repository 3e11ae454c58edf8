"""What calling mdle through Python costs, and what a Dask campaign gains.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py --build build

1. `verify` of a 20-atom plan (and two such calls in two threads against
   one, which shows the GIL released): a loop of mdle.verify calls against the same
   work looped in C++ in the same process (mdle._mdle._time_verify: Certify,
   the report, the certificate as JSON text, GIL released), in interleaved
   rounds, best round each; the overhead is the ratio - 1. The standalone
   C++ program bench_python_call (Google Benchmark) gives the same work's
   time outside Python, for reference.
2. A campaign of generated worlds (two planner runs each, certified) on a
   distributed.LocalCluster of 1 and of 2 worker processes (the cluster's
   start is not timed); the speed-up is the ratio of wall times. The
   machine's own speed-up for two pure-Python processes is measured beside
   it: on a shared machine it bounds what any campaign can show.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import mdle
import mdle.campaign


def twenty_atom_plan():
    """20 scaled atoms: straight runs and time-varying turns (validated integration)."""
    items = [{"atom": "fwd" if k % 2 == 0 else "wave", "alpha": 1, "beta": 1} for k in range(20)]
    return mdle.Program.from_json({
        "format": "mdle-plan/1", "model": "unicycle", "start": [0, -1, 0],
        "alphabet": {"fwd": {"u": ["1", "0"], "T": 0.3}, "wave": {"u": ["1", "0.8*cos(t)"], "T": 1.0}},
        "plan": [items]})


def cpp_ms(exe, plan, disks, half_width):
    out = subprocess.run([exe, plan, disks, str(half_width), "--benchmark_format=json",
                          "--benchmark_min_time=1", "--benchmark_repetitions=3"],
                         capture_output=True, text=True, check=True).stdout
    runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    return min(b["real_time"] for b in runs)  # Unit ms


def python_ms(program, disks, box, calls):
    t0 = time.perf_counter()
    for _ in range(calls):
        cert = mdle.verify(program, disks, initial_box=box)
    assert cert.verdict == "certified", cert.verdict
    return (time.perf_counter() - t0) / calls * 1e3


def threads_ratio(program, disks, box, rounds=5, calls=20):
    """`calls` verify calls in each of two threads against the same calls in
    one: about 1 when the GIL is released and two cores are free, about 2
    when it is held."""
    import threading

    def work():
        for _ in range(calls):
            mdle.verify(program, disks, initial_box=box)

    def one():
        t0 = time.perf_counter()
        work()
        return time.perf_counter() - t0

    def two():
        threads = [threading.Thread(target=work) for _ in range(2)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return time.perf_counter() - t0

    single = min(one() for _ in range(rounds))
    pair = min(two() for _ in range(rounds))
    return single, pair


def burn(n):
    s = 0
    for i in range(n):
        s += i * i
    return s


def machine_speedup(n=3_000_000):
    """Two pure-Python processes against one after the other: what the machine gives now."""
    import multiprocessing
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        pool.map(burn, [10, 10])
        t0 = time.perf_counter()
        burn(n), burn(n)
        serial = time.perf_counter() - t0
        t0 = time.perf_counter()
        pool.map(burn, [n, n])
        return serial / (time.perf_counter() - t0)


def campaign_s(cases, workers):
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    try:
        mdle.campaign.run(cases[:workers], client=client, runs=2)  # warm the workers
        t0 = time.perf_counter()
        frame = mdle.campaign.run(cases, client=client, runs=2, certify=True)
        dt = time.perf_counter() - t0
    finally:
        client.close()
        cluster.close()
    assert frame["error"].isna().all(), frame["error"].dropna().tolist()
    return dt, frame


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build", help="the CMake build directory (bench/bench_python_call)")
    parser.add_argument("--worlds", type=int, default=40, help="generated worlds in the campaign")
    parser.add_argument("--size", type=float, default=30, help="their width and height (m)")
    parser.add_argument("--obstacles", type=int, default=40, help="obstacles in each")
    parser.add_argument("--half-width", type=float, default=0.01, help="initial box half width of the verify")
    parser.add_argument("--rounds", type=int, default=15, help="interleaved rounds of the verify timing")
    parser.add_argument("--calls", type=int, default=100, help="verify calls per round")
    a = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        program = twenty_atom_plan()
        disks = mdle.Disks([[0, 0]], [6.0])
        plan_path, disks_path = os.path.join(tmp, "plan.json"), os.path.join(tmp, "disks.json")
        with open(plan_path, "w") as f:
            json.dump(program.to_json(), f)
        disks.save(disks_path)
        box = [a.half_width] * 3
        cpp, py = [], []
        for _ in range(a.rounds):  # interleaved, so both see the same machine load
            cpp.append(mdle._mdle._time_verify(program._p, disks._d, box, a.calls))
            py.append(python_ms(program, disks, box, a.calls))
        c, p = min(cpp), min(py)
        print(f"verify, 20-atom plan: C++ {c:.3f} ms, Python {p:.3f} ms, overhead {100 * (p / c - 1):+.1f}% "
              f"(best of {a.rounds} rounds of {a.calls} calls)")
        single, pair = threads_ratio(program, disks, [0.01] * 3)
        print(f"verify in threads: 20 calls {single * 1e3:.1f} ms in one thread, 20 calls in each of "
              f"two threads {pair * 1e3:.1f} ms (ratio {pair / single:.2f}; 1 = fully parallel)")
        exe = os.path.join(a.build, "bench", "bench_python_call")
        if os.path.exists(exe):
            print(f"  the same work in the C++ program bench_python_call: "
                  f"{cpp_ms(exe, plan_path, disks_path, a.half_width):.3f} ms")

    cases = [mdle.generate_case(seed=s, width=a.size, height=a.size, obstacles=a.obstacles)
             for s in range(a.worlds)]
    before = machine_speedup()
    one, f1 = campaign_s(cases, 1)
    two, f2 = campaign_s(cases, 2)
    after = machine_speedup()
    same = f1.drop(columns=["wall_ms", "item_ms"]).equals(f2.drop(columns=["wall_ms", "item_ms"]))
    print(f"campaign, {a.worlds} worlds {a.size:g} x {a.size:g} m with {a.obstacles} obstacles, 2 runs each, certified: 1 worker {one:.2f} s, 2 workers {two:.2f} s, "
          f"speed-up {one / two:.2f}x (same rows: {same}); two pure-Python processes on this machine "
          f"now: {before:.2f}x before, {after:.2f}x after; load average {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} cores")
    return 0


if __name__ == "__main__":
    sys.exit(main())
