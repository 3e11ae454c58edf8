#!/usr/bin/env python3
"""Writes docs/PEERS.md and docs/peers/*.svg from mdle_peers' results.json
and (optionally) bench/scaling's scaling.json. Standard library only."""
import argparse
import json
import math
import os


def pct(values, q):
    """Linear-interpolated percentile (q in [0, 100]) of a non-empty list."""
    v = sorted(values)
    if not v:
        return float("nan")
    k = (len(v) - 1) * q / 100.0
    lo, hi = math.floor(k), math.ceil(k)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and (math.isnan(x) or math.isinf(x))):
        return "–"
    if abs(x) >= 1000:
        return f"{x:,.0f}"
    return f"{x:.{digits}g}"


def planner_rows(results):
    """Per world and planner: success, ratio to the bound, ms per decision, total ms."""
    rows = []
    budgets = [str(b) if not float(b).is_integer() else str(int(b)) for b in results["budgets"]]
    for w in results["worlds"]:
        lb = w["lower_bound"]["value"]
        entry = {"world": w, "lb": lb, "planners": {}}
        m = w.get("mdle")
        if m and m.get("runs"):
            for k, name in enumerate(["mdle_reactive", "mdle_learned"]):
                if k >= len(m["runs"]):
                    continue
                r = m["runs"][k]
                cert = r.get("certificate", {})
                entry["planners"][name] = {
                    "success": [bool(r["reached"])],
                    "ratio": [r["path_length"] / lb] if r["reached"] and lb > 0 else [],
                    "decision_ms": [r["ms_per_decision"]],
                    "total_ms": [r["wall_ms"]],
                    "decisions": r["partial_plans"],
                    "verdict": cert.get("verdict", "missing"),
                    "certified": cert.get("certified_fraction"),
                    "collisions": r.get("collisions", 0),
                }
        elif m:
            entry["mdle_error"] = m.get("error") or f"exit {m.get('exit')}"
        for b in budgets:
            runs = w["ompl"].get(b)
            if runs is None:
                # budgets are stored as printed by C++ ("1", "0.2")
                runs = next((v for k, v in w["ompl"].items() if not k.endswith("_log") and float(k) == float(b)), [])
            name = f"RRT* {b} s"
            entry["planners"][name] = {
                "success": [bool(r["solved"]) for r in runs],
                "ratio": [r["length"] / lb for r in runs if r["solved"] and lb > 0],
                "ratio_simplified": [r["simplified_length"] / lb for r in runs if r["solved"] and lb > 0],
                "decision_ms": [r["time_s"] * 1000 for r in runs],
                "total_ms": [r["time_s"] * 1000 for r in runs],
                "first_ms": [r["first_solution_s"] * 1000 for r in runs if r["first_solution_s"] >= 0],
            }
        rows.append(entry)
    return rows, budgets


