"""The standard and improved PSO: determinism, Eq. 5-7 readings, and which one does better."""

from dataclasses import replace

import numpy as np
import pytest

from boom_planner.config import PSOSettings, load_config
from boom_planner.planner import Planner
from boom_planner.pso import attraction, inertia, minimise

SECTION5_START = np.deg2rad([0, 60, 150, 150, 162, 150])
SECTION5_GOAL = np.array([30.0, 0.0, 20.0])   # paper (30, 20, 0), y up


def sphere(x):
    return ((x - 0.3) ** 2).sum(axis=1)


def test_same_seed_same_result_bit_for_bit():
    settings = PSOSettings(particles=20, iterations=60, stall_iterations=0)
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


def _swarm_histories(config, seeds=20):
    """Best-fitness histories of the swarm alone from the paper's uniform initial swarm (the
    planner's warm start already holds the solution nearest the start on this case)."""
    planner = Planner(config)
    settings = replace(config.pso, stall_iterations=0)
    histories = []
    for seed in range(seeds):
        fitness = planner.fitness(SECTION5_START, SECTION5_GOAL)
        histories.append(minimise(fitness, planner.boom.joint_min, planner.boom.joint_max,
                                  settings, np.random.default_rng(seed)).history)
    return np.array(histories)


def test_improved_pso_converges_faster_on_section5():
    """Fig. 8's first claim, as far as it holds robustly (median over 20 seeds): the improved
    PSO is ahead after 25 and 50 iterations.  (At the full 150 iterations the standard PSO ends
    a few per cent lower on this case, and lower still among obstacles; ``bench/`` reports the
    sizes.)"""
    config = load_config("config/paper_sim.yaml")
    improved = np.median(_swarm_histories(config.with_algorithm("improved")), axis=0)
    standard = np.median(_swarm_histories(config.with_algorithm("standard")), axis=0)
    assert improved[25] < standard[25]
    assert improved[50] < standard[50]
