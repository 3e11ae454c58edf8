"""mdle.campaign on a real distributed.LocalCluster, checked row for row against mdle batch."""

import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import mdle
import mdle.campaign
from conftest import mdle_cli

distributed = pytest.importorskip("distributed")

WORLDS = 20
# The figures both sides compute; wall_ms and planner_ms are timings.
FIGURES = ["reached", "status", "path_length", "duration", "plan_length", "performance", "partial_plans",
           "disks", "min_clearance", "collisions", "unsafe_disks", "ratio"]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """20 generated worlds and a list running each twice, as mdle batch reads it."""
    d = tmp_path_factory.mktemp("sweep")
    lines = ["# 20 generated worlds, two runs each"]
    for seed in range(WORLDS):
        mdle.generate_case(seed=seed, width=10, height=8, obstacles=6, max_radius=1.0).save(d / f"world{seed}.json")
        lines.append(f"run world{seed}.json --runs 2 --json")
    (d / "list.txt").write_text("\n".join(lines) + "\n")
    return d


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def batch_rows(stdout):
    """One row per run from mdle batch's JSON lines."""
    rows = []
    for line in stdout.splitlines():
        item = json.loads(line)
        for k, run in enumerate(item["result"]["runs"]):
            rows.append({"item": item["item"], "line": item["line"], "run": k + 1, **run})
    return rows


# A campaign of 20 worlds on two worker processes gives, row for row, mdle batch's figures.
def test_campaign_matches_mdle_batch(sweep, client):
    out = subprocess.run([mdle_cli(), "batch", str(sweep / "list.txt"), "--jobs", "2"],
                         capture_output=True, text=True, check=True).stdout
    expected = batch_rows(out)
    frame = mdle.campaign.run(sweep / "list.txt", client=client, runs=2)
    assert list(frame.columns) == mdle.campaign.COLUMNS
    assert len(frame) == len(expected) == 2 * WORLDS
    assert frame["error"].isna().all(), frame["error"].dropna().tolist()
    for (_, row), want in zip(frame.iterrows(), expected):
        assert (row["item"], row["line"], row["run"]) == (want["item"], want["line"], want["run"])
        for key in FIGURES:
            assert row[key] == want[key], (row["item"], row["run"], key)
    assert set(frame["model"]) == {"unicycle"}
    assert frame["case"].str.endswith(".json").all()
    assert frame["reached"].dtype == bool and frame["path_length"].dtype == np.float64
    assert frame["wall_ms"].gt(0).all() and frame["item_ms"].gt(0).all()


# A bad item is a row with status "error" and its message, not an exception; the others still run.
def test_failures_are_rows(sweep, client, tmp_path):
    lst = tmp_path / "list.txt"
    lst.write_text(f"run {sweep / 'world0.json'} --runs 1\nrun {tmp_path / 'missing.json'}\n"
                   f"exec {mdle_cli()}\n")
    frame = mdle.campaign.run(lst, client=client)
    assert list(frame["status"]) == ["reached", "error", "error"]
    assert "InputError" in frame["error"][1] and "missing.json" in frame["error"][1]
    assert frame["error"][0] is None or pd.isna(frame["error"][0])


# Cases given as objects run `runs` times each; certify=True adds each run's verdict.
def test_case_objects_and_certify(client):
    cases = [mdle.generate_case(seed=s, width=10, height=8, obstacles=6, max_radius=1.0) for s in range(3)]
    frame = mdle.campaign.run(cases, client=client, runs=2, certify=True)
    assert list(frame["run"]) == [1, 2] * 3 and list(frame["item"]) == [0, 0, 1, 1, 2, 2]
    assert frame["verdict"].isin(["certified", "violated", "unknown"]).all()
    first = mdle.plan(cases[1], runs=2)
    assert list(frame["path_length"][2:4]) == [r.path_length for r in first]
    # Planner keys pass through to every case; a bad one is an error row per item.
    short = mdle.campaign.run(cases, client=client, runs=1, max_time=1)
    assert list(short["status"]) == ["time-limit"] * 3
    bad = mdle.campaign.run(cases[:1], client=client, runs=1, bogus=1)
    assert bad["status"][0] == "error" and "planner.bogus" in bad["error"][0]


# python3 -m mdle.campaign LIST --scheduler ADDRESS --out results.csv writes the same rows.
def test_command_line(sweep, client, tmp_path):
    out = tmp_path / "results.csv"
    env = dict(os.environ)
    subprocess.run([sys.executable, "-m", "mdle.campaign", str(sweep / "list.txt"), "--scheduler",
                    client.scheduler.address, "--out", str(out)], check=True, env=env, capture_output=True)
    frame = pd.read_csv(out, float_precision="round_trip")
    direct = mdle.campaign.run(sweep / "list.txt", client=client)
    assert len(frame) == len(direct) == 2 * WORLDS
    for key in ("item", "run", "plan_length", "partial_plans", "status"):
        assert list(frame[key]) == list(direct[key]), key
    np.testing.assert_array_equal(frame["path_length"].to_numpy(), direct["path_length"].to_numpy())
    parquet = subprocess.run([sys.executable, "-m", "mdle.campaign", str(sweep / "list.txt"), "--scheduler",
                              client.scheduler.address, "--out", str(tmp_path / "r.parquet")],
                             env=env, capture_output=True, text=True)
    try:
        import pyarrow  # noqa: F401
        assert parquet.returncode == 0
    except ImportError:
        assert parquet.returncode != 0 and "needs pyarrow" in parquet.stderr
    bad = subprocess.run([sys.executable, "-m", "mdle.campaign", str(tmp_path / "nolist.txt")],
                         env=env, capture_output=True, text=True)
    assert bad.returncode == 2 and "nolist.txt" in bad.stderr


# A Slurm array task runs its shard; the shards' JSON lines merge back into the whole batch.
def test_slurm_array_shards(sweep):
    whole = subprocess.run([mdle_cli(), "batch", str(sweep / "list.txt"), "--jobs", "2"],
                           capture_output=True, text=True, check=True).stdout.splitlines()
    parts = []
    for task in range(3):
        env = dict(os.environ, SLURM_ARRAY_TASK_ID=str(task), SLURM_ARRAY_TASK_COUNT="3")
        lines = subprocess.run([mdle_cli(), "batch", str(sweep / "list.txt"), "--jobs", "2"], env=env,
                               capture_output=True, text=True, check=True).stdout.splitlines()
        assert [json.loads(l)["item"] % 3 for l in lines] == [task] * len(lines)
        parts += lines
    merged = sorted(parts, key=lambda l: json.loads(l)["item"])  # docs/CAMPAIGNS.md's merge

    def strip(value):  # everything but the timings
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in ("wall_ms", "planner_ms")}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    assert [strip(json.loads(l)) for l in merged] == [strip(json.loads(l)) for l in whole]
    assert [json.loads(l)["item"] for l in merged] == list(range(WORLDS))
    # --shard wins over the environment; a bad task id is bad input (exit 2).
    env = dict(os.environ, SLURM_ARRAY_TASK_ID="5", SLURM_ARRAY_TASK_COUNT="3")
    bad = subprocess.run([mdle_cli(), "batch", str(sweep / "list.txt")], env=env, capture_output=True, text=True)
    assert bad.returncode == 2 and "SLURM_ARRAY_TASK_ID" in bad.stderr
    ok = subprocess.run([mdle_cli(), "batch", str(sweep / "list.txt"), "--shard", "0/20"], env=env,
                        capture_output=True, text=True, check=True)
    assert len(ok.stdout.splitlines()) == 1