def svg_box_plot(path, title, series, ylabel, log=False, ref=None, ref_label=""):
    """series: list of (label, values). A box (quartiles), whiskers (10th-90th), median line, points."""
    W, H, L, R, T, B = 720, 360, 70, 20, 40, 60
    vals = [v for _, vs in series for v in vs if v is not None and v > 0 or (not log and v is not None)]
    if ref is not None:
        vals.append(ref)
    if not vals:
        vals = [1.0]
    lo, hi = min(vals), max(vals)
    if log:
        lo, hi = math.log10(max(lo, 1e-6)), math.log10(max(hi, 1e-6))
        lo, hi = math.floor(lo), math.ceil(hi)
        if hi == lo:
            hi = lo + 1
    else:
        pad = (hi - lo) * 0.08 or 0.1
        lo, hi = lo - pad, hi + pad

    def y(v):
        t = math.log10(max(v, 1e-6)) if log else v
        return T + (H - T - B) * (1 - (t - lo) / (hi - lo))

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" '
           'font-family="Helvetica,Arial,sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{W/2}" y="22" text-anchor="middle" font-size="15">{title}</text>',
           f'<line x1="{L}" y1="{T}" x2="{L}" y2="{H-B}" stroke="black"/>',
           f'<line x1="{L}" y1="{H-B}" x2="{W-R}" y2="{H-B}" stroke="black"/>',
           f'<text transform="translate(16,{(H-B+T)/2}) rotate(-90)" text-anchor="middle">{ylabel}</text>']
    ticks = []
    if log:
        ticks = [10 ** e for e in range(int(lo), int(hi) + 1)]
    else:
        step = 10 ** math.floor(math.log10((hi - lo) / 5))
        for m in (1, 2, 5, 10):
            if (hi - lo) / (step * m) <= 6:
                step *= m
                break
        t = math.ceil(lo / step) * step
        while t <= hi:
            ticks.append(t)
            t += step
    for t in ticks:
        out.append(f'<line x1="{L-4}" y1="{y(t):.1f}" x2="{W-R}" y2="{y(t):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{L-7}" y="{y(t)+4:.1f}" text-anchor="end">{fmt(t)}</text>')
    if ref is not None:
        out.append(f'<line x1="{L}" y1="{y(ref):.1f}" x2="{W-R}" y2="{y(ref):.1f}" stroke="#c33" stroke-dasharray="5,4"/>')
        out.append(f'<text x="{W-R-4}" y="{y(ref)-5:.1f}" text-anchor="end" fill="#c33">{ref_label}</text>')
    n = len(series)
    colours = ["#1f77b4", "#2ca02c", "#ff7f0e", "#d62728", "#9467bd", "#8c564b"]
    slot = (W - L - R) / max(n, 1)
    for i, (label, vs) in enumerate(series):
        cx = L + slot * (i + 0.5)
        vs = [v for v in vs if v is not None and (v > 0 or not log)]
        col = colours[i % len(colours)]
        out.append(f'<text x="{cx:.1f}" y="{H-B+18}" text-anchor="middle">{label}</text>')
        out.append(f'<text x="{cx:.1f}" y="{H-B+34}" text-anchor="middle" fill="#666">n = {len(vs)}</text>')
        if not vs:
            continue
        q1, q2, q3, p10, p90 = pct(vs, 25), pct(vs, 50), pct(vs, 75), pct(vs, 10), pct(vs, 90)
        bw = min(60, slot * 0.5)
        out.append(f'<line x1="{cx:.1f}" y1="{y(p10):.1f}" x2="{cx:.1f}" y2="{y(p90):.1f}" stroke="{col}"/>')
        for p in (p10, p90):
            out.append(f'<line x1="{cx-bw/4:.1f}" y1="{y(p):.1f}" x2="{cx+bw/4:.1f}" y2="{y(p):.1f}" stroke="{col}"/>')
        out.append(f'<rect x="{cx-bw/2:.1f}" y="{y(q3):.1f}" width="{bw:.1f}" height="{max(1.0, y(q1)-y(q3)):.1f}" '
                   f'fill="{col}" fill-opacity="0.25" stroke="{col}"/>')
        out.append(f'<line x1="{cx-bw/2:.1f}" y1="{y(q2):.1f}" x2="{cx+bw/2:.1f}" y2="{y(q2):.1f}" stroke="{col}" stroke-width="2.5"/>')
        for j, v in enumerate(vs):
            jitter = ((j * 37) % 11 - 5) / 5.0 * bw * 0.35
            out.append(f'<circle cx="{cx+jitter:.1f}" cy="{y(v):.1f}" r="2" fill="{col}" fill-opacity="0.6"/>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def svg_loglog(path, title, xlabel, ylabel, curves):
    """curves: list of (label, [(x, y)], slope or None)."""
    W, H, L, R, T, B = 720, 380, 75, 180, 40, 50
    pts = [(x, y) for _, c, _ in curves for x, y in c if x > 0 and y > 0]
    if not pts:
        pts = [(1, 1), (10, 10)]
    xlo, xhi = math.floor(math.log10(min(p[0] for p in pts))), math.ceil(math.log10(max(p[0] for p in pts)))
    ylo, yhi = math.floor(math.log10(min(p[1] for p in pts))), math.ceil(math.log10(max(p[1] for p in pts)))
    xhi, yhi = max(xhi, xlo + 1), max(yhi, ylo + 1)
    X = lambda v: L + (W - L - R) * (math.log10(v) - xlo) / (xhi - xlo)
    Y = lambda v: T + (H - T - B) * (1 - (math.log10(v) - ylo) / (yhi - ylo))
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" '
           'font-family="Helvetica,Arial,sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{(W-R+L)/2}" y="22" text-anchor="middle" font-size="15">{title}</text>',
           f'<rect x="{L}" y="{T}" width="{W-L-R}" height="{H-T-B}" fill="none" stroke="black"/>',
           f'<text x="{(W-R+L)/2}" y="{H-12}" text-anchor="middle">{xlabel}</text>',
           f'<text transform="translate(16,{(H-B+T)/2}) rotate(-90)" text-anchor="middle">{ylabel}</text>']
    for e in range(xlo, xhi + 1):
        out.append(f'<line x1="{X(10**e):.1f}" y1="{T}" x2="{X(10**e):.1f}" y2="{H-B}" stroke="#e4e4e4"/>')
        out.append(f'<text x="{X(10**e):.1f}" y="{H-B+15}" text-anchor="middle">{fmt(10.0**e)}</text>')
    for e in range(ylo, yhi + 1):
        out.append(f'<line x1="{L}" y1="{Y(10**e):.1f}" x2="{W-R}" y2="{Y(10**e):.1f}" stroke="#e4e4e4"/>')
        out.append(f'<text x="{L-6}" y="{Y(10**e)+4:.1f}" text-anchor="end">{fmt(10.0**e)}</text>')
    colours = ["#1f77b4", "#2ca02c", "#ff7f0e", "#d62728", "#9467bd", "#8c564b"]
    for i, (label, c, slope) in enumerate(curves):
        col = colours[i % len(colours)]
        c = [(x, y) for x, y in c if x > 0 and y > 0]
        if len(c) > 1:
            d = " ".join(f"{'M' if j == 0 else 'L'}{X(x):.1f},{Y(y):.1f}" for j, (x, y) in enumerate(c))
            out.append(f'<path d="{d}" fill="none" stroke="{col}" stroke-width="1.8"/>')
        for x, y in c:
            out.append(f'<circle cx="{X(x):.1f}" cy="{Y(y):.1f}" r="3" fill="{col}"/>')
        text = label + (f" (slope {slope:.2f})" if slope is not None else "")
        out.append(f'<rect x="{W-R+10}" y="{T+18*i}" width="12" height="3" fill="{col}"/>')
        out.append(f'<text x="{W-R+26}" y="{T+18*i+5}">{text}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


METHOD = """\
# mdle side by side with OMPL

*Generated by `bench/peers/run.sh` (do not edit by hand; edit `bench/peers/report.py`).*

**Read the figures with this in mind: mdle's reactive planner sees only its
range sensors** (eye, body and tail fans, range `r_max`), discovering the world
as it drives, and plans one partial plan per free disk. **OMPL's RRT\\* is given
the whole map in advance.** The lower bound knows the whole map too.

## Method

- **Worlds**: the bundled cases (`cases/**/*.json`) and N generated worlds
  (`geometry::GenerateCase`, 20 × 20 m, seeds `SEED`..`SEED+N-1`, kept when
  the grid test `ProbablySolvable` and the lower bound's search both find a
  way; every fourth drives the car). Generated cases are written to
  `build-peers/peers/worlds/` and can be rerun with `mdle run`.
- **mdle**: `mdle run CASE --runs 2 --json --out DIR` (first run = *reactive*,
  second = *learned*, with the world model of the first); time per decision =
  `wall_ms / partial_plans`. The certificate is `DIR/certificate.json` (the
  learned run) and, for the first run, that of `mdle run CASE --runs 1 --out
  DIR/run1`; *certified* = share of the executed duration whose atoms the
  certifier proved inside the disks (1 when the verdict is `certified`).
- **OMPL** RRT\\* (`ompl::geometric::RRTstar`, defaults, path-length objective)
  through `ompl::tools::Benchmark`, one run per world and budget (1 s and 5 s),
  with OMPL's default shortcutting afterwards. Unicycle: SE(2) with the
  heading's weight 0, so cost and length are the planar length (the unicycle
  turns in place for free). Car: `ReedsSheppStateSpace`, ρ = L / tan(φ_max).
  A state is valid when the centre's clearance (`geometry::Clearance`) exceeds
  the robot radius; a motion is checked by sphere tracing (each step advances
  by the clearance margin, which the centre cannot lose faster than it moves),
  so no resolution can step over a corner. Goal: the goal disk, any heading.
  RRT\\*'s time per decision is its whole planning time (one decision per
  query); *first* is the first progress sample (every 10 ms) with a solution.
- **Lower bound** (`bench/peers/lower_bound.h`): the exact Euclidean shortest
  path in a free space F' ⊇ F, where F = {p : clearance(p) ≥ r}. F' is the
  complement of convex pieces each inside an obstacle grown by r: the
  obstacle's triangles, a 2r-wide rectangle on each edge, a regular 24-gon
  *inscribed* in the circle of radius r at each vertex, and a 96-gon inscribed
  in each grown circle; walls move in by r. Every path in F lies in F', so
  F''s shortest path (A\\* on the visibility graph of the pieces' vertices;
  pieces shrink by 1e-9 before they block, which only grows F') is no longer
  than F's. Circumscribed polygons would shrink F' and break the bound. To the
  goal disk: d(s, g) − tol when the goal disk lies in F' (a path to q in the
  disk extends by the segment q-g); else min over graph nodes w of
  d(s, w) + |w g| − tol. Car: also the obstacle-free Reeds-Shepp length to
  any pose on the goal circle, by branch and bound over (arc, heading) cells
  with the metric's invariance under rigid motions (a cell's value is at
  least its centre's less the largest length to a pose within the cell's
  half sizes, found by probing); the bound is the larger of the two.
  `mdle_peers --self-test` checks it against closed forms (a disk, a
  corridor, a wall with a too-narrow gap, an empty room, car manoeuvres), and
  every run checks that no path found by anyone is shorter than the bound.
- **Planner Arena**: `docs/peers/*.log` are OMPL benchmark logs (one per
  world and budget, mdle's two runs added as planners `mdle_reactive` and
  `mdle_learned` with `time`, `solved`, `solution length`, `time per
  decision`, `certified fraction`); load them with
  `ompl_benchmark_statistics.py docs/peers/*.log -d peers.db` and open the
  database in Planner Arena.
"""


def summary_table(rows, names):
    lines = ["| planner | success | length / bound: median | 90th pct | per decision: median ms | 90th pct ms | total: median ms | certified (median) |",
             "|---|---|---|---|---|---|---|---|"]
    for name in names:
        succ, ratio, dec, tot, cert = [], [], [], [], []
        for e in rows:
            p = e["planners"].get(name)
            if not p:
                continue
            succ += p["success"]
            ratio += p["ratio"]
            dec += p["decision_ms"]
            tot += p["total_ms"]
            if p.get("certified") is not None:
                cert.append(p["certified"])
        if not succ:
            continue
        lines.append(f"| {name} | {sum(succ)}/{len(succ)} | {fmt(pct(ratio, 50))} | {fmt(pct(ratio, 90))} | "
                     f"{fmt(pct(dec, 50))} | {fmt(pct(dec, 90))} | {fmt(pct(tot, 50))} | "
                     f"{fmt(pct(cert, 50)) if cert else '–'} |")
    return "\n".join(lines)


def world_table(rows, names):
    head = "| world | model | obst. | bound (m) |" + "".join(f" {n} |" for n in names)
    lines = [head, "|---|---|---|---|" + "---|" * len(names)]
    for e in rows:
        w = e["world"]
        cells = []
        for n in names:
            p = e["planners"].get(n)
            if not p:
                cells.append(e.get("mdle_error", "–")[:40] if n.startswith("mdle") else "–")
                continue
            s = sum(p["success"])
            if not s:
                cells.append("failed")
                continue
            r = pct(p["ratio"], 50)
            txt = f"{fmt(r)} · {fmt(pct(p['decision_ms'], 50))} ms"
            if n.startswith("mdle"):
                v = p.get("verdict", "missing")
                c = p.get("certified")
                txt += f" · {v}" + (f" {c:.0%}" if c is not None and v not in ("certified", "missing") else "")
            cells.append(txt)
        lines.append(f"| {w['name']} | {w['model']} | {w['obstacles']} | {fmt(e['lb'], 4)} |" +
                     "".join(f" {c} |" for c in cells))
    return "\n".join(lines)


def fit(points):
    """Least-squares slope and intercept of log y on log x."""
    pts = [(math.log(x), math.log(y)) for x, y in points if x > 0 and y > 0]
    if len(pts) < 2:
        return None, None
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return None, None
    b = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    return b, math.exp(my - b * mx)


def scaling_section(scaling, svg_dir, rel):
    out = ["## Scaling", "",
           "Measured by `bench/scaling/scaling.py` through the command line only "
           "(`mdle run`, `mdle exec`, `mdle verify` on generated inputs), wall "
           "time of the process less that of the smallest input's start-up where "
           "noted; exponents are least-squares slopes on log-log axes over the "
           "listed range (the smallest inputs, where start-up noise dominates, are left out of "
           "the fit where the range says so).", ""]
    out.append("| study | x | y | range | exponent | comment |")
    out.append("|---|---|---|---|---|---|")
    for st in scaling["studies"]:
        pts = [(p["x"], p["y"]) for p in st["points"] if p.get("ok", True) and p["x"] >= st.get("fit_from", 0)]
        b, _ = fit(pts)
        xs = [p[0] for p in pts]
        rng = f"{fmt(min(xs))}–{fmt(max(xs))}" if xs else "–"
        out.append(f"| {st['title']} | {st['x']} | {st['y']} | {rng} | {fmt(b) if b is not None else '–'} | {st.get('comment','')} |")
        st["_slope"] = b
    out.append("")
    groups = {}
    for st in scaling["studies"]:
        groups.setdefault(st.get("plot", st["title"]), []).append(st)
    for g, sts in groups.items():
        name = "scaling_" + "".join(ch if ch.isalnum() else "_" for ch in g.lower()) + ".svg"
        svg_loglog(os.path.join(svg_dir, name), g, sts[0]["x"], sts[0]["y"],
                   [(s["title"], [(p["x"], p["y"]) for p in s["points"] if p.get("ok", True)], s["_slope"]) for s in sts])
        out.append(f"![{g}]({rel}/{name})")
        out.append("")
    for st in scaling["studies"]:
        out.append(f"<details><summary>{st['title']}: data</summary>\n")
        out.append(f"| {st['x']} | {st['y']} | note |")
        out.append("|---|---|---|")
        for p in st["points"]:
            out.append(f"| {fmt(p['x'])} | {fmt(p['y'])} | {p.get('note','')} |")
        out.append("\n</details>\n")
    if scaling.get("notes"):
        out.append(scaling["notes"])
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    ap.add_argument("--scaling")
    ap.add_argument("--doc", required=True)
    ap.add_argument("--svg-dir", required=True)
    ap.add_argument("--command", default="bench/peers/run.sh")
    args = ap.parse_args()
    with open(args.results) as f:
        results = json.load(f)
    os.makedirs(args.svg_dir, exist_ok=True)
    rel = os.path.relpath(args.svg_dir, os.path.dirname(os.path.abspath(args.doc)))
    rows, budgets = planner_rows(results)
    names = ["mdle_reactive", "mdle_learned"] + [f"RRT* {b} s" for b in budgets]
    doc = [METHOD.replace("SEED", str(results.get("seed", 1))), "## Results", "",
           f"Command: `{args.command}` — OMPL {results.get('ompl_version','?')}, "
           f"{len(results['worlds'])} worlds, budgets {', '.join(budgets)} s, "
           f"{results.get('ompl_runs', 1)} RRT\\* run(s) per world and budget. "
           f"Paths shorter than the lower bound: {results.get('bound_violations', 0)}.", "",
           "**mdle sees only its sensors; RRT\\* and the bound know the map.**", "",
           "### Summary", "", summary_table(rows, names), "",
           "Success counts runs (RRT\\*: exact solutions in the goal disk; mdle: "
           "`reached`). Length ratios are over successful runs only. "
           "RRT\\*'s lengths are its own paths before OMPL's shortcutting; after "
           "shortcutting (median):"]
    for b in budgets:
        n = f"RRT* {b} s"
        rs = [v for e in rows for v in e["planners"].get(n, {}).get("ratio_simplified", [])]
        fs = [v for e in rows for v in e["planners"].get(n, {}).get("first_ms", [])]
        doc.append(f"{n}: {fmt(pct(rs, 50))} (90th pct {fmt(pct(rs, 90))}); first solution after "
                   f"{fmt(pct(fs, 50))} ms median, {fmt(pct(fs, 90))} ms 90th pct.")
        doc.append("")
    series = []
    for n in names:
        series.append((n, [v for e in rows for v in e["planners"].get(n, {}).get("ratio", [])]))
    svg_box_plot(os.path.join(args.svg_dir, "length_ratio.svg"), "Path length over the lower bound",
                 series, "length / lower bound", ref=1.2, ref_label="target 1.2")
    series = []
    for n in names:
        series.append((n, [v for e in rows for v in e["planners"].get(n, {}).get("decision_ms", [])]))
    budget1 = 1000.0 * float(budgets[0]) if budgets else 1000.0
    svg_box_plot(os.path.join(args.svg_dir, "decision_time.svg"), "Planning time per decision",
                 series, "ms (log scale)", log=True, ref=budget1 / 100,
                 ref_label=f"1/100 of the {budgets[0] if budgets else 1} s budget")
    doc += [f"![length over bound]({rel}/length_ratio.svg)", "",
            f"![time per decision]({rel}/decision_time.svg)", "",
            "### Per world", "",
            "Each cell: median length / bound · median time per decision · (mdle) certificate "
            "verdict and certified share.", "", world_table(rows, names), ""]
    if args.scaling and os.path.exists(args.scaling):
        with open(args.scaling) as f:
            doc.append(scaling_section(json.load(f), args.svg_dir, rel))
    with open(args.doc + ".tmp", "w") as f:
        f.write("\n".join(doc) + "\n")
    os.replace(args.doc + ".tmp", args.doc)


if __name__ == "__main__":
    main()
