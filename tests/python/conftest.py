import numpy as np
import pytest


@pytest.fixture
def corridor(tmp_path):
    """A 5-cell corridor map: D S . G, start 7, goal 9; two moves east reach the goal."""
    path = tmp_path / "corridor.txt"
    path.write_text("#####\n#DS.G\n#####\n")
    return str(path)


def hashed_actions(num_envs, t, n):
    """numpy copy of the C++ benchmark policy (bench/throughput.h bench_action)."""
    i = np.arange(num_envs, dtype=np.uint32)
    x = (i * np.uint32(0x9E3779B9)) ^ np.uint32((t * 0x85EBCA6B) & 0xFFFFFFFF)
    x ^= x >> np.uint32(16)
    x *= np.uint32(0x7FEB352D)
    x ^= x >> np.uint32(15)
    x *= np.uint32(0x846CA68B)
    x ^= x >> np.uint32(16)
    return (((x >> np.uint32(16)).astype(np.uint64) * n) >> np.uint64(16)).astype(np.int32)
