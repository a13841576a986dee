"""A game's fingerprint is what refactorings are checked against: the same seed gives the same one,
and anything that changes the game changes it."""

import dataclasses

from soccer.tools import fingerprint as fp


def test_a_seed_decides_the_fingerprint_and_the_fingerprint_sees_the_game(monkeypatch):
    one = fp.fingerprint("chaser", "chaser", 2, 0, "event", 6.0)
    assert fp.fingerprint("chaser", "chaser", 2, 0, "event", 6.0) == one
    assert fp.fingerprint("chaser", "chaser", 2, 1, "event", 6.0) != one
    assert fp.fingerprint("chaser", "chaser", 2, 0, "mujoco", 6.0) != one
    # the same seed with players 1 % heavier (they run at the ball): another game, another fingerprint
    draw = fp.GameConfig.draw

    def heavier(seed):
        config = draw(seed)
        return dataclasses.replace(
            config, bodies=dataclasses.replace(config.bodies, agent_mass=config.bodies.agent_mass * 1.01)
        )

    monkeypatch.setattr(fp.GameConfig, "draw", heavier)
    assert fp.fingerprint("chaser", "chaser", 2, 0, "event", 6.0) != one
