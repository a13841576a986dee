"""The match benchmark runs end to end on a short game: it replays the commands the match's cycles
report, times every layer, and checks that the same match played twice is the same game."""

import pytest

from soccer.tools.bench import bench_match


@pytest.mark.slow
def test_the_match_benchmark_times_every_layer_of_a_short_match():
    r = bench_match(half=2.0, seed=0, rounds=2)
    assert r["match"]["sim_seconds"] == pytest.approx(2 * 2.0 + 2 * 1.0)  # two halves, each after a 1 s BeforeKickOff
    assert set(r["cycle_us"]) >= {"world", "perception", "localization", "world model", "decisions", "skills"}
    assert all(v > 0 for v in r["cycle_us"].values())
    assert r["sim_seconds_per_wall_second"] > 0 and r["world_alone_sim_seconds_per_wall_second"] > 0
