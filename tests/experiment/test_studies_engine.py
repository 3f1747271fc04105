"""The study runner: the same rows serially, in processes and on a 2-worker Dask
LocalCluster (loopback); resuming an interrupted run; the Parquet schema; a task's rows
equal the simulation's own for that layout; the manifest guard; the engines' names."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest

from atepomdp.errors import ExperimentError
from atepomdp.experiment.grid import Configuration, configuration_seed
from atepomdp.experiment.studies import Engine, GeneralisationStudy, StudyStore, run_study
from atepomdp.experiment.studies.engine import _distributed
from atepomdp.experiment.studies.store import arrow_schema, read_results
from atepomdp.layouts.generator import random_layout
from atepomdp.simulation.loop import SimulationConfig, simulate

TINY = GeneralisationStudy(
    layouts=4,
    episodes=2,
    seed=5,
    sizes=(3, 4),
    objects=(2, 3),
    teams=("none", "random", "distance", "ate-d"),
)


class Interrupt(Exception):
    """Stands for a kill in the middle of a run."""


def interrupt_after(count: int):
    """An on_done that interrupts the run once `count` tasks have run."""
    seen = []

    def on_done(task, how):
        if how == "ran":
            seen.append(task.key)
            if len(seen) >= count:
                raise Interrupt

    return on_done


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> Path:
    """The tiny study run serially: its folder."""
    out = tmp_path_factory.mktemp("serial")
    run_study(TINY, StudyStore(out, TINY))
    return out


def test_a_task_is_the_simulation_of_its_layout(serial):
    rows = read_results(serial / "generalisation.parquet")
    task = TINY.tasks()[2]
    p = task.params
    layout = random_layout(p["rows"], p["cols"], p["objects"], p["starts"], seed=p["layout_seed"])
    mine = rows[rows["task"] == task.key]
    assert set(mine["layout"]) == {layout.name}
    for team, belief in (("random", ""), ("ate-d", "full")):
        config = Configuration(layout.name, "arranged", team, belief, 1)
        frame = simulate(
            layout,
            SimulationConfig(
                team=team,
                belief=belief or None,
                order="arranged",
                episodes=2,
                seed=configuration_seed(5, config),
                method=TINY.method,
            ),
        )
        got = mine[
            (mine["team"] == team) & (mine["belief"] == belief) & (mine["order"] == "arranged")
        ]
        for column in ("episode", "teammate", "tasks", "thinking", "total_time", "collisions"):
            assert got[column].tolist() == frame[column].tolist(), column


def test_schema_and_task_order(serial):
    path = serial / "generalisation.parquet"
    schema = pq.read_schema(path)
    assert schema.names == TINY.column_names()
    assert schema.equals(arrow_schema(TINY))
    rows = read_results(path)
    assert list(dict.fromkeys(rows["task"])) == [t.key for t in TINY.tasks()]
    assert rows["episode"].dtype == "int64" and rows["total_time"].dtype == "int64"
    # every configuration of every layout, two episodes each
    per_task = rows.drop_duplicates(["task", "order", "team", "belief", "episode"]).groupby("task")
    configs = len(TINY.configurations("x"))
    assert (per_task.size() == 2 * configs).all()


def test_processes_give_the_same_bytes(serial, tmp_path):
    run_study(TINY, StudyStore(tmp_path, TINY), Engine("processes", 2))
    assert (tmp_path / "generalisation.parquet").read_bytes() == (
        serial / "generalisation.parquet"
    ).read_bytes()


def test_dask_local_cluster_same_results_and_resume(serial, tmp_path):
    engine = Engine("dask", 2)  # a LocalCluster of two workers on 127.0.0.1
    with pytest.raises(Interrupt):
        run_study(TINY, StudyStore(tmp_path, TINY), engine, on_done=interrupt_after(1))
    store = StudyStore(tmp_path, TINY)
    first = store.done()
    assert 1 <= len(first) < 4
    assert not (tmp_path / "generalisation.parquet").exists()  # not complete yet
    again = run_study(TINY, store, engine)
    assert again.resumed == len(first) and again.ran == 4 - len(first)
    assert {k for k, how in again.how.items() if how == "ran"} == {
        t.key for t in TINY.tasks()
    } - first
    assert (tmp_path / "generalisation.parquet").read_bytes() == (
        serial / "generalisation.parquet"
    ).read_bytes()


def test_dask_scheduler_address(serial, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        engine = Engine.parse(cluster.scheduler_address)
        assert engine.address == cluster.scheduler_address
        run_study(TINY, StudyStore(tmp_path, TINY), engine)
    assert (tmp_path / "generalisation.parquet").read_bytes() == (
        serial / "generalisation.parquet"
    ).read_bytes()


def test_an_unreachable_scheduler_is_a_clear_error(tmp_path):
    with pytest.raises(ExperimentError, match="cannot reach the Dask scheduler at tcp://127"):
        run_study(TINY, StudyStore(tmp_path, TINY), Engine("dask", 1, "tcp://127.0.0.1:9", 1.0))


def test_serial_resume_runs_only_what_is_missing(serial, tmp_path):
    with pytest.raises(Interrupt):
        run_study(TINY, StudyStore(tmp_path, TINY), on_done=interrupt_after(2))
    assert len(StudyStore(tmp_path, TINY).done()) == 2
    again = run_study(TINY, StudyStore(tmp_path, TINY))
    assert (again.ran, again.resumed) == (2, 2)
    pd.testing.assert_frame_equal(
        read_results(tmp_path / "generalisation.parquet"),
        read_results(serial / "generalisation.parquet"),
    )


def test_more_layouts_reuse_the_done_ones(serial, tmp_path):
    smaller = GeneralisationStudy(**{**TINY.__dict__, "layouts": 2})
    run_study(smaller, StudyStore(tmp_path, smaller))
    grown = run_study(TINY, StudyStore(tmp_path, TINY))
    assert (grown.ran, grown.resumed) == (2, 2)
    assert (tmp_path / "generalisation.parquet").read_bytes() == (
        serial / "generalisation.parquet"
    ).read_bytes()


def test_a_folder_of_other_parameters_is_refused(serial):
    other = GeneralisationStudy(**{**TINY.__dict__, "episodes": 3})
    with pytest.raises(ExperimentError, match=r"other parameters.*episodes=2"):
        run_study(other, StudyStore(serial, other))


@pytest.mark.parametrize(
    ("scheduler", "jobs", "expected"),
    [
        (None, None, Engine("dask", 2)),
        ("local", None, Engine("dask", 2)),
        ("local:3", None, Engine("dask", 3)),
        ("tcp://10.0.0.5:8786", None, Engine("dask", 1, "tcp://10.0.0.5:8786")),
        (None, 1, Engine("serial")),
        (None, 4, Engine("processes", 4)),
    ],
)
def test_engine_names(scheduler, jobs, expected):
    assert Engine.parse(scheduler, jobs) == expected


@pytest.mark.parametrize(
    ("scheduler", "jobs", "message"),
    [
        ("local:2", 2, "not both"),
        ("local:x", None, "expected local"),
        ("cluster", None, "expected local"),
        ("tcp://host", None, "tcp://HOST:PORT"),
        ("tcp://:99", None, "tcp://HOST:PORT"),
        ("local:0", None, "at least 1"),
    ],
)
def test_bad_engine_names(scheduler, jobs, message):
    with pytest.raises(ExperimentError, match=message):
        Engine.parse(scheduler, jobs)


def test_missing_dask_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ExperimentError, match=r"atepomdp\[studies\].*--jobs"):
        _distributed()
