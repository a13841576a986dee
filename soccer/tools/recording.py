"""rerun recordings of games and of localization, on a `sim_time` timeline (open with `rerun FILE`).

Static: the field's lines, the goals and the landmarks. Per frame: the players' true positions coloured
by team and the ball; every agent's particle cloud (all agents in one entity, one class id per agent,
brighter for heavier particles), its estimated position and its 2-sigma covariance ellipse; the
localization error of every agent as a time series; the play mode and score as text when they change.
All in the global frame. The recording's property `versions` holds what made it (`soccer.provenance`).
The file is written beside its target and moved into place by `close()`, which a context manager calls on
Ctrl-C or an error too, so a recording is valid up to where it stopped. rerun writes it on a thread of its
own and only prints its write errors, so `close()` checks the finished file with rerun's own reader: one
without its footer (a full disk) is removed, the previous file kept, and OSError raised.
"""

from __future__ import annotations

import json
import math
import os
import warnings

import numpy as np
import rerun as rr

from ..protocol.field import Field
from ..provenance import provenance
from .files import output_path, partial_path

TEAM_COLORS = np.array([[40, 80, 240, 255], [240, 50, 40, 255]], dtype=np.uint8)
_ELLIPSE = np.linspace(0.0, 2 * math.pi, 25)


def _field_lines(f: Field) -> list[np.ndarray]:
    hl, hw = f.half_length, f.half_width
    lines = [np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]]), np.array([[0, -hw], [0, hw]])]
    for s in (-1, 1):
        for depth, half in (
            (f.penalty_depth, f.penalty_half_width),
            (f.goal_area_depth, f.goal_width / 2 + f.goal_area_depth),
        ):
            lines.append(
                np.array([[s * hl, half], [s * (hl - depth), half], [s * (hl - depth), -half], [s * hl, -half]])
            )
    a = np.linspace(0, 2 * math.pi, 49)
    lines.append(f.centre_radius * np.stack([np.cos(a), np.sin(a)], axis=1))
    return [np.column_stack([p, np.zeros(len(p))]) for p in lines]


def _goals(f: Field) -> list[np.ndarray]:
    out = []
    for s in (-1, 1):
        x, g, h, d = s * f.half_length, f.goal_width / 2, f.goal_height, s * f.goal_depth
        out.append(np.array([[x, -g, 0], [x, -g, h], [x, g, h], [x, g, 0]]))
        out.append(np.array([[x, -g, h], [x + d, -g, h], [x + d, g, h], [x, g, h]]))
    return out


