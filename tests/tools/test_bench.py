"""The match benchmark runs end to end on a short game: it replays the commands the match's cycles
report, times every layer, and checks that the same match played twice is the same game."""

import pytest

from soccer.tools.bench import bench_localization, bench_match


@pytest.mark.slow
def test_the_match_benchmark_times_every_layer_of_a_short_match():
    r = bench_match(half=2.0, seed=0, rounds=2)
    assert r["match"]["sim_seconds"] == pytest.approx(2 * 2.0 + 2 * 1.0)  # two halves, each after a 1 s BeforeKickOff
    assert set(r["cycle_us"]) >= {"world", "perception", "localization", "world model", "decisions", "skills"}
    assert all(v > 0 for v in r["cycle_us"].values())
    assert sum(r["cycle_share"].values()) == pytest.approx(1.0)
    assert r["sim_seconds_per_wall_second"] > 0 and r["world_alone_sim_seconds_per_wall_second"] > 0
    assert r["kernels_backend"] in ("numba", "numpy") and r["localization_backend"] in ("numba", "numpy")
    # the recorded speed is the median of its own untimed plays, as the unrecorded one is
    assert len(r["with_recording_sim_seconds_per_wall_second_rounds"]) == 2
    assert r["with_recording_sim_seconds_per_wall_second"] == pytest.approx(
        sorted(r["with_recording_sim_seconds_per_wall_second_rounds"])[0] / 2
        + sorted(r["with_recording_sim_seconds_per_wall_second_rounds"])[1] / 2
    )


def test_the_localization_benchmark_times_the_kernel_beside_its_reference():
    pytest.importorskip("numba")
    r = bench_localization(particles=(50,), cycles=5, rounds=1, start=False)
    assert set(r["per_update_us"]) == {"numba", "numpy"} and r["agents"] == 22
    assert r["per_update_us"]["numba"][50] > 0 and r["per_update_us"]["numpy"][50] > 0
    assert r["numba_over_numpy"][50] == pytest.approx(r["per_update_us"]["numpy"][50] / r["per_update_us"]["numba"][50])


def test_the_rl_benchmark_times_the_gymnasium_env_alone_and_vectorised_beside_the_world():
    pytest.importorskip("gymnasium")
    from soccer.tools.bench import bench_rl

    r = bench_rl(seconds=2.0, counts=(1, 2))
    assert r["game_seconds"] == pytest.approx(2.0)
    assert r["single"] > 0 and r["world_alone"] > 0
    assert set(r["sync"]) == set(r["async"]) == {1, 2} and all(
        v > 0 for v in [*r["sync"].values(), *r["async"].values()]
    )
    assert r["single_over_world"] == pytest.approx(r["single"] / r["world_alone"])
