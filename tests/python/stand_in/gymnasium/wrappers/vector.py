import numpy as np


class RecordEpisodeStatistics:
    """As gymnasium.wrappers.vector.RecordEpisodeStatistics: accumulates returns and lengths
    in Python and refuses an env whose infos already hold "episode"."""

    def __init__(self, env):
        self.env = env
        self.returns = np.zeros(env.num_envs)
        self.lengths = np.zeros(env.num_envs, dtype=int)
        self.prev_done = np.zeros(env.num_envs, dtype=bool)

    def reset(self, **kw):
        self.returns[:] = 0
        self.lengths[:] = 0
        self.prev_done[:] = False
        return self.env.reset(**kw)

    def step(self, actions):
        obs, rew, term, trunc, infos = self.env.step(actions)
        assert isinstance(infos, dict), "infos must be a dict"
        self.returns[self.prev_done] = 0
        self.lengths[self.prev_done] = 0
        self.returns[~self.prev_done] += rew[~self.prev_done]
        self.lengths[~self.prev_done] += 1
        done = np.logical_or(term, trunc)
        if done.any():
            if "episode" in infos or "_episode" in infos:
                raise ValueError(f"Attempted to add episode stats when they already exist, info keys: {list(infos.keys())}")
            infos["episode"] = {"r": np.where(done, self.returns, 0.0),
                                "l": np.where(done, self.lengths, 0)}
            infos["_episode"] = done
        self.prev_done = done
        return obs, rew, term, trunc, infos
