"""rerun recordings of games and of localization (open with `rerun FILE`), on two timelines: `sim_time`,
the world's clock, and `game_time`, the referee's (which stands still before kick-off and while play is
stopped, so a 600 s game runs a little past 600 s of sim_time).

Static: the field's lines, the goals and the landmarks, and an annotation context that names and colours
the players (class id = the player's index in the game: `left_3` in its team's colour). Per frame: the
players' true positions and the ball; per localizing agent its own entities, so that one agent's cloud
can be shown or hidden by name: `agents/left_3/particles` (brighter for heavier particles),
`.../estimate` (labelled), `.../covariance` (its 2-sigma ellipse) and `.../ball_belief` (where it
believes the ball is); every agent's localization error under `errors/`; the play mode and score as
text when they change. All in the global frame. A default blueprint is saved in the file: a top view of
the field beside the localization errors and the play mode. The recording's property `versions` holds
what made it (`soccer.provenance`).

Frames are buffered and sent in columns (`rr.send_columns`, one call per entity every `flush_every`
frames and at the end): logging each entity of each frame costs several times more. The file is written
beside its target and moved into place by `close()`, which sends what is buffered and which a context
manager calls on Ctrl-C or an error too, so a recording is valid up to where it stopped. rerun writes it
on a thread of its own and only prints its write errors, so `close()` checks the finished file with
rerun's own reader: one without its footer (a full disk) is removed, the previous file kept, and OSError
raised.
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
from .files import output_path, partial_path, stops_deferred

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


FLUSH_FRAMES = 250  # frames buffered before they are sent (50 s of a game recorded every cycle)
PARTICLE = np.array([60, 60, 255], np.uint8)  # the colour of a cloud whose agent is of no team


def blueprint():
    """The recording's default layout: the field from above beside the errors and the play mode."""
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(
                name="field",
                origin="/",
                contents=["+ /**", "- /errors/**", "- /game/state"],
                eye_controls=rrb.EyeControls3D(
                    position=(0.0, -1.0, 95.0), look_target=(0.0, 0.0, 0.0), eye_up=(0, 1, 0)
                ),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(name="localization error (m)", origin="/errors"),
                rrb.TextLogView(name="play mode and score", origin="/game/state"),
            ),
            column_shares=[3, 1],
        ),
        collapse_panels=True,
    )


def _timelines(sim: list, game: list) -> list:
    """The time columns of buffered frames: sim_time, and game_time where every frame has one."""
    out = [rr.TimeColumn("sim_time", duration=np.array(sim))]
    clock = np.array(game)
    if np.isfinite(clock).all():
        out.append(rr.TimeColumn("game_time", duration=clock))
    return out


class _Columns:
    """One entity's buffered frames: their times and each component's rows, sent as columns."""

    def __init__(self, archetype) -> None:
        self.archetype = archetype
        self.sim, self.game, self.lengths = [], [], []
        self.fields: dict[str, list] = {}

    def add(self, sim_time: float, game_time: float | None, length: int = 1, **fields) -> None:
        self.sim.append(sim_time)
        self.game.append(np.nan if game_time is None else game_time)
        self.lengths.append(length)
        for k, v in fields.items():
            self.fields.setdefault(k, []).append(v)

    def send(self, rec, entity: str) -> None:
        if not self.sim:
            return
        indexes = _timelines(self.sim, self.game)
        parts = {k: np.concatenate([np.atleast_1d(np.asarray(x)) for x in v]) for k, v in self.fields.items()}
        columns = self.archetype.columns(**parts).partition(self.lengths)
        rr.send_columns(entity, indexes=indexes, columns=columns, recording=rec)
        self.sim, self.game, self.lengths, self.fields = [], [], [], {}


