"""Where the unseen animals may be, given only what the team has perceived (rollout beliefs).

The public model of the task (`config.PoacherConfig`: a square park, both animals spawned
uniformly over it, the Rhino standing still, the Poacher walking straight at the Rhino at its
known speed, the team perceiving everything within its radius) plus the observation (the team's
recorded track, the animals perceived so far and when) define which hidden positions are still
possible: an unseen animal was never within the perception radius of any position on the team's
track, and a seen Poacher walked a straight line to the Rhino from a start inside the park.
`sample_hidden` draws from that posterior by rejection sampling from the spawn prior. It takes
an observation, never the simulator, so it cannot use what the team has not seen.
"""

from __future__ import annotations

import numpy as np

from gamellm.tasks.poacher.observation import PoacherObservation


def _min_dist_to_track(points: np.ndarray, track: np.ndarray) -> np.ndarray:
    """(M,) distance from each fixed point (M, 2) to the closest team position ever (T, 2, 2)."""
    dx = points[:, None, None, 0] - track[None, :, :, 0]
    dy = points[:, None, None, 1] - track[None, :, :, 1]
    return np.sqrt((dx * dx + dy * dy).min(axis=(1, 2)))


def sample_hidden(
    obs: PoacherObservation, rng: np.random.Generator, want: int, batch: int = 2048, rounds: int = 8
) -> tuple[np.ndarray, np.ndarray]:
    """Current (rhino, poacher) positions consistent with the observation: arrays (k, 2), k <= want.

    Rejection sampling from the spawn prior, replaying the Poacher's straight walk over the
    recorded team track; both known -> a single exact sample.
    """
    cfg = obs.config
    track = obs.team_track  # (T + 1, 2, 2)
    now = obs.tick
    r = cfg.perception_radius
    if obs.rhino is not None and obs.poacher is not None:
        return obs.rhino[None].copy(), obs.poacher[None].copy()
    rhinos, poachers = [], []
    taus = np.arange(now + 1)
    for _ in range(rounds):
        if obs.rhino is not None:
            rhino = np.repeat(obs.rhino[None], batch, axis=0)
        else:
            rhino = rng.uniform(0, cfg.map_size, size=(batch, 2))
            rhino = rhino[_min_dist_to_track(rhino, track) > r]
        m = rhino.shape[0]
        if obs.poacher is not None:  # seen: its start lies behind it on the line from the Rhino
            heading = rhino - obs.poacher[None]
            dist = np.linalg.norm(heading, axis=1)
            ok = dist > cfg.capture_radius
            u = heading[ok] / dist[ok, None]
            rhino = rhino[ok]
            p0 = obs.poacher[None] - u * cfg.poacher_speed * now
            inside = ((p0 >= 0) & (p0 <= cfg.map_size)).all(axis=1)
            rhino, p0, u = rhino[inside], p0[inside], u[inside]
            seen_at = obs.poacher_seen_tick or 0
            before = taus[:seen_at]
            if before.size:
                path = p0[:, None, :] + u[:, None, :] * (cfg.poacher_speed * before)[None, :, None]
                unseen = _path_unseen(path, track[:seen_at], r)
                rhino, p0, u = rhino[unseen], p0[unseen], u[unseen]
            current = np.repeat(obs.poacher[None], rhino.shape[0], axis=0)
        else:
            p0 = rng.uniform(0, cfg.map_size, size=(m, 2))
            heading = rhino - p0
            d0 = np.linalg.norm(heading, axis=1)
            keep = d0 > cfg.capture_radius
            rhino, p0, heading, d0 = rhino[keep], p0[keep], heading[keep], d0[keep]
            u = heading / d0[:, None]
            walked = np.minimum(cfg.poacher_speed * taus[None, :], d0[:, None])  # (m, T+1)
            path = p0[:, None, :] + u[:, None, :] * walked[:, :, None]
            alive = d0 - cfg.poacher_speed * now > cfg.capture_radius
            unseen = _path_unseen(path, track, r) & alive
            rhino, current = rhino[unseen], path[unseen, -1, :]
        rhinos.append(rhino)
        poachers.append(current)
        if sum(x.shape[0] for x in rhinos) >= want:
            break
    rh, po = np.concatenate(rhinos)[:want], np.concatenate(poachers)[:want]
    return rh, po


def _path_unseen(path: np.ndarray, track: np.ndarray, radius: float) -> np.ndarray:
    """(M,) bool: path[:, t] stayed farther than `radius` from both agents at every tick t."""
    dx = path[:, :, None, 0] - track[None, :, :, 0]
    dy = path[:, :, None, 1] - track[None, :, :, 1]
    return ((dx * dx + dy * dy) > radius * radius).all(axis=(1, 2))
