import numpy as np


class Space:
    pass


class Discrete(Space):
    def __init__(self, n, start=0, seed=None):
        self.n, self.start, self.shape, self.dtype = int(n), int(start), (), np.dtype(np.int64)


class MultiDiscrete(Space):
    def __init__(self, nvec, seed=None):
        self.nvec = np.asarray(nvec)
        self.shape, self.dtype = self.nvec.shape, np.dtype(np.int64)

    def sample(self):
        return np.random.default_rng().integers(self.nvec)


class Box(Space):
    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        self.shape = tuple(shape) if shape is not None else np.shape(low)
        self.low = np.broadcast_to(low, self.shape)
        self.high = np.broadcast_to(high, self.shape)
