"""How sure the §4.3 verdicts are: the findings' tests on reruns drawn from the episodes.

A verdict counts yes/no over many cases, and two verdicts match only with the same count,
so at 20 episodes a verdict can change with the episodes alone. Two resamplings measure
how much, each drawing every configuration's episodes again with replacement:

- *ours*: our episodes as they are (as many as we ran): how often our verdict comes out
  again, and how often the dissertation's does under our rules;
- *the dissertation's numbers*: our episodes moved and scaled, per configuration and
  metric, to the dissertation's mean and σ, then 20 drawn (its episodes): how often a
  reproduction whose every configuration had the dissertation's numbers would give the
  dissertation's own verdict. The episodes keep our shape, so a team's total time and
  collisions stay tied as they are in one episode (Random's total − collisions is the
  Human team's, eq. 4.1's line at c = 0); a metric of σ 0 on either side stays at the
  dissertation's mean.

The second is the bar a faithful reproduction meets on average, and a flattering one: it
takes the dissertation's printed numbers for the truth, though they are a draw of 20
episodes too. Two faithful reruns, both drawn around the same numbers, share fewer
verdicts (``faithful_pairs``: the sum over findings of each verdict's share squared).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np
import pandas as pd

from atepomdp.experiment.sweep import team_episodes
from atepomdp.report.fidelity import DISSERTATION_EPISODES, finding_cases
from atepomdp.report.findings import FINDINGS, Finding, verdict
from atepomdp.report.findings.framework import Summary
from atepomdp.report.summaries import SUMMARY_KEYS

#: reruns per resampling in the report
DRAWS = 200

#: the per-episode metrics the findings read, with their (metric, teammate) in the tables
METRICS: dict[str, tuple[str, str]] = {
    "total_time": ("total_time", ""),
    "collisions": ("collisions", ""),
    "robot_tasks": ("tasks", "robot"),
    "robot_thinking": ("thinking", "robot"),
}


@dataclass(frozen=True)
class FindingSpread:
    """One finding's verdicts and how often each resampling gives them."""

    claim: str
    ours: str  # our verdict
    theirs: str  # the verdict on the dissertation's own numbers
    ours_again: float  # share of our reruns that give our verdict
    ours_theirs: float  # share of our reruns that give the dissertation's verdict
    faithful: float  # share of reruns with the dissertation's numbers that give its verdict


@dataclass(frozen=True)
class VerdictSpread:
    """Every finding's spread, and per rerun how many verdicts match the dissertation's."""

    findings: list[FindingSpread]
    draws: int
    ours_matches: np.ndarray  # per rerun of ours
    faithful_matches: np.ndarray  # per rerun with the dissertation's numbers
    faithful_pairs: float  # verdicts two independent faithful reruns share, on average


