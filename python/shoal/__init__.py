"""shoal: batched RL environments stepped in C++ (see README.md).

    import numpy as np, shoal
    envs = shoal.make_vec("FishMaze-v0", num_envs=16384, seed=0)
    obs, info = envs.reset()
    obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
"""

from . import _shoal
from ._shoal import AllocationError, ConfigError, FileError, InvalidArgument, TdAgents
from ._shoal import registered_envs
from ._shoal import WorldModelPlanner, train_world_model
from .vector import AsyncVectorEnv, VectorEnv, make_async, make_vec

__all__ = ["AllocationError", "AsyncVectorEnv", "ConfigError", "FileError", "InvalidArgument",
           "TdAgents", "VectorEnv", "make_async", "make_vec", "registered_envs"]


def _register_with_gymnasium():
    """Registers every env as "shoal/<id>" with a vector_entry_point when gymnasium exists."""
    try:
        import gymnasium
    except ImportError:
        return
    for env_id in registered_envs():
        name = f"shoal/{env_id}"
        if name not in gymnasium.registry:
            gymnasium.register(id=name, vector_entry_point="shoal.vector:make_vec",
                               kwargs={"env_id": env_id})


_register_with_gymnasium()
