"""mdle from Python in one page: plan on a case, certify the run, draw it to PNG.

    PYTHONPATH=build/python python3 examples/python/quickstart.py --out quickstart.png

Runs the reactive planner twice on the paper's Fig. 5 world (the second run
learns from the first), certifies the last run's executed plan inside the
obstacle-free disks it sensed, re-checks the certificate, and plots the world,
the disks and both runs with matplotlib (no display needed).
"""

import argparse
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

import mdle  # noqa: E402

CASES = pathlib.Path(os.environ.get("MDLE_CASES_DIR", pathlib.Path(__file__).resolve().parents[2] / "cases"))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default=str(CASES / "paper_fig5.json"), help="an mdle-case/1 file")
    parser.add_argument("--out", default="quickstart.png", help="the picture to write")
    a = parser.parse_args()

    case = mdle.load_case(a.case)
    runs = mdle.plan(case, runs=2)
    for k, r in enumerate(runs, start=1):
        print(f"run {k}: {r.status}, path {r.path_length:.3f} m, |pi| {r.plan_length}, "
              f"Pi {r.performance:.3f}, {r.partial_plans} partial plans")
    last = runs[-1]
    if last.executed is None:
        print("no executed plan to certify", file=sys.stderr)
        return 1
    cert = mdle.verify(last.executed, last.certificate_disks)
    check = mdle.recheck(cert)
    print(f"certificate: {cert.verdict} (min margin {cert.min_margin}), re-check valid: {check.valid}")

    fig, ax = plt.subplots(figsize=(7, 7))
    x0, y0, x1, y1 = case.bounds
    ax.add_patch(Polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], fill=False, lw=2))
    for ob in case.to_json()["world"]["obstacles"]:
        if "polygon" in ob:
            ax.add_patch(Polygon(ob["polygon"], color="0.5"))
        else:
            ax.add_patch(Circle(ob["circle"]["center"], ob["circle"]["radius"], color="0.5"))
    disks = last.certificate_disks
    for (cx, cy), rho in zip(disks.centres, disks.radii):
        ax.add_patch(Circle((cx, cy), rho, fill=False, color="tab:green", lw=0.6, alpha=0.6))
    for k, r in enumerate(runs, start=1):
        ax.plot(r.trajectory[:, 1], r.trajectory[:, 2], lw=2 if k == len(runs) else 1, label=f"run {k}")
    gx, gy, tol = case.goal
    ax.add_patch(Circle((gx, gy), tol, fill=False, color="tab:red", lw=2))
    ax.plot(*case.start[:2], "ko")
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_title(f"{case.name}: {last.status}, certificate {cert.verdict}")
    ax.legend(loc="upper left")
    fig.savefig(a.out, dpi=80)
    print(f"picture: {a.out}")
    return 0 if last.reached and cert.ok and check.valid else 1


if __name__ == "__main__":
    sys.exit(main())
