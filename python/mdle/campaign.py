"""Campaigns: many runs, verifications or optimisations mapped over a Dask cluster.

``mdle.campaign.run(cases, client=None, runs=2)`` runs the reactive planner
on every case (or every item of an ``mdle batch`` list) on a
``dask.distributed`` client and returns a :class:`pandas.DataFrame`, one row
per run. Failures are recorded in their row (``status`` ``error``, with
``error``), never raised. Without a client it starts a local cluster of the
machine's cores for the call.

From the shell, with the same list ``mdle batch`` reads::

    python3 -m mdle.campaign sweep.txt --scheduler tcp://10.0.0.1:8786 --out results.csv
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

import mdle

__all__ = ["COLUMNS", "Item", "read_list", "items_for", "run", "run_item", "main"]

#: The DataFrame's columns, in order. Per run of a case: the figures of
#: ``mdle run --json``; ``verdict`` / ``min_margin`` for verify items (and for
#: runs with ``certify=True``); ``item_ms`` is the item's wall time on its worker.
COLUMNS = [
    "item", "line", "command", "case", "model", "run", "reached", "status", "path_length",
    "duration", "plan_length", "performance", "partial_plans", "disks", "min_clearance",
    "collisions", "unsafe_disks", "ratio", "wall_ms", "verdict", "min_margin", "item_ms", "error",
]

_COMMANDS = ("run", "exec", "verify", "optimise", "check", "sense", "compile", "recheck")


class Item:
    """One unit of work: an ``mdle`` command line (``run CASE --runs 2``, ``verify PLAN --disks D``...).

    ``index`` is its 0-based position among the items, ``line`` its line in the
    list file (0 for items not from a file), ``args`` the command and its arguments.
    """

    __slots__ = ("index", "line", "args", "case")

    def __init__(self, index: int, line: int, args: Sequence[str], case: Optional["mdle.Case"] = None):
        self.index, self.line, self.args, self.case = index, line, list(args), case

    def __getstate__(self):
        return (self.index, self.line, self.args, self.case)

    def __setstate__(self, state):
        self.index, self.line, self.args, self.case = state

    def __repr__(self) -> str:
        return f"Item({self.index}, line {self.line}: {' '.join(self.args)})"


def _format_of(path: str) -> str:
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError:
        return "?"
    if not text.lstrip().startswith("{"):
        return ""
    try:
        return str(json.loads(text).get("format", ""))
    except ValueError:
        return ""


def read_list(path: Union[str, "os.PathLike[str]"]) -> List[Item]:
    """Reads the list ``mdle batch`` reads: one item a line, ``#`` comments.

    A line is a file (a case runs the planner, a plan executes, a certificate
    is re-checked) or an explicit command (``run case.json --runs 2``,
    ``verify plan.json --disks disks.json``). Paths are relative to the list.

    :raises mdle.InputError: naming the list's line for an unreadable item.
    """
    path = os.fspath(path)
    base = os.path.dirname(path)
    resolve = lambda p: p if os.path.isabs(p) or not base else os.path.join(base, p)
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise _input_error(path, 0, 0, f"cannot read file ({e.strerror})") from None
    items: List[Item] = []
    for number, raw in enumerate(lines, start=1):
        text = raw.strip()
        if not text or text.startswith("#"):
            continue
        words = shlex.split(text)
        column = len(raw) - len(raw.lstrip(" \t")) + 1
        if words[0] in _COMMANDS:
            args = [words[0]] + [resolve(w) if not w.startswith("-") and os.path.exists(resolve(w)) else w
                                 for w in words[1:]]
        else:
            if len(words) != 1:
                raise _input_error(path, number, column,
                                   f"expected a file or a command (run, exec, verify, ...), got '{text}'")
            p = resolve(words[0])
            fmt = _format_of(p)
            if fmt == "?":
                raise _input_error(path, number, column, f"cannot open '{p}'")
            if fmt == "mdle-case/1":
                args = ["run", p]
            elif fmt in ("mdle-cert/1", "mdle-cert/2"):
                args = ["recheck", p]
            elif fmt in ("mdle-plan/1", ""):
                args = ["exec", p]
            else:
                raise _input_error(path, number, column,
                                   f"'{p}' holds '{fmt}': a campaign runs cases, plans and certificates")
        items.append(Item(len(items), number, args))
    return items


def _input_error(file: str, line: int, column: int, message: str) -> "mdle.InputError":
    where = file + (f":{line}" if line else "") + (f":{column}" if column else "")
    e = mdle.InputError(f"{where}: {message}")
    e.message, e.file, e.line, e.column, e.field = message, file, line, column, ""
    return e


def items_for(cases: Union[str, "os.PathLike[str]", Iterable[Any]]) -> List[Item]:
    """The items of a campaign: a list file's (a path), or one ``run`` per case
    (:class:`mdle.Case` objects or paths to ``mdle-case/1`` files)."""
    if isinstance(cases, (str, os.PathLike)):
        return read_list(cases)
    items = []
    for k, c in enumerate(cases):
        if isinstance(c, Item):
            items.append(Item(k, c.line, c.args, c.case))
        elif isinstance(c, mdle.Case):
            items.append(Item(k, 0, ["run", c.file or c.name or f"case {k}"], c))
        else:
            items.append(Item(k, 0, ["run", os.fspath(c)]))
    return items


def _options(args: Sequence[str]) -> Dict[str, Any]:
    """--name value pairs (and --flag) of a command line, with positional words under ''."""
    out: Dict[str, Any] = {"": []}
    k = 0
    while k < len(args):
        a = args[k]
        if a.startswith("--") or (a.startswith("-") and len(a) == 2 and not a[1].isdigit()):
            name = a.lstrip("-")
            if "=" in name:
                name, value = name.split("=", 1)
                out[name] = value
            elif name in ("json", "quiet", "retrace", "reversing"):
                out[name] = True
            elif k + 1 < len(args):
                out[name] = args[k + 1]
                k += 1
            else:
                out[name] = True
        else:
            out[""].append(a)
        k += 1
    return out


def _numbers(text: str) -> List[float]:
    return [float(v) for v in str(text).split(",")]


def _row(item: Item) -> Dict[str, Any]:
    row = {c: None for c in COLUMNS}
    row.update(item=item.index, line=item.line, command=" ".join(item.args))
    return row


def run_item(item: Item, runs: int = 2, optimiser: Optional[str] = None, certify: bool = False,
             budget_ms: int = 10000, planner: Optional[Dict[str, Any]] = None) -> List[Dict[str, Any]]:
    """Runs one item and returns its rows (one per planner run, else one); never raises.

    :param runs: runs of the planner for a ``run`` item without ``--runs``.
    :param certify: also certify each run's executed plan in its certificate disks (``verdict``).
    :param planner: keys of each case's ``planner`` object to override (:func:`mdle.plan`'s options).
    """
    start = time.perf_counter()
    rows: List[Dict[str, Any]] = []
    try:
        command, o = item.args[0], _options(item.args[1:])
        positional = o[""]
        if command == "run":
            case = item.case if item.case is not None else mdle.load_case(positional[0])
            n = int(o.get("runs", runs))
            for k, r in enumerate(mdle.plan(case, runs=n, optimiser=o.get("optimiser", optimiser),
                                            **(planner or {}))):
                row = _row(item)
                row.update({c: r.figures.get(c) for c in COLUMNS if c in r.figures})
                row.update(case=item.args[1] if len(item.args) > 1 else case.name, model=case.model,
                           run=k + 1)
                if certify and r.executed is not None and r.certificate_disks is not None:
                    cert = mdle.verify(r.executed, r.certificate_disks, budget_ms=budget_ms, world=None)
                    row.update(verdict=cert.verdict, min_margin=cert.min_margin)
                rows.append(row)
        elif command == "exec":
            program = mdle.load_program(positional[0])
            world = mdle.load_case(o["case"]) if "case" in o else None
            e = program.execute(world=world, retrace=bool(o.get("retrace", False)), sample_dt=0)
            row = _row(item)
            row.update(case=positional[0], model=program.model, status="done", plan_length=e.length,
                       duration=e.duration, performance=e.performance)
            rows.append(row)
        elif command == "verify":
            program = mdle.load_program(positional[0])
            disks = mdle.Disks.load(o["disks"])
            disturbance = None
            if "disturbance" in o:
                disturbance = {k: float(v) for k, v in (p.split("=", 1) for p in o["disturbance"].split(","))}
            cert = mdle.verify(
                program, disks,
                initial_box=_numbers(o["initial-box"]) if "initial-box" in o else None,
                timing=o.get("timing", "executed"), disturbance=disturbance,
                sensor_error=float(o["sensor-error"]) if "sensor-error" in o else None,
                budget_ms=int(o.get("budget-ms", budget_ms)),
                world=mdle.load_case(o["case"]) if "case" in o else None)
            row = _row(item)
            row.update(case=positional[0], model=program.model, status=cert.verdict, verdict=cert.verdict,
                       min_margin=cert.min_margin)
            rows.append(row)
        elif command == "recheck":
            r = mdle.recheck(positional[0])
            row = _row(item)
            row.update(case=positional[0], status="valid" if r.valid else "invalid", verdict=r.claimed)
            rows.append(row)
        elif command == "optimise":
            program = mdle.load_program(positional[0])
            r = mdle.optimise(program, _numbers(o["target"]),
                              disks=mdle.Disks.load(o["disks"]) if "disks" in o else None,
                              backend=o.get("backend", "ipopt"), tolerance=float(o.get("tolerance", 1e-6)),
                              search_words=int(o.get("search-words", 0)), starts=int(o.get("starts", 8)),
                              time_limit=float(o.get("time-limit", 60)))
            row = _row(item)
            row.update(case=positional[0], model=program.model, status=r.status, plan_length=r.length,
                       duration=r.duration, performance=r.performance,
                       verdict=None if r.certificate == "none" else r.certificate)
            rows.append(row)
        else:
            raise ValueError(f"'{command}' items are not run by mdle.campaign (run, exec, verify, "
                             "recheck, optimise are)")
    except Exception as e:  # recorded in the row, never raised: one bad item must not stop a sweep
        row = _row(item)
        row.update(status="error", error=f"{type(e).__name__}: {e}")
        rows = [row]
    ms = (time.perf_counter() - start) * 1000.0
    for row in rows:
        row["item_ms"] = ms
    return rows


def run(cases: Union[str, "os.PathLike[str]", Iterable[Any]], client: Any = None, runs: int = 2,
        progress: Optional[bool] = None, optimiser: Optional[str] = None, certify: bool = False,
        budget_ms: int = 10000, workers: Optional[int] = None, **options: Any):
    """Runs a campaign on a ``dask.distributed`` client and returns a ``pandas.DataFrame``.

    :param cases: a path to a list file (what ``mdle batch`` reads), or an
        iterable of :class:`mdle.Case` objects or paths to ``mdle-case/1`` files.
    :param client: a ``distributed.Client``; None starts a ``LocalCluster`` of
        ``workers`` processes (default: the machine's cores) for this call.
    :param runs: planner runs per case, for items that do not say (``--runs``).
    :param progress: show Dask's progress bar (default: when stderr is a terminal).
    :param optimiser: the planner's optimiser (default: each case's).
    :param certify: certify each run's executed plan in its disks (``verdict``, ``min_margin``).
    :param budget_ms: the certifier's budget per proof.
    :param options: keys of every case's ``planner`` object to override, as :func:`mdle.plan` takes them.
    :returns: one row per run (per item for other commands), in item order,
        columns :data:`COLUMNS`; a failed item has ``status`` ``error`` and its message in ``error``.
    """
    import pandas as pd
    from distributed import Client, LocalCluster

    items = items_for(cases)
    own = None
    if client is None:
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
        own = client = Client(cluster)
    try:
        futures = client.map(run_item, items, runs=runs, optimiser=optimiser, certify=certify,
                             budget_ms=budget_ms, planner=options, pure=False)
        if progress if progress is not None else sys.stderr.isatty():
            import contextlib
            from distributed import progress as dask_progress
            with contextlib.redirect_stdout(sys.stderr):  # stdout may carry the CSV
                dask_progress(futures)
        rows: List[Dict[str, Any]] = []
        for item, f in zip(items, futures):
            try:
                rows.extend(f.result())
            except Exception as e:  # the worker died: still a row
                row = _row(item)
                row.update(status="error", error=f"{type(e).__name__}: {e}")
                rows.append(row)
    finally:
        if own is not None:
            cluster = own.cluster
            own.close()
            cluster.close()
    return pd.DataFrame(rows, columns=COLUMNS)


def _write(frame, out: Optional[str]) -> None:
    if out is None or out == "-":
        frame.to_csv(sys.stdout, index=False)
    elif out.endswith(".parquet"):
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise SystemExit("mdle.campaign: writing parquet needs pyarrow (Debian 12 has no python3-pyarrow: "
                             "pip install pyarrow), or give --out FILE.csv") from None
        frame.to_parquet(out, index=False)
    elif out.endswith(".csv"):
        frame.to_csv(out, index=False)
    else:
        raise SystemExit(f"mdle.campaign: --out {out}: expects a .csv or .parquet file")


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python3 -m mdle.campaign LIST [--scheduler ADDRESS] [--out FILE.csv|FILE.parquet]``."""
    parser = argparse.ArgumentParser(
        prog="python3 -m mdle.campaign",
        description="Run the items of an mdle batch list on a Dask cluster; one row per run.",
        epilog="Without --scheduler a local cluster of the machine's cores runs the items. "
               "Exit 0 when every item ran, 1 if some item failed (its row says why), 2 for a bad list.")
    parser.add_argument("list", metavar="LIST", help="the file mdle batch reads (one item a line)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--workers", type=int, help="local cluster's worker processes (default: cores)")
    parser.add_argument("--runs", type=int, default=1,
                        help="planner runs for case items without --runs (default 1, as mdle batch)")
    parser.add_argument("--certify", action="store_true", help="certify every run's executed plan")
    parser.add_argument("--out", metavar="FILE", help="results.csv or results.parquet (default: CSV on stdout)")
    parser.add_argument("--progress", action="store_true", help="show Dask's progress bar")
    a = parser.parse_args(argv)
    if a.out is not None and not (a.out.endswith(".csv") or a.out.endswith(".parquet") or a.out == "-"):
        parser.error(f"--out {a.out}: expects a .csv or .parquet file")
    try:
        items = read_list(a.list)
    except mdle.InputError as e:
        print(f"mdle.campaign: {e}", file=sys.stderr)
        return 2
    client = None
    if a.scheduler:
        from distributed import Client
        client = Client(a.scheduler)
    try:
        frame = run(items, client=client, runs=a.runs, certify=a.certify, workers=a.workers,
                    progress=a.progress or None)
    finally:
        if client is not None:
            client.close()
    _write(frame, a.out)
    return 1 if (frame["status"] == "error").any() else 0


if __name__ == "__main__":
    # Run through the package's module, so the tasks Dask ships name
    # mdle.campaign.run_item rather than __main__'s copy.
    from mdle.campaign import main as _main
    sys.exit(_main())
