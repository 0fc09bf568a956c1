import os
import sys
from pathlib import Path

import numpy as np
import pytest

# Which gymnasium the tests run against, chosen here once: SHOAL_GYMNASIUM_PATH, else Gymnasium
# 1.3 itself where the checkout sits beside a `shared/python` folder that provides it, else the
# small stand-in of its API in stand_in/. It goes first on sys.path before any test imports
# shoal, which decides at import time whether to subclass gymnasium's VectorEnv.
_HERE = Path(__file__).resolve().parent


def _gymnasium_path():
    chosen = os.environ.get("SHOAL_GYMNASIUM_PATH")
    if chosen:
        if not (Path(chosen) / "gymnasium").is_dir():
            raise RuntimeError(f"SHOAL_GYMNASIUM_PATH={chosen!r} has no gymnasium/ package")
        return chosen
    shared = _HERE.parents[1].parent / "shared" / "python"
    if (shared / "gymnasium").is_dir():
        return str(shared)
    return str(_HERE / "stand_in")


GYMNASIUM_PATH = _gymnasium_path()
sys.path.insert(0, GYMNASIUM_PATH)
import gymnasium  # noqa: E402

# The stand-in has no SyncVectorEnv or single envs: the reference comparisons need the real one.
REAL_GYMNASIUM = hasattr(gymnasium.vector, "SyncVectorEnv")
needs_gymnasium = pytest.mark.skipif(not REAL_GYMNASIUM,
                                     reason="needs Gymnasium itself (SHOAL_GYMNASIUM_PATH)")


def _which_gymnasium():
    version = getattr(gymnasium, "__version__", "") if REAL_GYMNASIUM else "stand-in"
    return f"gymnasium: {version} from {GYMNASIUM_PATH}"


def pytest_report_header(config):
    return _which_gymnasium()


# Also at the end, which -q (as ctest runs it) still prints.
def pytest_terminal_summary(terminalreporter):
    terminalreporter.write_line(_which_gymnasium())


@pytest.fixture
def corridor(tmp_path):
    """A 5-cell corridor map: D S . G, start 7, goal 9; two moves east reach the goal."""
    path = tmp_path / "corridor.txt"
    path.write_text("#####\n#DS.G\n#####\n")
    return str(path)


def hashed_actions(num_envs, t, n):
    """numpy copy of the C++ benchmark policy (bench/hash_policy.h bench_action)."""
    i = np.arange(num_envs, dtype=np.uint32)
    x = (i * np.uint32(0x9E3779B9)) ^ np.uint32((t * 0x85EBCA6B) & 0xFFFFFFFF)
    x ^= x >> np.uint32(16)
    x *= np.uint32(0x7FEB352D)
    x ^= x >> np.uint32(15)
    x *= np.uint32(0x846CA68B)
    x ^= x >> np.uint32(16)
    return (((x >> np.uint32(16)).astype(np.uint64) * n) >> np.uint64(16)).astype(np.int32)


def skip_without_mnist(error):
    """Skips a test that needs the MNIST set when it is not there, except in CI (CI set), where a
    missing set fails: the suite would otherwise go green without its real-data tests."""
    ci = os.environ.get("CI", "")
    if ci and ci != "false":
        pytest.fail(f"CI: the MNIST data set is missing; fetch it with scripts/fetch_mnist.sh "
                    f"(scripts/test.sh does): {error}")
    pytest.skip(f"MNIST data not fetched: {error}")
