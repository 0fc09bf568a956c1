"""shoal: batched RL environments stepped in C++, with a Gymnasium-style vector API.

    import shoal
    envs = shoal.make_vec("FishMaze-v0", num_envs=16384, seed=0)
    obs, info = envs.reset()
    obs, rew, term, trunc, info = envs.step(envs.action_space.sample())

make_vec and make_async build vector envs (help(shoal.make_vec)); TdAgents is the nexting learner
on a batch, WorldModelPlanner the world model's planner. Data: the maps ship inside the installed
package; the MNIST set is found through $SHOAL_MNIST_DIR or fetched with
`python3 -m shoal.data fetch-mnist` (README.md, "Install").
"""

from pathlib import Path

from . import _shoal
from ._shoal import AllocationError, ConfigError, FileError, InvalidArgument, TdAgents
from ._shoal import registered_envs
from ._shoal import WorldModelPlanner, train_world_model
from .vector import AsyncVectorEnv, VectorEnv, make_async, make_vec

__all__ = ["AllocationError", "AsyncVectorEnv", "ConfigError", "FileError", "InvalidArgument",
           "TdAgents", "VectorEnv", "WorldModelPlanner", "make_async", "make_vec",
           "registered_envs", "train_world_model"]

# The extension's exceptions, described for help(); each message names the bad value.
InvalidArgument.__doc__ = ("A bad argument, e.g. an action out of range or a bad seed "
                           "(a ValueError naming the value and the valid range)")
ConfigError.__doc__ = ("A bad env config key or value (a ValueError naming the env, the key and "
                       "what was expected)")
FileError.__doc__ = ("A map, data or checkpoint file that cannot be found, read or parsed (an "
                     "OSError naming the path and the places tried)")
AllocationError.__doc__ = ("A batch too large for memory (a MemoryError saying how many bytes "
                           "it needs)")

# An installed package (pip install .) carries maps/ (and, once fetched, mnist/) in its own
# folder; registering the folder lets the engine find them wherever the package was installed,
# before the source tree compiled into the extension, which a wheel's build may have deleted.
# The build tree's package (PYTHONPATH=build/release/python) has no maps/ and keeps the source
# tree's.
_PACKAGE_DIR = Path(__file__).resolve().parent
if (_PACKAGE_DIR / "maps").is_dir():
    _shoal.register_data_dir(str(_PACKAGE_DIR))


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
