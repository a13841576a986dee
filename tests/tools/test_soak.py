"""Two simulated minutes of the soak: seeded random play, checked after every cycle (the long run is
`soccer soak --minutes 600`)."""

import pytest

from soccer.tools.soak import CHECKS, soak


@pytest.mark.slow
def test_two_minutes_of_random_play_break_nothing():
    r = soak(2.0, seed=7)
    assert r["minutes"] >= 2.0 and r["cycles"] >= 600
    assert r["counts"] == dict.fromkeys(CHECKS, 0), r["errors"]
    assert r["illegal_messages_refused"] == r["illegal_messages_offered"] > 0
