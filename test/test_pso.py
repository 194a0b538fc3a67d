# Copyright 2026 boom_planner maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The standard and improved PSO: determinism, Eq. 5-7 readings, and which one does better."""

import numpy as np
import pytest

from boom_planner import pso
from boom_planner.config import (ConfigError, PSOSettings, config_from_params, load_config,
                                 read_parameter_file)
from boom_planner.pso import attraction, inertia, minimise, pulls


READINGS = [("standard", "paper", "times_c")] + [
    ("improved", schedule, eq7) for schedule in ("paper", "half_cosine")
    for eq7 in ("times_c", "instead_of_c", "literal")]


def sphere(x):
    return ((x - 0.3) ** 2).sum(axis=1)


@pytest.mark.parametrize("algorithm,schedule,eq7", READINGS)
def test_same_seed_same_result_bit_for_bit(algorithm, schedule, eq7):
    settings = PSOSettings(algorithm=algorithm, inertia_schedule=schedule, eq7_reading=eq7,
                           particles=20, iterations=60, stall_iterations=0)
    runs = [minimise(sphere, -np.ones(4), np.ones(4), settings, np.random.default_rng(7))
            for _ in range(2)]
    assert runs[0].x.tobytes() == runs[1].x.tobytes()
    assert runs[0].history.tobytes() == runs[1].history.tobytes()
    assert runs[0].nfev == runs[1].nfev == 20 * 61
    other = minimise(sphere, -np.ones(4), np.ones(4), settings, np.random.default_rng(8))
    assert other.x.tobytes() != runs[0].x.tobytes()


def test_converges_on_a_bowl_within_bounds():
    for algorithm in ("improved", "standard"):
        settings = PSOSettings(algorithm=algorithm, particles=30, iterations=200,
                               stall_iterations=0)
        result = minimise(sphere, -np.ones(3), np.ones(3), settings, np.random.default_rng(0))
        np.testing.assert_allclose(result.x, 0.3, atol=1e-3)
        assert np.all(np.diff(result.history) <= 0)      # the best never gets worse


def test_bounds_are_respected_when_the_optimum_lies_outside():
    result = minimise(lambda x: -x.sum(axis=1), np.zeros(2), np.ones(2),
                      PSOSettings(particles=10, iterations=50), np.random.default_rng(0))
    assert np.all(result.personal_best <= 1.0) and np.all(result.personal_best >= 0.0)
    np.testing.assert_allclose(result.x, [1.0, 1.0])


def test_eq5_schedules():
    paper = PSOSettings(inertia_schedule="paper", iterations=150)
    half = PSOSettings(inertia_schedule="half_cosine", iterations=150)
    assert inertia(paper, 0) == pytest.approx(0.729)
    assert inertia(paper, 150) == pytest.approx(0.729 * (1 + np.cos(1.0)) / 2)   # 0.56
    assert inertia(half, 75) == pytest.approx(0.729 / 2)
    assert inertia(half, 150) == pytest.approx(0.0, abs=1e-12)
    assert inertia(PSOSettings(algorithm="standard"), 100) == 0.729


def test_eq7_factor_is_dimensionless_and_falls_with_distance():
    span = np.array([np.pi])
    near, far = attraction(np.array([0.1]), np.zeros(1), span), attraction(span, np.zeros(1),
                                                                           span)
    assert near[0] == pytest.approx((1 - 0.1 / np.pi) ** 2)
    assert far[0] == pytest.approx(0.0)
    degrees = attraction(np.rad2deg([0.1]), np.zeros(1), np.rad2deg(span))
    assert degrees[0] == pytest.approx(near[0])          # same in degrees and radians


def test_each_eq7_reading_gives_the_pulls_its_docstring_equation_says():
    """Memory 0.5 rad from the particle, a 2 rad range, c1 = 1.49, c2 = 1.2."""
    x, p, g, span = np.zeros((1, 1)), np.full((1, 1), 0.5), np.full((1, 1), -1.0), np.array([2.0])
    k_p, k_g = (1 - 0.5 / 2) ** 2, (1 - 1.0 / 2) ** 2                 # 0.5625, 0.25
    literal_p = ((1 - np.rad2deg(0.5)) / np.rad2deg(2.0)) ** 2          # (-27.6 / 114.6)^2
    literal_g = ((1 - np.rad2deg(1.0)) / np.rad2deg(2.0)) ** 2
    expected = {"standard": (1.49, 1.2), "times_c": (1.49 * k_p, 1.2 * k_g),
                "instead_of_c": (k_p, k_g), "literal": (literal_p, literal_g)}
    for reading, (a1, a2) in expected.items():
        algorithm = "standard" if reading == "standard" else "improved"
        eq7 = "times_c" if reading == "standard" else reading
        got = pulls(PSOSettings(algorithm=algorithm, eq7_reading=eq7, c1=1.49, c2=1.2),
                    p, g, x, span)
        assert (got[0][0, 0], got[1][0, 0]) == (pytest.approx(a1), pytest.approx(a2)), reading
    assert literal_p == pytest.approx(0.0582, abs=1e-4)


