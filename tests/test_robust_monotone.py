"""The full robust verdict (plan and predicted deviations, not only the robust plane) against
enlarging the set, on nested pairs near thesis path 2's payload limit: a larger set never turns a
refused path trackable. (Not proven, docs/robustness.md §6; scripts/check_monotone.py runs the
broader version.)"""

from __future__ import annotations

import numpy as np
import pytest

from pmsing.path import load_path
from pmsing.uncertainty import parse_uncertainty
from pmsing.uncertainty.robust_analysis import robust_verify


#: Seeds whose set A is refused (seeds 0 … 4 of this draw: A refused for 1 and 4; for 0 and 3 A is
#: trackable and B refused, for 2 both trackable — pairs that cannot violate the property).
SEEDS_A_REFUSED = [1, 4]


@pytest.mark.parametrize("seed", SEEDS_A_REFUSED)
def test_a_larger_set_never_turns_a_refused_path_trackable(planar, seed):
    rng = np.random.default_rng(seed)
    # Around Example 16's set and just above the 2.58 kg payload limit it has on path 2.
    a = [rng.uniform(0.05, 0.1), rng.uniform(0.5, 1.0), rng.uniform(1.5, 3.0), rng.uniform(2.7, 3.6)]
    b = [x * (1 + g) for x, g in zip(a, rng.uniform(0, 0.2, 4))]

    def uset(v):
        return parse_uncertainty({"mass_scale": [1.0, 1.0 + v[0]],
                                  "damping": {"revolute": [0.0, v[1]], "prismatic": [0.0, v[2]]},
                                  "payload": {"mass": [0.0, v[3]]}})

    path = load_path("thesis:2")
    small = robust_verify(planar, path, uset(a), 2e-3, 1000)
    large = robust_verify(planar, path, uset(b), 2e-3, 1000)
    assert not small.robust_trackable, f"seed {seed}: A is accepted now ({small.reason}); choose seeds whose A is refused"
    assert not large.robust_trackable, (a, b, large.reason)
