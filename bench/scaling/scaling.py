#!/usr/bin/env python3
"""How mdle's costs grow, through the command line only (`mdle run`, `mdle
exec`, `mdle verify`) on generated inputs, so it holds whatever the libraries'
internal APIs are. Writes a JSON of studies that bench/peers/report.py turns
into docs/PEERS.md "Scaling" (log-log plots, least-squares exponents).

  scaling.py --mdle build-peers/bin/mdle --work DIR --out scaling.json [--quick]
"""
import argparse
import json
import math
import os
import random
import subprocess
import time


def run(cmd, timeout):
    """Wall seconds, exit code and stdout of a command."""
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout, text=True)
        return time.perf_counter() - t0, p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        return time.perf_counter() - t0, -9, "", "timeout"


def best_of(cmd, repeats, timeout):
    """Smallest wall time of `repeats` runs (the least disturbed by other load)."""
    best = None
    for _ in range(repeats):
        t, rc, out, err = run(cmd, timeout)
        if best is None or t < best[0]:
            best = (t, rc, out, err)
        if rc == -9:
            break
    return best


def write(path, obj):
    with open(path + ".tmp", "w") as f:
        json.dump(obj, f)
    os.replace(path + ".tmp", path)


# ---- inputs ----

def circles_case(n, seed, eye_rays=9, body_rays=6, density=400.0 / 60.0):
    """n circular obstacles at constant density (one per `density` m^2) in a
    square, start near (1, 1), goal near the far corner; gaps >= 0.6 m."""
    rng = random.Random(seed)
    side = max(8.0, math.sqrt(n * density))
    cell = 2.0
    grid = {}
    obstacles = []
    tries = 0
    while len(obstacles) < n and tries < 200 * n + 1000:
        tries += 1
        r = rng.uniform(0.3, 0.8)
        x, y = rng.uniform(r, side - r), rng.uniform(r, side - r)
        if math.hypot(x - 1, y - 1) < r + 1.0 or math.hypot(x - (side - 1), y - (side - 1)) < r + 1.0:
            continue
        gx, gy = int(x // cell), int(y // cell)
        ok = True
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for (ox, oy, orr) in grid.get((gx + dx, gy + dy), []):
                    if math.hypot(x - ox, y - oy) < r + orr + 0.6:
                        ok = False
        if not ok:
            continue
        grid.setdefault((gx, gy), []).append((x, y, r))
        obstacles.append({"circle": {"center": [round(x, 4), round(y, 4)], "radius": round(r, 4)}})
    diag = math.hypot(side - 2, side - 2)
    return {"format": "mdle-case/1", "name": f"scaling-{n}-{eye_rays}",
            "world": {"bounds": [0, 0, side, side], "obstacles": obstacles},
            "robot": {"sensors": {"r_max": 2, "eye": {"rays": eye_rays, "fov_deg": 90},
                                  "body": {"rays": body_rays}, "tail": {"rays": 3, "fov_deg": 60}}},
            "start": {"x": 1, "y": 1, "theta": math.pi / 4},
            "goal": {"x": side - 1, "y": side - 1, "tolerance": 0.25},
            "planner": {"lambda": 0.1, "max_time": round(6 * diag + 60, 1)}}


def arc_plan(n, T=0.05):
    """n constant-control atoms alternating a left arc and a straight: the
    unicycle circles about (0, 1) inside the disk B((0, 0.8), 2)."""
    atoms = []
    for i in range(n):
        atoms.append({"atom": "arc" if i % 4 else "fwd", "alpha": 1, "beta": 1})
    return {"format": "mdle-plan/1", "model": "unicycle", "start": [0, 0, 0], "lambda": 0.1,
            "u_max": [1, 1.5],
            "alphabet": {"arc": {"u": ["1", "1.2"], "interrupt": None, "T": T},
                         "fwd": {"u": ["1", "0"], "interrupt": None, "T": T / 4}},
            "plan": [atoms]}


def disks_doc(m, seed):
    """The disk covering the arc plan, then m-1 disjoint distractors far away."""
    rng = random.Random(seed)
    disks = [{"center": [0.0, 0.8], "radius": 2.0}]
    k = int(math.ceil(math.sqrt(max(m - 1, 1))))
    for i in range(m - 1):
        gx, gy = i % k, i // k
        disks.append({"center": [10 + 1.2 * gx + rng.uniform(-0.1, 0.1), 1.2 * gy + rng.uniform(-0.1, 0.1)],
                      "radius": 0.45})
    return {"format": "mdle-disks/1", "disks": disks, "links": []}


# ---- studies ----

def study_planner_obstacles(mdle, work, sizes, timeout, repeats):
    pts_dec, pts_tot = [], []
    for n in sizes:
        path = os.path.join(work, f"case_obst_{n}.json")
        write(path, circles_case(n, seed=n))
        t, rc, out, err = best_of([mdle, "run", path, "--json"], repeats, timeout)
        note = "timeout" if rc == -9 else ""
        ok = rc in (0, 1)
        dec = tot = None
        if ok:
            try:
                j = json.loads(out)
                tot = j["wall_ms"]
                dec = tot / max(1, j["partial_plans"])
                note = ("reached" if j["reached"] else "not reached") + f", {j['partial_plans']} partial plans"
            except Exception as e:  # noqa: BLE001
                ok, note = False, f"unreadable: {e}"
        elif rc != -9:
            note = f"exit {rc}: {err.strip().splitlines()[0] if err.strip() else ''}"[:80]
        pts_dec.append({"x": n, "y": dec if dec else 0, "ok": ok and dec is not None and dec > 0, "note": note})
        pts_tot.append({"x": n, "y": tot if tot else 0, "ok": ok and tot is not None and tot > 0, "note": note})
        print(f"[scaling] planner obstacles={n}: {dec} ms/decision, {tot} ms total ({note})", flush=True)
    return [
        {"title": "planner: time per decision vs obstacles", "plot": "Planner vs obstacles",
         "x": "obstacles", "y": "ms per partial plan", "points": pts_dec,
         "comment": "constant density; ray casts on geometry's grid index should keep this flat"},
        {"title": "planner: whole run vs obstacles", "plot": "Planner vs obstacles",
         "x": "obstacles", "y": "ms per run", "points": pts_tot,
         "comment": "world side grows as sqrt(n), so the path (and decisions) grow as n^0.5"},
    ]


def study_planner_rays(mdle, work, rays, timeout, repeats):
    pts = []
    for k in rays:
        path = os.path.join(work, f"case_rays_{k}.json")
        write(path, circles_case(60, seed=60, eye_rays=k, body_rays=max(2, 2 * (k // 2))))
        t, rc, out, err = best_of([mdle, "run", path, "--json"], repeats, timeout)
        ok, y, note = False, 0, "timeout" if rc == -9 else f"exit {rc}"
        if rc in (0, 1):
            try:
                j = json.loads(out)
                y = j["wall_ms"] / max(1, j["partial_plans"])
                ok = y > 0
                note = ("reached" if j["reached"] else "not reached") + f", {j['partial_plans']} partial plans"
            except Exception as e:  # noqa: BLE001
                note = f"unreadable: {e}"
        pts.append({"x": k, "y": y, "ok": ok, "note": note})
        print(f"[scaling] planner rays={k}: {y} ms/decision ({note})", flush=True)
    return [{"title": "planner: time per decision vs eye rays", "plot": "Planner vs sensor rays",
             "x": "eye rays (body rays alike)", "y": "ms per partial plan", "points": pts,
             "comment": "60 obstacles, 20 x 20 m; linear in rays is the floor"}]


def startup(mdle):
    """Seconds the binary takes to start and exit (loading shared libraries)."""
    return best_of([mdle, "--help"], 5, 60)[0]


def study_executor(mdle, work, lengths, timeout, repeats):
    base = startup(mdle)
    pts = []
    for n in lengths:
        path = os.path.join(work, f"plan_exec_{n}.json")
        write(path, arc_plan(n))
        t, rc, out, err = best_of([mdle, "exec", path], repeats, timeout)
        ok = rc == 0
        y = max(t - base, 1e-6) * 1000
        pts.append({"x": n, "y": y, "ok": ok and t > base, "note": f"exit {rc}, process {t*1000:.1f} ms"})
        print(f"[scaling] exec atoms={n}: {y:.2f} ms (exit {rc})", flush=True)
    return [{"title": "executor: mdle exec vs plan length", "plot": "Executor vs plan length",
             "x": "atoms", "y": "ms (less start-up)", "points": pts, "fit_from": 1000,
             "comment": f"closed-form arcs; start-up {base*1000:.1f} ms subtracted; linear is the floor"}]



def verify_point(mdle, plan, disks, x, label, base, repeats, timeout):
    """One timed `mdle verify` run as a scaling point (start-up `base` subtracted)."""
    t, rc, out, _ = best_of([mdle, "verify", plan, "--disks", disks, "--json"], repeats, timeout)
    verdict = ""
    try:
        verdict = json.loads(out).get("verdict", "")
    except Exception:  # noqa: BLE001
        pass
    y = max(t - base, 1e-6) * 1000
    print(f"[scaling] verify {label}={x}: {y:.1f} ms (exit {rc} {verdict})", flush=True)
    return {"x": x, "y": y, "ok": rc == 0 and t > base, "note": f"exit {rc} {verdict}, process {t*1000:.1f} ms"}

def study_certifier(mdle, work, disk_counts, lengths, timeout, repeats):
    out_studies = []
    base = startup(mdle)
    plan_path = os.path.join(work, "plan_cert_50.json")
    write(plan_path, arc_plan(50))
    pts = []
    for m in disk_counts:
        dpath = os.path.join(work, f"disks_{m}.json")
        write(dpath, disks_doc(m, seed=m))
        pts.append(verify_point(mdle, plan_path, dpath, m, "disks", base, repeats, timeout))
    out_studies.append({"title": "certifier: mdle verify vs disks", "plot": "Certifier",
                        "x": "disks (or atoms)", "y": "ms per verify (less start-up)", "points": pts, "fit_from": 100,
                        "comment": "50 atoms; one covering disk plus disjoint distractors: the certifier's own part is flat (grid index); what grows is reading the disks file, linear in its size (nlohmann's DOM parse, 65% of the instructions at 10,000 disks; docs/PERFORMANCE.md, profiling)"})
    dpath = os.path.join(work, "disks_1.json")
    write(dpath, disks_doc(1, seed=1))
    pts = []
    for n in lengths:
        path = os.path.join(work, f"plan_cert_{n}.json")
        write(path, arc_plan(n))
        pts.append(verify_point(mdle, path, dpath, n, "atoms", base, repeats, timeout))
    out_studies.append({"title": "certifier: mdle verify vs plan length", "plot": "Certifier",
                        "x": "disks (or atoms)", "y": "ms per verify (less start-up)", "points": pts, "fit_from": 30,
                        "comment": "one disk; linear in atoms is the floor"})
    return out_studies


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mdle", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--quick", action="store_true", help="few, small inputs (smoke test)")
    ap.add_argument("--timeout", type=float, default=180)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--only", default="", help="comma list of: obstacles,rays,exec,verify")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    if a.quick:
        obst, rays, execs, disks, lengths = [10, 30], [5, 9], [10, 100], [10, 100], [10, 40]
        a.repeats = 1
    else:
        obst = [10, 30, 100, 300, 1000]
        rays = [3, 9, 27, 81, 243]
        execs = [10, 100, 1000, 10000, 100000]
        disks = [10, 100, 1000, 10000]
        lengths = [10, 30, 100, 300, 1000]
    only = set(a.only.split(",")) if a.only else {"obstacles", "rays", "exec", "verify"}
    studies = []
    if "obstacles" in only:
        studies += study_planner_obstacles(a.mdle, a.work, obst, a.timeout, a.repeats)
    if "rays" in only:
        studies += study_planner_rays(a.mdle, a.work, rays, a.timeout, a.repeats)
    if "exec" in only:
        studies += study_executor(a.mdle, a.work, execs, a.timeout, a.repeats)
    if "verify" in only:
        studies += study_certifier(a.mdle, a.work, disks, lengths, a.timeout, a.repeats)
    write(a.out, {"format": "mdle-scaling/1", "studies": studies})


if __name__ == "__main__":
    main()