class _Clouds:
    """The buffered frames of a group of localizing agents, sent as columns per agent entity."""

    def __init__(self, rec, prefix: str, agents: list, ids, team, ball: bool) -> None:
        self.rec, self.prefix, self.agents, self.ball = rec, prefix, agents, ball
        self.sim, self.game, self.rows = [], [], []
        a = len(agents)
        named = ids is not None and team is not None
        self.tint = (TEAM_COLORS[team, :3] if named else np.tile(PARTICLE, (a, 1))).astype(float)  # (A, 3)
        for i, agent in enumerate(agents):
            base = f"{prefix}/{agent}"
            cid = {"class_ids": [int(ids[i])]} if ids is not None else {}
            label = {} if named else {"labels": [str(agent)]}
            rec.log(f"{base}/particles", rr.Points3D.from_fields(radii=0.03), static=True)
            rec.log(
                f"{base}/estimate", rr.Points3D.from_fields(radii=0.08, show_labels=True, **cid, **label), static=True
            )
            rec.log(f"{base}/covariance", rr.Ellipsoids3D.from_fields(line_radii=0.01, **cid), static=True)
            if ball:
                rec.log(
                    f"{base}/ball_belief", rr.Points3D.from_fields(radii=0.08, colors=[255, 255, 255, 140]), static=True
                )

    def add(self, sim_time, game_time, particles, weights, estimate, cov, truth, signs, ball) -> None:
        a = len(self.agents)
        sign = np.ones(a) if signs is None else np.asarray(signs, float)
        w = np.asarray(weights, float)
        xy = np.asarray(particles)[..., :2] * sign[:, None, None].astype(np.float32)
        est = np.asarray(estimate, float) * sign[:, None]
        error = np.linalg.norm(est - np.asarray(truth, float) * sign[:, None], axis=1)
        believed = None if ball is None else np.asarray(ball, float) * sign[:, None]
        light = 0.3 + 0.7 * w / np.maximum(w.max(axis=1, keepdims=True), 1e-300)
        self.sim.append(sim_time)
        self.game.append(np.nan if game_time is None else game_time)
        self.rows.append((xy, light.astype(np.float32), est, np.asarray(cov, float), error, believed))

    def send(self) -> None:
        if not self.sim:
            return
        indexes = _timelines(self.sim, self.game)
        xy, light, est, cov, error, believed = (np.stack(x) if x[0] is not None else None for x in zip(*self.rows))
        f, a, n = light.shape
        # colours: the agent's tint, brighter for heavier particles, as packed RGBA
        rgb = (light[..., None] * self.tint[None, :, None, :]).astype(np.uint32)  # (F, A, N, 3)
        packed = (rgb[..., 0] << 24) | (rgb[..., 1] << 16) | (rgb[..., 2] << 8) | 255
        # the 2-sigma ellipses: half axes and the rotation of the major one about z
        vals, vecs = np.linalg.eigh(cov)  # ascending
        half = np.full((f, a, 3), 0.005)  # flat: an ellipse on the ground
        half[..., 0], half[..., 1] = (
            2 * np.sqrt(np.maximum(vals[..., 1], 0.0)),
            2 * np.sqrt(np.maximum(vals[..., 0], 0.0)),
        )
        angle = np.arctan2(vecs[..., 1, 1], vecs[..., 0, 1])  # of the major axis
        quat = np.zeros((f, a, 4))
        quat[..., 2], quat[..., 3] = np.sin(angle / 2), np.cos(angle / 2)  # x, y, z, w
        ones, lens = [1] * f, [n] * f
        for i, agent in enumerate(self.agents):
            base = f"{self.prefix}/{agent}"
            cloud = np.zeros((f * n, 3), np.float32)
            cloud[:, :2] = xy[:, i].reshape(-1, 2)
            self._send(
                f"{base}/particles", indexes, rr.Points3D.columns(positions=cloud, colors=packed[:, i].ravel()), lens
            )
            at = np.column_stack([est[:, i], np.zeros(f)])
            self._send(f"{base}/estimate", indexes, rr.Points3D.columns(positions=at), ones)
            self._send(
                f"{base}/covariance",
                indexes,
                rr.Ellipsoids3D.columns(centers=at, half_sizes=half[:, i], quaternions=quat[:, i]),
                ones,
            )
            if believed is not None:
                known = np.isfinite(believed[:, i]).all(axis=1)
                b = np.column_stack([believed[known, i], np.zeros(known.sum())])
                self._send(f"{base}/ball_belief", indexes, rr.Points3D.columns(positions=b), known.astype(int).tolist())
            self._send(f"errors/{self.prefix}/{agent}", indexes, rr.Scalars.columns(scalars=error[:, i]), ones)
        self.sim, self.game, self.rows = [], [], []

    def _send(self, entity, indexes, columns, lengths) -> None:
        rr.send_columns(entity, indexes=indexes, columns=columns.partition(lengths), recording=self.rec)


def live_url(port: int) -> str:
    """The address a rerun viewer connects to for a live game: `rerun --connect URL`."""
    return f"rerun+http://127.0.0.1:{port}/proxy"


