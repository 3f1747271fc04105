"""The Bayes filter against posteriors worked out by hand; impossible observations and
unknown names are clear signals."""

from __future__ import annotations

import numpy as np
import pytest

from atepomdp.errors import BeliefError, ImpossibleObservation
from atepomdp.pomdp.belief import DiscreteUpdater
from atepomdp.pomdp.examples import corridor, tiger


def test_tiger_posterior_matches_bayes_by_hand():
    m = tiger()
    up = DiscreteUpdater(m)
    b = up.update(np.array([0.5, 0.5]), "listen", "tiger-left")
    assert b == pytest.approx([0.85, 0.15])
    b = up.update(b, "listen", "tiger-left")
    assert b == pytest.approx([0.85**2 / (0.85**2 + 0.15**2), 0.15**2 / (0.85**2 + 0.15**2)])
    # opening resets: the posterior is uniform whatever is heard
    assert up.update(b, "open-left", "tiger-right") == pytest.approx([0.5, 0.5])
    assert up.probability(np.array([0.5, 0.5]), 0, 0) == pytest.approx(0.5)


def test_impossible_observation_is_a_signal_not_nan():
    m = corridor(cells=3)
    up = DiscreteUpdater(m)
    b = np.zeros(5)
    b[m.state_index("cell-1")] = 1.0  # certainly in the middle of the corridor ...
    with pytest.raises(ImpossibleObservation) as caught:
        up.update(b, "right", "goal")  # ... so one step right cannot reach a goal
    assert caught.value.action == "right" and caught.value.observation == "goal"
    assert np.array_equal(caught.value.belief, b)
    assert up.probability(b, "right", "goal") == 0.0


def test_unknown_names_are_reported():
    up = DiscreteUpdater(tiger())
    with pytest.raises(BeliefError, match="no observation named 'roar'"):
        up.update(np.array([0.5, 0.5]), "listen", "roar")
    with pytest.raises(BeliefError, match="out of range"):
        up.update(np.array([0.5, 0.5]), 7, 0)
