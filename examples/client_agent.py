"""An agent of your own against a soccer server, in 30 lines: it runs at the ball and kicks it. Start a
server (`soccer serve --players-per-team 1`), then this twice, once a team:
`python examples/client_agent.py Mine` and `python examples/client_agent.py Theirs`."""

import math
import sys

from soccer.client import Client


def play(team: str, host: str = "127.0.0.1", port: int = 3100) -> int:
    """Play one agent of `team` to the end of the game; the cycles it played."""
    cycles = 0
    with Client(host, port) as c:
        p = c.join(team)  # the first percept: p.info says the unum, the side and the field
        while p is not None:
            ball = p.polar("ball")  # (distance, angle, elevation) as the camera sees it, or None
            if p.playmode == "BeforeKickOff":
                c.send("(beam -5 0 0)")  # to its own half (team frame: x towards the opponent goal)
            elif ball is None:
                c.send("(drive -30 0 0)")  # the camera looks ahead (pan 0): back off until it sees the ball
            else:
                d, theta, _ = ball  # theta is the ball's direction in the team frame (the camera's pan is 0)
                kick = "(kick 0 80)" if d < 0.4 else ""  # close enough: kick, along the line to the ball
                c.send(f"(drive {100 * math.cos(theta):.1f} {100 * math.sin(theta):.1f} 0){kick}")
            cycles += 1
            p = c.receive()
    return cycles


if __name__ == "__main__":
    print(play(sys.argv[1] if len(sys.argv) > 1 else "Mine"), "cycles")