class Recording:
    """A rerun recording written to `path` (checked like every output file), and with `live` (a port)
    streamed as it is made to the rerun viewers that connect to `live_url(live)` (rerun's relay, hosted
    in this process, holds what was sent for viewers that connect late); `path` None: live only."""

    def __init__(
        self,
        path,
        field: Field,
        landmark_names,
        landmarks,
        application: str = "soccer3d",
        flush_every=FLUSH_FRAMES,
        live: int | None = None,
    ) -> None:
        if path is None and live is None:
            raise ValueError("a recording goes to a file, to live viewers, or to both")
        self.path = None if path is None else output_path(path, "recording")
        self._tmp = None if path is None else partial_path(self.path)
        self.rec = rr.RecordingStream(application)
        sinks = ([] if path is None else [rr.FileSink(str(self._tmp))]) + (
            [] if live is None else [rr.RelayServerSink(port=int(live))]
        )
        try:
            self.rec.set_sinks(*sinks, default_blueprint=blueprint())
        except (RuntimeError, OSError) as e:  # rerun reports a file it cannot create as RuntimeError
            if self._tmp is not None:
                self._tmp.unlink(missing_ok=True)
            raise OSError(f"cannot write the recording {self.path or live_url(live)}: {e}") from None
        p = provenance()
        self.rec.send_property(
            "versions", rr.AnyValues(**{k: json.dumps(v) if isinstance(v, dict) else v for k, v in p.items()})
        )
        self.frames = 0
        self.flush_every = flush_every
        self._text = None
        self._entities: dict[str, _Columns] = {}
        self._clouds: dict[tuple, _Clouds] = {}
        self._players: np.ndarray | None = None  # the team of each player, once named
        self.rec.log("field/lines", rr.LineStrips3D(_field_lines(field), colors=[220, 220, 220]), static=True)
        self.rec.log("field/goals", rr.LineStrips3D(_goals(field), colors=[255, 255, 255], radii=0.04), static=True)
        self.rec.log(
            "field/landmarks",
            rr.Points3D(np.asarray(landmarks, float), labels=list(landmark_names), colors=[255, 200, 0], radii=0.3),
            static=True,
        )

    def _entity(self, entity: str, archetype, **static) -> _Columns:
        """The buffer of `entity`, its constant components logged (static) the first time."""
        if entity not in self._entities:
            self._entities[entity] = _Columns(archetype)
            if static:
                self.rec.log(entity, archetype.from_fields(**static), static=True)
        return self._entities[entity]

    def name_players(self, names, sides) -> None:
        """Name the players (class ids 0..P-1 everywhere in the recording) and colour them by side."""
        sides = np.asarray(sides)
        self._players = sides
        context = [
            rr.ClassDescription(info=rr.AnnotationInfo(id=i, label=str(n), color=TEAM_COLORS[s][:3].tolist()))
            for i, (n, s) in enumerate(zip(names, sides))
        ]
        self.rec.log("/", rr.AnnotationContext(context), static=True)

    def game(self, sim_time: float, players, sides, ball, playmode: str, score, game_time: float | None = None) -> None:
        """The ground truth of one moment: players (P, 3) of sides (P,), the ball (3,), the play mode."""
        players = np.asarray(players, float)
        cols = self._entity(
            "game/players",
            rr.Points3D,
            class_ids=np.arange(len(players)),
            show_labels=True,
            colors=TEAM_COLORS[np.asarray(sides)],
            radii=0.22,
        )
        cols.add(sim_time, game_time, len(players), positions=players)
        self._entity("game/ball", rr.Points3D, colors=[255, 255, 255], radii=0.111).add(
            sim_time, game_time, positions=np.asarray(ball, float)[None]
        )
        text = f"{playmode}  {score[0]}:{score[1]}"
        if text != self._text:
            self._entity("game/state", rr.TextLog).add(sim_time, game_time, text=[text])
            self._text = text
        self.frames += 1
        self._maybe_flush()

    def localization(
        self,
        sim_time: float,
        prefix: str,
        agents,
        particles,
        weights,
        estimate,
        cov,
        truth,
        signs=None,
        ids=None,
        ball=None,
        game_time: float | None = None,
    ) -> None:
        """The clouds of agents named `agents` (A,), under `prefix/<agent>/`: particles (A, N, 2),
        weights (A, N), estimates (A, 2), covariances (A, 2, 2), true positions (A, 2) and the ball
        believed (A, 2) or NaN, all in the team frames of `signs` (A,) (1 left, -1 right; default left);
        `ids` (A,): the agents' player indices (their names and colours), if the players are named."""
        key = (prefix, tuple(agents))
        if key not in self._clouds:
            team = None if ids is None or self._players is None else self._players[np.asarray(ids)]
            self._clouds[key] = _Clouds(self.rec, prefix, list(agents), ids, team, ball is not None)
        self._clouds[key].add(sim_time, game_time, particles, weights, estimate, cov, truth, signs, ball)
        self._maybe_flush()

    def _maybe_flush(self) -> None:
        buffered = (len(c.sim) for c in (*self._entities.values(), *self._clouds.values()))
        if max(buffered, default=0) >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        """Send every buffered frame (whole: a Ctrl-C meanwhile waits until they are sent)."""
        with stops_deferred():
            for entity, cols in self._entities.items():
                cols.send(self.rec, entity)
            for clouds in self._clouds.values():
                clouds.send()

    def close(self) -> os.PathLike | None:
        """Send what is buffered, finish the file, check it and move it into place; OSError (the previous
        file kept) if rerun could not write it whole."""
        try:
            self.flush()
        finally:
            self.rec.disconnect()
        if self.path is None:
            return None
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