@pytest.mark.parametrize("algorithm,schedule,eq7", READINGS)
def test_two_steps_follow_the_documented_update(algorithm, schedule, eq7):
    """Two iterations of three particles, recomputed from the module docstring's equations with
    the same random draws.  The objective makes the first step worse (so p stays x0 and the
    cognitive term acts in the second step) and the second better (so p returns x2)."""
    calls = []

    def objective(x):
        calls.append(1)
        return np.full(x.shape[0], {1: 0.0, 2: 1.0, 3: -1.0}[len(calls)])

    lower, upper = np.array([-1.0, 0.0]), np.array([1.0, 4.0])
    settings = PSOSettings(algorithm=algorithm, inertia_schedule=schedule, eq7_reading=eq7,
                           particles=3, iterations=2, stall_iterations=0, c1=1.49, c2=1.3)
    result = minimise(objective, lower, upper, settings, np.random.default_rng(3))

    rng = np.random.default_rng(3)
    span = upper - lower
    x = lower + rng.random((3, 2)) * span
    v = (rng.random((3, 2)) * 2 - 1) * 0.1 * span
    p, g = x.copy(), x[0].copy()               # all tied: the first particle is the best
    for t in range(2):
        r1, r2 = rng.random((3, 2)), rng.random((3, 2))
        if algorithm == "standard":             # Eq. 4
            w, a1, a2 = 0.729, 1.49, 1.3
        else:
            phase = t / 2 * (np.pi if schedule == "half_cosine" else 1.0)
            w = 0.729 * (1 + np.cos(phase)) / 2                        # Eq. 5
            if eq7 == "literal":
                a1 = ((1 - np.rad2deg(abs(p - x))) / np.rad2deg(span)) ** 2
                a2 = ((1 - np.rad2deg(abs(g - x))) / np.rad2deg(span)) ** 2
            else:
                a1 = (1 - abs(p - x) / span) ** 2
                a2 = (1 - abs(g - x) / span) ** 2
                if eq7 == "times_c":
                    a1, a2 = 1.49 * a1, 1.3 * a2
        v = w * v + a1 * r1 * (p - x) + a2 * r2 * (g - x)
        if algorithm == "improved":
            v = np.clip(v, -span / 2, span / 2)                        # Eq. 6
        x = x + v
        v[(x < lower) | (x > upper)] = 0.0
        x = np.clip(x, lower, upper)
    np.testing.assert_allclose(result.personal_best, x, rtol=0, atol=1e-12)
    assert result.history.tolist() == [0.0, 0.0, -1.0]


def test_the_shipped_default_is_the_documented_reading():
    """pso.py's docstring names ``paper`` with ``times_c`` as the default (bench/fig8.md);
    the settings' defaults and both shipped parameter files agree."""
    assert "Default: ``paper`` with ``times_c``" in pso.__doc__
    for settings in (PSOSettings(), load_config("config/paper_sim.yaml").pso,
                     load_config("config/boom_46m.yaml").pso):
        assert (settings.algorithm, settings.inertia_schedule, settings.eq7_reading) == (
            "improved", "paper", "times_c")


def test_an_unknown_reading_is_refused_naming_the_parameter():
    params = read_parameter_file("config/paper_sim.yaml")
    for key in ("pso.eq7_reading", "pso.inertia_schedule"):
        with pytest.raises(ConfigError, match=key.replace(".", r"\.") + ".*not one of"):
            config_from_params({**params, key: "cosine"})
    del params["pso.eq7_reading"]
    with pytest.raises(ConfigError, match=r"pso\.eq7_reading: missing"):
        config_from_params(params)


def test_objective_with_wrong_shape_is_refused_with_a_clear_message():
    with pytest.raises(ValueError, match=r"map \(N, D\) to \(N,\)"):
        minimise(lambda x: x, np.zeros(2), np.ones(2), PSOSettings(particles=5),
                 np.random.default_rng(0))


def test_cancel_stops_the_swarm():
    polls = []

    def cancelled():
        polls.append(1)
        return len(polls) > 4          # let four iterations run

    result = minimise(sphere, -np.ones(2), np.ones(2), PSOSettings(particles=5, iterations=100),
                      np.random.default_rng(0), cancelled=cancelled)
    assert result.message == "cancelled" and result.nit == 4


def test_on_one_basin_the_default_improved_pso_ends_lower_on_every_seed():
    """Fig. 8's claim where it holds (``bench/fig8.md``: within the goal's basin): on a
    single V-shaped basin like Eq. 13's outlet error, over the 6-D joint box of Section 5, the
    default improved PSO ends below the standard PSO from each of 10 shared initial swarms."""
    lower = np.deg2rad([-270.0, 0, 0, 0, 0, 0])
    upper = np.deg2rad([270.0, 90, 180, 180, 200, 240])
    centre = (lower + upper) / 2 + 0.3

    def distance(x):
        return np.linalg.norm(x - centre, axis=1)

    finals = {algorithm: np.array([
        minimise(distance, lower, upper, PSOSettings(algorithm=algorithm, stall_iterations=0),
                 np.random.default_rng(seed)).fun for seed in range(10)])
              for algorithm in ("improved", "standard")}
    assert np.all(finals["improved"] < finals["standard"])
    assert np.median(finals["improved"]) < 0.1 * np.median(finals["standard"])
