"""A small stand-in for the parts of Gymnasium 1.x that shoal integrates with (gymnasium itself
cannot be installed here). It follows gymnasium's source for: registry/register/make_vec with a
vector_entry_point, spaces, vector.VectorEnv and AutoresetMode, and the vector
RecordEpisodeStatistics wrapper's refusal of envs that already write "episode"."""

import importlib

from . import spaces, vector  # noqa: F401

registry = {}


class EnvSpec:
    def __init__(self, id, vector_entry_point, kwargs):
        self.id, self.vector_entry_point, self.kwargs = id, vector_entry_point, kwargs


def register(id, entry_point=None, vector_entry_point=None, kwargs=None, **_):
    registry[id] = EnvSpec(id, vector_entry_point, dict(kwargs or {}))


def make_vec(id, num_envs=1, vectorization_mode=None, **kwargs):
    spec = registry[id]
    module, attr = spec.vector_entry_point.split(":")
    fn = getattr(importlib.import_module(module), attr)
    return fn(num_envs=num_envs, **{**spec.kwargs, **kwargs})