@dataclass(frozen=True)
class _Episodes:
    """Each configuration's episodes, padded into one (configuration × episode × metric)
    array in `METRICS` order, with each configuration's count."""

    keys: list[tuple[str, str, str, str]]
    padded: np.ndarray
    counts: np.ndarray

    @classmethod
    def stacked(cls, keys: list[tuple[str, str, str, str]], values: list[np.ndarray]) -> _Episodes:
        """The per-configuration arrays ``values`` padded once, for every rerun."""
        counts = np.array([len(v) for v in values], dtype=int)
        padded = np.zeros((len(values), counts.max(initial=1), len(METRICS)))
        for c, episodes in enumerate(values):
            padded[c, : len(episodes)] = episodes
        return cls(keys, padded, counts)

    @classmethod
    def of(cls, results: pd.DataFrame) -> _Episodes:
        """The episodes of ``results`` (the c = 1 rows when it holds several costs)."""
        if "collision_cost" in results.columns and results["collision_cost"].nunique() > 1:
            results = results[results["collision_cost"] == 1]
        team = team_episodes(results)[[*SUMMARY_KEYS, "episode", "total_time", "collisions"]]
        robot = results[results["teammate"] == "robot"][
            [*SUMMARY_KEYS, "episode", "tasks", "thinking"]
        ].rename(columns={"tasks": "robot_tasks", "thinking": "robot_thinking"})
        merged = team.merge(robot, on=[*SUMMARY_KEYS, "episode"], how="left")
        keys, values = [], []
        for key, group in merged.groupby(SUMMARY_KEYS, sort=False):
            keys.append(tuple(str(k) for k in key))
            values.append(group[list(METRICS)].to_numpy(dtype=float))
        return cls.stacked(keys, values)  # type: ignore[arg-type]

    def moved_to(self, tables: pd.DataFrame) -> _Episodes:
        """These episodes moved and scaled to the dissertation's mean and σ of each
        configuration and metric (population σ, as its tables and our z read it); the
        configurations the tables lack are left out."""
        means = tables[tables["statistic"] == "mean"]
        sds = tables[tables["statistic"] == "sd"]
        index = [*SUMMARY_KEYS, "teammate", "metric"]
        mean_of = means.set_index(index)["value"].to_dict()
        sd_of = sds.set_index(index)["value"].to_dict()
        keys, values = [], []
        for key, padded, count in zip(self.keys, self.padded, self.counts, strict=True):
            if (*key, "", "total_time") not in mean_of:
                continue
            episodes = padded[:count]
            moved = episodes.copy()
            for j, (metric, teammate) in enumerate(METRICS.values()):
                mean = mean_of.get((*key, teammate, metric), np.nan)
                if pd.isna(mean):
                    continue  # N/A in the tables (a team without a robot): ours stays
                column = episodes[:, j]
                spread = column.std()
                sd = float(sd_of.get((*key, teammate, metric), 0.0))
                scale = sd / spread if spread > 0 else 0.0
                moved[:, j] = float(mean) + (column - column.mean()) * scale
            keys.append(key)
            values.append(moved)
        return _Episodes.stacked(keys, values)

    def rerun(self, rng: np.random.Generator, size: int | None = None) -> pd.DataFrame:
        """One rerun: ``size`` episodes (default: as many as each has) drawn with
        replacement per configuration, summarised as `summarise_results` does."""
        counts = self.counts
        sizes = counts if size is None else np.full(len(counts), size)
        picked = (rng.random((len(counts), sizes.max(initial=1))) * counts[:, None]).astype(int)
        drawn = self.padded[np.arange(len(counts))[:, None], picked]
        used = (np.arange(picked.shape[1]) < sizes[:, None])[:, :, None]
        means = np.where(used, drawn, 0.0).sum(axis=1) / sizes[:, None]
        squares = np.where(used, drawn[:, :, :1] ** 2, 0.0).sum(axis=1)[:, 0] / sizes
        keys = np.array(self.keys, dtype=object).reshape(-1, len(SUMMARY_KEYS))
        frame = pd.DataFrame({name: keys[:, i] for i, name in enumerate(SUMMARY_KEYS)})
        frame["total"] = means[:, 0]
        frame["total_sd"] = np.sqrt(np.maximum(squares - means[:, 0] ** 2, 0.0))
        frame["collisions"] = means[:, 1]
        frame["robot_tasks"] = means[:, 2]
        frame["robot_thinking"] = means[:, 3]
        return frame


def verdict_spread(
    results: pd.DataFrame,
    tables: pd.DataFrame,
    draws: int = DRAWS,
    seed: int = 0,
    findings: tuple[Finding, ...] = FINDINGS,
) -> VerdictSpread:
    """How often reruns of our episodes, and of episodes with the dissertation's numbers,
    give our verdicts and the dissertation's (``draws`` reruns each, seeded).

    Args:
        results: our per-episode rows (the episodes compared with the tables).
        tables: the transcribed tables.
        draws: reruns per resampling.
        seed: the resampling's seed.
        findings: the findings to test.

    Returns:
        The spread of each finding, and the matching verdicts of every rerun.
    """
    ours = _Episodes.of(results)
    faithful = ours.moved_to(tables)
    as_run = {f.key: (verdict(a), verdict(b)) for f, a, b in finding_cases(results, tables)}
    mine = [as_run[f.key][0] for f in findings]
    theirs = [as_run[f.key][1] for f in findings]
    rng = np.random.default_rng(seed)
    again, mine_theirs, kept = (np.zeros(len(findings)) for _ in range(3))
    seen: list[Counter[str]] = [Counter() for _ in findings]
    ours_matches, faithful_matches = np.zeros(draws, int), np.zeros(draws, int)
    for d in range(draws):
        rerun = Summary.of(ours.rerun(rng))
        ideal_rerun = Summary.of(faithful.rerun(rng, DISSERTATION_EPISODES))
        ran = [verdict(f.test(rerun)) for f in findings]
        ideal = [verdict(f.test(ideal_rerun)) for f in findings]
        again += [a == b for a, b in zip(ran, mine, strict=True)]
        mine_theirs += [a == b for a, b in zip(ran, theirs, strict=True)]
        kept += [a == b for a, b in zip(ideal, theirs, strict=True)]
        for counter, found in zip(seen, ideal, strict=True):
            counter[found] += 1
        ours_matches[d] = sum(a == b for a, b in zip(ran, theirs, strict=True))
        faithful_matches[d] = sum(a == b for a, b in zip(ideal, theirs, strict=True))
    spread = [
        FindingSpread(f.claim, m, t, again[i] / draws, mine_theirs[i] / draws, kept[i] / draws)
        for i, (f, m, t) in enumerate(zip(findings, mine, theirs, strict=True))
    ]
    pairs_shared = sum((n / draws) ** 2 for counter in seen for n in counter.values())
    return VerdictSpread(spread, draws, ours_matches, faithful_matches, pairs_shared)
