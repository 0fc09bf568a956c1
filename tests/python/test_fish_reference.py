"""FishMaze-v0 through Python against an independent numpy model of the maze.

The model is written from the env's documentation (maps/fish_maze.txt's legend, envs/fish_maze/map_file.h,
docs/engine.md's engine contract), not from the kernel: it parses the map text itself, moves with
walls and the grid edge blocking, counts an error for a move from a shortest start-goal path
into a dead-end entrance, pays step_reward per move and goal_reward for the move onto the goal
(which terminates), truncates at max_episode_steps (both flags when the goal is reached on that
step), and resets on the next step after an end (NextStep: the action is ignored, reward 0, both
flags false, the errors count starts again). The start cell of a reset is a draw from the env's
Philox stream; the model does not reproduce that draw, it checks that the cell is one of the
map's start cells and continues from it (and that a large batch uses all four).
"""

from collections import deque
from pathlib import Path

import numpy as np

import shoal
from conftest import hashed_actions

MAP = Path(__file__).resolve().parents[2] / "maps" / "fish_maze.txt"
MOVES = [(-1, 0), (0, 1), (1, 0), (0, -1)]  # N, E, S, W
STEP_REWARD, GOAL_REWARD = -1.0, 100.0


class FishModel:
    """The maze as the docs define it, for a batch of envs."""

    def __init__(self, text):
        rows = [line for line in text.splitlines() if line and not line.startswith(";")]
        self.rows, self.cols = len(rows), len(rows[0])
        self.kind = np.array([list(r) for r in rows]).reshape(-1)
        cells = self.rows * self.cols
        # next_cell[c, a]: walls and the grid edge keep the fish where it is.
        self.next_cell = np.empty((cells, 4), dtype=np.int64)
        for c in range(cells):
            r, col = divmod(c, self.cols)
            for a, (dr, dc) in enumerate(MOVES):
                rr, cc = r + dr, col + dc
                inside = 0 <= rr < self.rows and 0 <= cc < self.cols
                blocked = not inside or self.kind[rr * self.cols + cc] == "#"
                self.next_cell[c, a] = c if blocked else rr * self.cols + cc
        self.starts = np.flatnonzero(self.kind == "S")
        self.goal = np.flatnonzero(self.kind == "G")
        self.to_goal = self.distances(self.goal)
        # The main path: cells on some shortest path from a start to the goal.
        self.main = np.zeros(cells, dtype=bool)
        for s in self.starts:
            from_s = self.distances([s])
            ok = (from_s >= 0) & (self.to_goal >= 0)
            self.main |= ok & (from_s + self.to_goal == self.to_goal[s])
        dead_end = self.kind == "D"
        self.error = self.main[:, None] & dead_end[self.next_cell] & (
            self.next_cell != np.arange(cells)[:, None])

    def distances(self, sources):
        dist = np.full(self.rows * self.cols, -1)
        queue = deque(sources)
        dist[list(sources)] = 0
        while queue:
            c = queue.popleft()
            for n in self.next_cell[c]:
                if dist[n] < 0:
                    dist[n] = dist[c] + 1
                    queue.append(n)
        return dist

    def greedy(self, cell):
        """The first action that brings each cell one move closer to the goal."""
        closer = self.to_goal[self.next_cell[cell]] == self.to_goal[cell][:, None] - 1
        return np.argmax(closer, axis=1).astype(np.int32)


def step_model(m, state, actions, limit):
    """One NextStep-autoreset step of the model; returns the expected (reward, term, trunc) and
    a mask of the envs that reset this step (their cell is the engine's draw)."""
    cell, length, errors, pending = state
    resetting = pending.copy()
    moving = ~resetting
    nxt = m.next_cell[cell, actions]
    goal = moving & np.isin(nxt, m.goal)
    errors[moving] += m.error[cell, actions][moving]
    cell[moving] = nxt[moving]
    length[moving] += 1
    reward = np.where(moving, np.where(goal, GOAL_REWARD, STEP_REWARD), 0.0)
    trunc = moving & (length >= limit)
    length[resetting] = 0
    errors[resetting] = 0
    state[3] = goal | trunc
    return reward, goal, trunc, resetting


def test_rollout_follows_the_documented_rules():
    m = FishModel(MAP.read_text())
    # The map as its legend describes it: a 2x2 start chamber and one exit.
    assert len(m.starts) == 4 and len(m.goal) == 1
    # A limit equal to the farthest start's distance, so a greedy fish from there reaches the
    # goal on the truncation step (both flags), and other episodes truncate first.
    limit = int(m.to_goal[m.starts].max())
    n, steps = 512, 200
    envs = shoal.make_vec("FishMaze-v0", n, seed=3, num_threads=2, chunk=64,
                          max_episode_steps=limit, copy=True)
    obs, info = envs.reset(seed=3)
    assert np.isin(obs, m.starts).all()
    state = [obs.astype(np.int64), np.zeros(n, np.int64), np.zeros(n, np.int64),
             np.zeros(n, bool)]
    greedy_env = np.arange(n) % 2 == 0  # half follow the shortest path, half act at random
    seen = {"goal": 0, "trunc": 0, "both": 0, "errors": 0, "reset": 0}
    started = set(obs.tolist())
    for t in range(steps):
        random = hashed_actions(n, t + 1, 4)
        actions = np.where(greedy_env, m.greedy(state[0]), random).astype(np.int32)
        reward, term, trunc, resetting = step_model(m, state, actions, limit)
        obs, rew, got_term, got_trunc, info = envs.step(actions)
        # A reset puts the fish on a start cell (the draw is the engine's); continue from it.
        assert np.isin(obs[resetting], m.starts).all(), f"step {t}: reset off a start cell"
        state[0][resetting] = obs[resetting]
        started.update(obs[resetting].tolist())
        assert np.array_equal(obs, state[0]), f"obs differ at step {t}"
        assert np.array_equal(rew, reward.astype(np.float32)), f"rewards differ at step {t}"
        assert np.array_equal(got_term, term), f"terminations differ at step {t}"
        assert np.array_equal(got_trunc, trunc), f"truncations differ at step {t}"
        assert np.array_equal(info["errors"], state[2]), f"errors differ at step {t}"
        seen["goal"] += term.sum()
        seen["trunc"] += trunc.sum()
        seen["both"] += (term & trunc).sum()
        seen["errors"] += (state[2] > 0).sum()
        seen["reset"] += resetting.sum()
    # Every rule was exercised, each many times.
    assert all(v > 20 for v in seen.values()), seen
    assert started == set(m.starts.tolist())
