"""What the evidence shows about each kind of cell that stays outside 2 SE.

A `Departure` names a group of cells (by team, belief, metric, order and layout) and says
what the tables, the text and our runs show about it; the fidelity section prints each
group that still has cells outside 2 SE, with those cells. The timing study has its own
finding (`timing_finding`), written from the study's numbers. Each group adds what its
teams do over every placement the None and Human rows allow (`placement_bounds`, from the
runs of scripts/bound_teams.py shipped with the package), and the Distance groups what
every other reading of the Distance rule does (`distance_readings`, from the runs of
scripts/distance_readings.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources

import pandas as pd

from atepomdp.report.fidelity import cell_label


@dataclass(frozen=True)
class Departure:
    """A group of cells and what the evidence shows about them."""

    key: str
    title: str
    where: Callable[[pd.DataFrame], pd.Series]
    evidence: str
    readings: str = ""  # the order whose readings of the Distance rule bear on the group

    def covers(self, cells: pd.DataFrame) -> pd.Series:
        """Which of ``cells`` (rows of `fidelity_cells`) belong to the group."""
        if cells.empty:
            return pd.Series(False, index=cells.index)
        return self.where(cells).reindex(cells.index, fill_value=False).astype(bool)


def _is(cells: pd.DataFrame, **fields: str | tuple[str, ...]) -> pd.Series:
    """Rows whose fields have the given value (or one of the given values)."""
    mask = pd.Series(True, index=cells.index)
    for name, value in fields.items():
        allowed = value if isinstance(value, tuple) else (value,)
        mask &= cells[name].isin(allowed)
    return mask


OFF_SAMPLE = ("5x5a", "5x5b", "5x5c", "6x6", "7x7")

DEPARTURES: tuple[Departure, ...] = (
    Departure(
        "distance-arranged",
        "Distance in arranged order, off Sample",
        lambda c: _is(c, team="distance", order="arranged", layout=OFF_SAMPLE),
        "The dissertation's rule for arranged order (the only candidate is the next task of "
        "the order still on the robot's list, inferred once the person is within distance "
        "1; the robot then takes the task after it) gives all eight Distance numbers of "
        "table 4.2 exactly, and it collides only when its list is stale: a person who "
        "finished a task while the robot acted. The dissertation's Distance collides 1.3 to "
        "4.35 times per episode off Sample and thinks longer, which its text puts down to "
        "'the human simply walking past an object' and objects close together: a robot "
        "that also takes other objects of its list for the person's. On Sample such a "
        "robot would take B for the person's task while the person walks A → D along the "
        "top row (horizontal first, through B's cell), and lose the even splits of table "
        "4.2. No one reading gives table 4.2 and the collisions of tables 4.6–4.8, 4.11 and "
        "4.12; we keep the one the text states and table 4.2 confirms.",
        readings="arranged",
    ),
    Departure(
        "distance-random",
        "Distance in random order, off Sample",
        lambda c: _is(c, team="distance", order="random", layout=OFF_SAMPLE),
        "With 'less than a threshold' and no condition on the distance shrinking, an "
        "object within distance 2 of the start cell is inferred in step 1, while the person "
        "still thinks (5x5B's C, next to H: the text's 'the robot may perceive the human's "
        "intention to be that object'), so our robot thinks about one step per task and "
        "finishes early. The dissertation's Distance thinks 3.3 to 9.2 steps off Sample. "
        "The text gives no second threshold and Sample's 4.00 ± 0.00 needs threshold 3 "
        "(or, with the distance shrinking, 4 or 5); "
        "the geometry of 5x5A, 5x5C, 6x6 and 7x7 is only weakly determined "
        "(docs/layouts.md), so part of this may be the placement of the objects near H.",
        readings="random",
    ),
    Departure(
        "d-totals",
        "ATE-POMDP (D) total time",
        lambda c: _is(c, team="ate-d", metric="total_time"),
        "The dissertation's D teams take longer than their robot's thinking and acting "
        "explain: on Sample total = thinking + acting + 1 in both orders, where S's "
        "total is its thinking + acting. No timing rule consistent with the text gives "
        "that step together with the 40 even splits (next section); off Sample the same "
        "extra time shows as totals 1 to 4 steps above ours, with the person doing more of "
        "the work than ours does in random order (on 5x5C, 6x6 and 7x7 about 2 steps more "
        "acting under b_partial).",
    ),
    Departure(
        "b-full",
        "The ATE teams under b_full",
        lambda c: _is(c, belief="full"),
        "Under b_full every robot acts only with certainty (the rewards make it optimal, "
        "and no indication before certainty was counted). The dissertation's b_full totals "
        "exceed both teammates' busy time (Sample D: 20.9 against the person's 17.0 and the "
        "robot's 16.1), so its b_full robots lose time our timing does not have; its "
        "collisions in 6x6 and 7x7 (1.4 and 0.9) come from the person taking the robot's "
        "task first, which a robot selecting in the step of certainty does less often.",
    ),
    Departure(
        "ate-work",
        "ATE-POMDP thinking and collisions",
        lambda c: _is(
            c, team=("ate-d", "ate-s"), belief="partial", metric=("thinking", "collisions")
        ),
        "Under b_partial the robot counts the person's moves, so its thinking time is set by "
        "where the trajectories part: the cells and labels of 5x5A, 5x5C, 6x6 and 7x7, "
        "which the None and Human rows leave open and the fit narrows only partly "
        "(docs/layouts.md). A collision of a certain robot is a race: the person, thinking "
        "first, takes the task the robot selects in that step, or the robot's model is of "
        "the wrong perspective after the person did a task the robot never saw. On Sample, "
        "whose layout is known, table 4.2's D thinks 0.6 steps less in arranged order than "
        "table 4.1's in random order (6.40 ± 0.73 against 7.00 ± 0.45); ours holds the same "
        "tasks in its belief in both orders (the text gives no rule by which the order "
        "narrows it), so it thinks alike in both and never less than 7 steps on Sample.",
    ),
)


#: how sure the reconstructed layouts are (docs/layouts.md has the candidates and scores
#: of scripts/fit_layouts.py)
LAYOUT_CONFIDENCE: dict[str, str] = {
    "sample": "known exactly (objects in the corners, H in the centre).",
    "5x5a": "fits the None/Human rows (one of 28,236 unlabelled placements that do) and "
    "keeps the prose; of the placements scored with every team (two local searches' and 40 "
    "drawn at random, docs/layouts.md) it is the most likely in three seeds (χ² 278 to 298 "
    "over 102 cells, against 358 to 776 for the earlier choices). Moderate: a few hundred "
    "of the thousands of fitting placements were run with the robot teams.",
    "5x5b": "the None/Human rows nearly determine its distances (144 unlabelled "
    "placements fit). Of the 216 labelled placements that fit and keep the prose (C next "
    "to H and nearer it than any other object, a first move of its own for each object), "
    "every one screened with every team, it is the most likely in three seeds (χ² 398 to "
    "403 over 102 cells, against 555 to 575 for the earlier choice). Good within the "
    "prose; drawn placements that break it (A, not C, nearest H) score better still (368 "
    "and 385).",
    "5x5c": "fits the None/Human rows (one of 13,108) and keeps the prose; χ² 403 to 432 "
    "in three seeds, against 498 to 510 for the earlier choice and 890 to 985 for the "
    "first reconstruction. Moderate; the labels of A, C and D are not determined (swaps "
    "stay within the seeds' spread).",
    "6x6": "the first reconstruction; the best drawn placement ties with it in three seeds "
    "(χ² 703 to 742 against 712 to 745 over 102 cells) and has the same exact None mean "
    "(30.2, near the edge of both tables' 2 SE). Low: the None/Human rows admit many "
    "classes.",
    "7x7": "the first reconstruction; the fit's best alternative ties with it within "
    "the seeds' spread (1030–1085 against 1043–1096). Low.",
}


def _shipped(name: str, **options: object) -> pd.DataFrame:
    """A table of atepomdp/data, written by one of the scripts (its header line says which)."""
    text = resources.files("atepomdp.data").joinpath(name)
    with resources.as_file(text) as path:
        return pd.read_csv(path, comment="#", keep_default_na=False, **options)


#: the fields that name a cell's row in the placement bounds
BOUND_KEY = ["layout", "order", "team", "belief", "metric"]


def load_placement_bounds() -> pd.DataFrame:
    """The robot teams' cells over placements that fit the None and Human rows, per cell
    (atepomdp/data/placement_bounds.csv, written by scripts/bound_teams.py)."""
    return _shipped("placement_bounds.csv", dtype={"table": str})


def placement_bounds(cells: pd.DataFrame, bounds: pd.DataFrame) -> str:
    """What the robot teams do over the placements the None and Human rows allow, for
    the departing ``cells`` that were run so: those no placement brings within 2 SE (the
    rules depart, not the reconstruction) and those some placements do; "" if none."""
    keyed = bounds.set_index(BOUND_KEY)
    ruled, open_, counts, known = [], [], [], 0
    for row in cells.itertuples(index=False):
        key = tuple(getattr(row, name) for name in BOUND_KEY)
        if key not in keyed.index:
            known += row.layout == "sample"
            continue
        bound = keyed.loc[key]
        label = f"{row.table} {cell_label(row.team, row.belief, row.metric)}"
        counts.append(int(bound["placements"]))
        if int(bound["within"]) == 0:
            ruled.append(f"{label} {bound['low']:.2f}–{bound['high']:.2f} against {row.theirs:.2f}")
        else:
            open_.append(f"{label} on {int(bound['within'])} of {int(bound['placements'])}")
    if not counts:
        return ""
    low, high = min(counts), max(counts)
    runs = f"{low}" if low == high else f"{low} to {high}"
    parts = [
        f"Run on {runs} placements per layout drawn at random among those whose exact None "
        "and Human rows fit both tables' (any labels; the text's hints on closeness not "
        "imposed; `scripts/bound_teams.py`; Distance on more placements than the ATE teams, "
        "whose models must be solved):"
    ]
    if ruled:
        verb = "stays" if len(ruled) == 1 else "stay"
        parts.append(
            f"{len(ruled)} of these cells {verb} outside 2 SE on every placement, so the rules, "
            "not the reconstruction, make them depart (our range over the placements against "
            f"the dissertation's): {'; '.join(ruled)}."
        )
    if open_:
        parts.append(
            f"{'The other' if ruled else 'All'} {len(open_)} come within 2 SE on some "
            f"placements: {'; '.join(open_)}. A different layout may explain those found on "
            "many; at 20 episodes a cell 3 SE off in truth still lands within 2 SE about one "
            "time in six, so a few placements in 40 are no evidence."
        )
    if known:
        cell_s = "cell" if known == 1 else "cells"
        parts.append(f"The {known} Sample {cell_s} here had no draw: that layout is known.")
    return " ".join(parts)


def _drawn_within(cells: pd.DataFrame, bounds: pd.DataFrame) -> pd.Series:
    """On how many drawn placements (``bounds``, the rows of `load_placement_bounds`)
    each of ``cells`` lies within 2 SE; -1 where none was drawn (Sample's, whose layout
    is known)."""
    keyed = bounds.set_index(BOUND_KEY)["within"]
    keys = cells[BOUND_KEY].itertuples(index=False, name=None)
    return pd.Series(
        [int(keyed.loc[key]) if key in keyed.index else -1 for key in keys],
        index=cells.index,
    )


def _every_reading_out(cells: pd.DataFrame, placed_cells: pd.DataFrame) -> pd.Series:
    """Which of ``cells`` are Distance cells that no reading of the rule keeping Sample's
    cells brings within 2 SE on any drawn placement (``placed_cells``)."""
    never = placed_cells[placed_cells["within"].astype(int) == 0]
    keys = set(zip(never["order"], never["table"].astype(str), never["metric"], strict=True))
    return pd.Series(
        [
            team == "distance" and (order, str(table), metric) in keys
            for team, order, table, metric in zip(
                cells["team"], cells["order"], cells["table"], cells["metric"], strict=True
            )
        ],
        index=cells.index,
        dtype=bool,
    )


def departures_in_sum(
    cells: pd.DataFrame,
    groups: list[tuple[Departure, pd.DataFrame]],
    rest: pd.DataFrame,
    bounds: pd.DataFrame,
    placed_cells: pd.DataFrame,
) -> list[str]:
    """The departing cells of each group counted by what the draws show: outside 2 SE on
    every placement drawn (the rules depart), within on some (the lost layout may explain
    them), or on Sample, whose layout is known; then the share within 2 SE of the cells left
    once the first kind is set aside. ``cells`` are the rows of `fidelity_cells`,
    ``groups`` the departures with their cells, ``rest`` the departing cells of no group;
    [] when no cell departs."""
    rows = [(departure.title, mine) for departure, mine in groups]
    if not rest.empty:
        rows.append(("Other cells", rest))
    if not rows:
        return []
    lines = [
        "| departure | outside 2 SE | on every placement drawn | of them, for every reading "
        "of Distance | within on some placement | on Sample (layout known) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    totals = [0] * 5
    for title, mine in rows:
        drawn = _drawn_within(mine, bounds)
        ruled = drawn == 0
        counts = [
            len(mine),
            int(ruled.sum()),
            int((ruled & _every_reading_out(mine, placed_cells)).sum()),
            int((drawn > 0).sum()),
            int((drawn < 0).sum()),
        ]
        totals = [a + b for a, b in zip(totals, counts, strict=True)]
        lines.append(f"| {title} | " + " | ".join(map(str, counts)) + " |")
    lines.append("| all | " + " | ".join(f"**{n}**" for n in totals) + " |")
    within, left = len(cells) - totals[0], len(cells) - totals[1]
    lines += [
        "",
        f"{totals[1]} of the {totals[0]} departing cells stay outside 2 SE on every placement "
        "drawn, under this reproduction's rules, so the rules, not the reconstruction, make "
        f"them depart ({totals[2]} of them under every reading of the Distance rule that "
        f"keeps Sample's cells, too). Set aside, they leave {within} of {left} cells "
        f"({within / left:.0%}) within 2 SE. The {totals[3]} that some placement brings "
        "within 2 SE depend on where the objects are, which the lost figures showed and the "
        "tables pin down only in part; each group below says on how many placements.",
        "",
    ]
    return lines


def load_fidelity_seeds() -> pd.DataFrame:
    """The fidelity cells within 2 SE per layout, placement and seed, for the shipped
    layouts and the drawn placements that brought most robot cells within 2 SE
    (atepomdp/data/fidelity_seeds.csv, written by scripts/fidelity_seeds.py)."""
    return _shipped("fidelity_seeds.csv")


#: the share of cells within 2 SE that the reproduction is held to
HEADLINE_BAR = 0.8


def headline_over_placements(cells: pd.DataFrame, seeds: pd.DataFrame) -> list[str]:
    """How far the count of cells within 2 SE moves with the seed and with the placements
    tried (``seeds``, the rows of `load_fidelity_seeds`), so a headline below the bar is
    read against what the placements could give, those that keep what the text says of
    the layouts apart; [] unless ``cells`` (the rows of `fidelity_cells`) are of the
    layouts counted there."""
    if seeds.empty or set(seeds["layout"]) != set(cells["layout"]):
        return []
    shipped = seeds[seeds["shipped"]].groupby("seed")["within"].sum()
    medians = seeds.groupby(["layout", "placement", "keeps_prose"])["within"].median()
    medians = medians.reset_index()
    best_any = medians.groupby("layout")["within"].max()
    best_text = medians[medians["keeps_prose"]].groupby("layout")["within"].max()
    best_text = best_text.reindex(best_any.index, fill_value=0)
    drawn = int(seeds[~seeds["shipped"]].groupby("layout")["placement"].nunique().max())
    bar = math.ceil(HEADLINE_BAR * len(cells) - 1e-9)
    first, last = int(shipped.index.min()), int(shipped.index.max())
    text = [
        f"Not all at once. Over seeds {first} to {last}, at the reproduction's 20 episodes, "
        f"the shipped layouts bring a median of {shipped.median():g} of {len(cells)} cells "
        f"within 2 SE ({shipped.min()} to {shipped.max()}; {HEADLINE_BAR:.0%} is {bar}). "
        f"Taking for each layout whichever of its shipped placement and {drawn} drawn ones "
        "(among those whose None and Human rows fit, run with every team) does best over "
        f"those seeds (a choice flattered by the same seeds) gives {best_any.sum():g}"
    ]
    breaking = best_any[best_any > best_text]
    if breaking.empty:
        reach = "reaches" if best_any.sum() >= bar else "does not reach"
        text.append(f"; so the best choice among the placements tried {reach} {bar}")
    else:
        broken = ", ".join(
            f"{name} {best_any[name]:g} against {best_text[name]:g}" for name in breaking.index
        )
        reach = "reaches" if best_text.sum() >= bar else "does not reach"
        plural = "s" if len(breaking) > 1 else ""
        text.append(
            f", and {best_text.sum():g} among those that keep what the text says of the "
            "layouts (docs/layouts.md, sections 2 and 4; the best placement breaks it on "
            f"{len(breaking)} layout{plural}: {broken}); so the best choice that keeps the "
            f"text {reach} {bar}"
        )
    text.append(" under these rules (`scripts/fidelity_seeds.py`; docs/layouts.md, section 6).")
    return ["".join(text), ""]


def load_distance_readings() -> pd.DataFrame:
    """Distance's cells under every reading of its rule, one row per reading
    (atepomdp/data/distance_readings.csv, written by scripts/distance_readings.py)."""
    return _shipped("distance_readings.csv")


def load_distance_readings_cells() -> pd.DataFrame:
    """Distance's cells off Sample over the readings that keep Sample's cells and the drawn
    placements, per cell (atepomdp/data/distance_readings_cells.csv, written by
    scripts/distance_readings.py)."""
    return _shipped("distance_readings_cells.csv", dtype={"table": str})


def load_distance_readings_placed() -> pd.DataFrame:
    """The readings of the Distance rule that keep Sample's cells, on drawn placements of
    the layouts off Sample, one row per reading
    (atepomdp/data/distance_readings_placed.csv, written by scripts/distance_readings.py)."""
    return _shipped("distance_readings_placed.csv")


def distance_readings(
    order: str,
    readings: pd.DataFrame,
    cells: pd.DataFrame,
    placed: pd.DataFrame | None = None,
    placed_cells: pd.DataFrame | None = None,
) -> str:
    """What the other readings of the Distance rule do in ``order``: how many keep
    Sample's cells within 2 SE, the most cells off Sample any of them brings within 2 SE,
    and (arranged order) the most collisions any reading makes, against the
    dissertation's (its mean off Sample, from ``cells``, the rows of `fidelity_cells`);
    then the same for the readings that keep Sample with each layout on its best drawn
    placement (``placed``), and the cells none of them brings within 2 SE on any placement
    (``placed_cells``); "" without readings of that order."""
    part = readings[readings["order"] == order]
    if part.empty:
        return ""
    collisions = _is(cells, team="distance", order=order, layout=OFF_SAMPLE, metric="collisions")
    theirs = float(cells.loc[collisions, "theirs"].mean())
    ours = part[part["ours_rule"].astype(bool)].iloc[0]
    fit = part[part["sample_within"] == part["sample_cells"]]
    episodes = int(part["episodes"].iloc[0])
    parts = [
        f"Every reading of the rule the text leaves open in {order} order ({len(part)}: the "
        "distance Manhattan, Euclidean or Chebyshev; every threshold that admits other cells; "
        "the distance shrinking or not"
        + (
            "; the next task of the order or any task of the list as candidates"
            if order == "arranged"
            else "; the inferred task leaving the robot's list or not"
        )
        + f") was run on the shipped layouts with {episodes} episodes per configuration "
        f"(`scripts/distance_readings.py`). {len(fit)} keep Sample's {int(ours['sample_cells'])} "
        "cells within 2 SE"
    ]
    if not fit.empty:
        best = fit.loc[fit["off_within"].idxmax()]
        parts[0] += (
            f"; the best of them brings {int(best['off_within'])} of the "
            f"{int(best['off_cells'])} cells off Sample within 2 SE ({best['reading']}), "
            f"this reproduction's own reading {int(ours['off_within'])} at these episodes"
        )
    widest = part.loc[part["off_within"].idxmax()]
    if not fit.empty and widest["off_within"] == fit["off_within"].max():
        parts[0] += ", and no reading brings more."
    else:
        parts[0] += (
            f"; no reading brings more than {int(widest['off_within'])} ({widest['reading']}, "
            f"Sample {int(widest['sample_within'])} of {int(widest['sample_cells'])})."
        )
    if order == "arranged":
        most = part.loc[part["off_collisions"].idxmax()]
        kept = f"{fit['off_collisions'].max():.2f}" if not fit.empty else "none"
        parts.append(
            f"Off Sample the dissertation's Distance collides {theirs:.2f} times per episode on "
            f"average; the most any reading gives is {most['off_collisions']:.2f} "
            f"({most['reading']}, Sample {int(most['sample_within'])} of "
            f"{int(most['sample_cells'])}), and among those that keep Sample {kept}."
        )
    mine = placed[placed["order"] == order] if placed is not None else pd.DataFrame()
    if not mine.empty:
        parts.append(
            _placed_readings(mine, ours["reading"], int(part["off_cells"].iloc[0]), theirs)
        )
    seen = placed_cells[placed_cells["order"] == order] if placed_cells is not None else None
    if seen is not None and not seen.empty:
        parts.append(_never_within(seen))
    return " ".join(parts)


def _placed_readings(placed: pd.DataFrame, ours: str, cells: int, theirs: float) -> str:
    """The readings that keep Sample, each layout on the drawn placement that suits each
    best (``placed``, one order's rows): the most cells within 2 SE of any, ``ours``'s, and
    in arranged order the most collisions against the dissertation's mean (``theirs``)."""
    count, episodes = int(placed["placements"].min()), int(placed["episodes"].iloc[0])
    totals = placed.groupby("reading", sort=False).agg(
        within=("best_within", "sum"), collisions=("most_collisions", "mean")
    )
    best = totals["within"].idxmax()
    text = (
        f"Letting each layout off Sample take, for each of the {len(totals)} readings that "
        f"keep Sample, whichever of {count} placements (`scripts/bound_teams.py`'s first "
        f"{count} draws among those whose exact None and Human rows fit) brings most of its "
        f"cells within 2 SE, at {episodes} episodes (so the best of {count} is flattered by "
        f"chance): the most is {int(totals.loc[best, 'within'])} of {cells} ({best})"
    )
    if ours in totals.index:
        text += f", this reproduction's own reading {int(totals.loc[ours, 'within'])}"
    text += "."
    if placed["order"].iloc[0] == "arranged":
        text += (
            " The most collisions any of them makes off Sample, each layout on the placement "
            f"where it collides most, is {totals['collisions'].max():.2f} per episode on "
            f"average, against the dissertation's {theirs:.2f}."
        )
    return text


def _never_within(seen: pd.DataFrame) -> str:
    """The cells (one order's rows of the placed cells) that no reading brings within 2 SE
    on any placement, and those that hardly any run does (fewer than 1 in 100)."""

    def label(row: pd.Series) -> str:
        name = f"{row['table']} {cell_label('distance', '', row['metric'])}"
        return f"{name} {row['low']:.2f}–{row['high']:.2f} against {row['theirs']:.2f}"

    never = [label(r) for _, r in seen.iterrows() if int(r["within"]) == 0]
    rare = [
        f"{label(r)} ({int(r['within'])} of {int(r['runs'])} runs)"
        for _, r in seen.iterrows()
        if 0 < int(r["within"]) < int(r["runs"]) / 100
    ]
    if not never and not rare:
        return "Every cell comes within 2 SE for some reading on some placement."
    text = []
    if never:
        text.append(
            "None of these readings brings these cells within 2 SE on any of the placements "
            f"(our range over them all): {'; '.join(never)}."
        )
    if rare:
        text.append(f"Fewer than 1 run in 100 brings these: {'; '.join(rare)}.")
    return " ".join(text)


def unexplained() -> str:
    """What the report says of a departing cell no group covers."""
    return (
        "These cells belong to no group above; at 20 episodes about 1 cell in 20 lies "
        "outside 2 SE by chance alone (`--fidelity-episodes` tells which stay)."
    )


def timing_finding(timing: pd.DataFrame) -> str:
    """What the timing study shows, with its numbers."""

    def row(timing_name: str, team: str, order: str) -> pd.Series:
        """The study's row of one timing and run."""
        chosen = timing[
            (timing["timing"] == timing_name)
            & (timing["team"] == team)
            & (timing["order"] == order)
        ]
        return chosen.iloc[0]

    late = row("same-step-late-start", "ate-d", "random")
    same = row("same-step", "ate-d", "random")
    loaded = row("next-step-model-step", "ate-d", "arranged")
    nxt = row("next-step", "ate-d", "arranged")
    return (
        "Acting in the step after certainty, after the person's turn in it (`next-step`, "
        "the order l. 761 describes), loses the last task whenever the person's two "
        "remaining trajectories share the move the robot first sees. On Sample the robot's "
        "second phase starts at step 11 with the person 3 moves into its second task; if "
        "its two remaining trajectories share their 4th move, certainty comes at step 12, "
        "when the person collects a 5-move task, and the person, thinking first at step 13, "
        "takes the robot's task. The diagonal trajectory's 4th move is horizontal or "
        "vertical, so it always shares it with one neighbour's: in arranged order, where "
        "the robot's first task is the order's second, 1 episode in 6 is lost whatever the "
        f"trajectories ((5/6)²⁰ = 2.6% for 20 of 20; here even {nxt['even']:.3f}), and "
        "with the random order's 1 in 8 (our robot takes the nearest task, ties by name) "
        "the 40 of 40 has a chance of about 0.2%. Selecting in "
        "the step of certainty and indicating in the next (`same-step`, l. 645 and 759) "
        f"never loses it (even {same['even']:.3f}) and keeps S's total at its thinking + "
        f"acting, but D's extra step is {same['extra']:.2f}, not 1. Booking D's first step, "
        "in which the person thinks and there is nothing to see, as no thinking "
        f"(`same-step-late-start`) gives the extra {late['extra']:.2f} and the even splits "
        "only by moving a step out of thinking time: D thinks "
        f"{late['thinking']:.2f} against the dissertation's 7.0 ± 0.45, and the total "
        f"({late['total']:.2f}) does not move. A robot truly one step later would start its "
        "second phase with the person 4 moves in, where the two neighbours' trajectories "
        "both end in `collect` and cannot be told apart, and lose the last task whenever "
        f"its first task was the diagonal one (`next-step-model-step`: even "
        f"{loaded['even']:.3f}). So no timing consistent with the text gives D's thinking, "
        "its total and its 40 even splits at once: the dissertation's step is real in its "
        "totals but not in its thinking or acting. We keep `same-step`, which gives the "
        "splits and S's identity."
    )