class Recording:
    """A rerun recording written to `path` (checked like every output file)."""

    def __init__(self, path, field: Field, landmark_names, landmarks, application: str = "soccer3d") -> None:
        self.path = output_path(path, "recording")
        self._tmp = partial_path(self.path)
        self.rec = rr.RecordingStream(application)
        try:
            self.rec.save(str(self._tmp))
        except (RuntimeError, OSError) as e:  # rerun reports a file it cannot create as RuntimeError
            self._tmp.unlink(missing_ok=True)
            raise OSError(f"cannot write the recording {self.path}: {e}") from None
        p = provenance()
        self.rec.send_property(
            "versions", rr.AnyValues(**{k: json.dumps(v) if isinstance(v, dict) else v for k, v in p.items()})
        )
        self.frames = 0
        self._text = None
        self.rec.log("field/lines", rr.LineStrips3D(_field_lines(field), colors=[220, 220, 220]), static=True)
        self.rec.log("field/goals", rr.LineStrips3D(_goals(field), colors=[255, 255, 255], radii=0.04), static=True)
        self.rec.log(
            "field/landmarks",
            rr.Points3D(np.asarray(landmarks, float), labels=list(landmark_names), colors=[255, 200, 0], radii=0.3),
            static=True,
        )

    def time(self, sim_time: float) -> None:
        self.rec.set_time("sim_time", duration=float(sim_time))

    def game(self, sim_time: float, players, sides, ball, playmode: str, score) -> None:
        """The ground truth of one moment: players (P, 3) of sides (P,), the ball (3,), the play mode."""
        self.time(sim_time)
        self.rec.log(
            "game/players", rr.Points3D(np.asarray(players, float), colors=TEAM_COLORS[np.asarray(sides)], radii=0.22)
        )
        self.rec.log("game/ball", rr.Points3D(np.asarray(ball, float)[None], colors=[255, 255, 255], radii=0.111))
        text = f"{playmode}  {score[0]}:{score[1]}"
        if text != self._text:
            self.rec.log("game/state", rr.TextLog(text))
            self._text = text
        self.frames += 1

    def localization(self, sim_time: float, name: str, particles, weights, estimate, cov, truth, signs=None) -> None:
        """Every agent's particle cloud (A, N, 2), weights (A, N), estimate (A, 2), covariance (A, 2, 2) and
        true position (A, 2), all in the team frames of `signs` (A,) (1 left, -1 right; default left)."""
        self.time(sim_time)
        a, n = weights.shape
        sign = np.ones(a) if signs is None else np.asarray(signs, float)
        flip = sign[:, None, None]
        xy = np.asarray(particles, float)[..., :2] * flip
        w = np.asarray(weights, float)
        light = (80 + 175 * w / np.maximum(w.max(axis=1, keepdims=True), 1e-300)).astype(np.uint8)
        colors = np.stack([light, light, np.full_like(light, 255), np.full_like(light, 255)], axis=-1)
        base = f"{name}/" if name else ""
        self.rec.log(
            base + "particles",
            rr.Points3D(
                np.concatenate([xy.reshape(-1, 2), np.zeros((a * n, 1))], axis=1),
                colors=colors.reshape(-1, 4),
                radii=0.03,
                class_ids=np.repeat(np.arange(a), n),
            ),
        )
        est = np.asarray(estimate, float) * sign[:, None]
        self.rec.log(
            base + "estimate",
            rr.Points3D(np.column_stack([est, np.zeros(a)]), colors=[255, 0, 255], radii=0.06, class_ids=np.arange(a)),
        )
        vals, vecs = np.linalg.eigh(np.asarray(cov, float))
        circle = np.stack([np.cos(_ELLIPSE), np.sin(_ELLIPSE)], axis=0)  # (2, 25)
        ring = est[:, :, None] + 2 * (vecs * np.sqrt(np.maximum(vals, 0.0))[:, None, :]) @ circle  # (A, 2, 25)
        strips = [np.column_stack([r.T, np.zeros(r.shape[1])]) for r in ring]
        self.rec.log(base + "covariance", rr.LineStrips3D(strips, colors=[255, 0, 255], radii=0.01))
        error = np.linalg.norm(est - np.asarray(truth, float) * sign[:, None], axis=1)
        self.rec.log(base + "error", rr.Scalars(error))

    def close(self) -> os.PathLike:
        """Finish the file, check it and move it into place; OSError (the previous file kept) if rerun
        could not write it whole."""
        self.rec.disconnect()
        problem = _unfinished(self._tmp)
        if problem is not None:
            self._tmp.unlink(missing_ok=True)
            kept = "the previous file is kept" if self.path.exists() else "nothing was written"
            raise OSError(f"cannot write the recording {self.path}: {problem}; {kept}")
        try:
            with open(self._tmp, "rb+") as f:
                os.fsync(f.fileno())  # on disk before it replaces the previous file
            os.replace(self._tmp, self.path)
        except OSError as e:
            self._tmp.unlink(missing_ok=True)
            raise OSError(f"cannot write the recording {self.path}: {e.strerror or e}") from None
        return self.path

    def __enter__(self) -> Recording:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _unfinished(path) -> str | None:
    """Why the recording at `path` is not a whole .rrd file (rerun's reader warns of a missing footer,
    or fails), or None if it is."""
    from rerun.chunk import RrdReader

    if not os.path.isfile(path):
        return "the file was not written"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            RrdReader(str(path))
        except Exception as e:  # rerun's reader raises RuntimeError and others for a broken file
            return f"rerun cannot read what it wrote ({e})"
    for w in caught:
        if "footer" in str(w.message):
            return "rerun could not finish the file (no space left on the device?)"
    return None


def read_versions(path: str | os.PathLike) -> dict | None:
    """What made a recording (`soccer.provenance`), from its `versions` property; None if it has none."""
    from rerun.chunk import RrdReader

    for chunk in RrdReader(str(path)).stream().to_chunks():
        if str(chunk.entity_path) == "/__properties/versions":
            batch = chunk.to_record_batch()
            values = {n: batch.column(n).to_pylist()[0][0] for n in batch.schema.names if not n.startswith("rerun.")}
            return {k: json.loads(v) if k == "cpu" else v for k, v in values.items()}
    return None
