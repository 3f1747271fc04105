"""Studies at scale: kinds of study split into seeded tasks, run serially, in processes or
on Dask, their results streamed to Parquet and resumable.

`kinds` (what a study is, the registry), `store` (Parquet files, the manifest),
`engine` (where tasks run, `run_study`), and the kinds: `generalisation` (chapter 4's
teams on random layouts), `scaling` (model sizes and solve costs as worlds grow) and
`people` (the robot against realistic people, and teams of several people).
"""

from __future__ import annotations

from atepomdp.experiment.studies.engine import Engine, StudyRun, run_study
from atepomdp.experiment.studies.generalisation import GeneralisationStudy
from atepomdp.experiment.studies.kinds import StudyKind, Task, kind_named, kinds, register
from atepomdp.experiment.studies.people import PeopleStudy, RobustnessStudy
from atepomdp.experiment.studies.store import StudyStore, read_results

__all__ = [
    "Engine",
    "GeneralisationStudy",
    "PeopleStudy",
    "RobustnessStudy",
    "StudyKind",
    "StudyRun",
    "StudyStore",
    "Task",
    "kind_named",
    "kinds",
    "read_results",
    "register",
    "run_study",
]
