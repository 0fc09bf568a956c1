"""The nexting learner from Python: a batch of TD(lambda) agents against a numpy TD(lambda)."""

import numpy as np
import pytest

import shoal


def numpy_td(theta, trace, s, c, s2, kind, gammas, lam, alpha):
    """Tabular multi-timescale TD(lambda), accumulating traces, one agent (docs/nexting.md)."""
    for p, g in enumerate(gammas):
        v2 = 0.0 if kind == 1 else theta[p, s2]
        delta = c + g * v2 - theta[p, s]
        trace[p] *= g * lam
        trace[p, s] += 1.0
        theta[p] += alpha * delta * trace[p]
        if kind in (1, 2):
            trace[p] = 0.0


def test_batch_matches_numpy_td():
    agents, n, gammas = 64, 10, [0.0, 0.5, 0.9]
    td = shoal.TdAgents(agents, n, gammas=gammas, lam=0.8, alpha=0.1, num_threads=2)
    theta = np.zeros((agents, len(gammas), n))
    trace = np.zeros_like(theta)
    rng = np.random.default_rng(0)
    s = rng.integers(0, n, agents)
    for _ in range(200):
        s2 = (s + rng.integers(-1, 2, agents)) % n
        c = (s2 == 0).astype(np.float32)
        kind = np.where(rng.random(agents) < 0.05, 1, 0).astype(np.uint8)
        td.update(s[:, None].astype(np.int32), c, s2[:, None].astype(np.int32), kind)
        for i in range(agents):
            numpy_td(theta[i], trace[i], s[i], c[i], s2[i], kind[i], gammas, 0.8, 0.1)
        s = s2
    np.testing.assert_allclose(td.weights(), theta, rtol=1e-4, atol=1e-5)
    assert np.abs(theta).max() > 0.1  # it learned something
    pred = td.predict(s[:, None].astype(np.int32))
    np.testing.assert_allclose(pred, theta[np.arange(agents), :, s], rtol=1e-4, atol=1e-5)


def test_bad_inputs():
    td = shoal.TdAgents(4, 10, gammas=[0.5])
    one = np.zeros((4, 1), dtype=np.int32)
    with pytest.raises(ValueError, match=r"active must have shape \(4,1,\), got \(3,1,\)"):
        td.update(np.zeros((3, 1), dtype=np.int32), np.zeros(4), one, np.zeros(4, np.uint8))
    with pytest.raises(ValueError, match="10"):
        td.update(np.full((4, 1), 10, dtype=np.int32), np.zeros(4), one, np.zeros(4, np.uint8))
    with pytest.raises(ValueError, match="kind 7 of agent 0"):
        td.update(one, np.zeros(4), one, np.full(4, 7, np.uint8))
    with pytest.raises(ValueError, match="gamma"):
        shoal.TdAgents(4, 10, gammas=[1.0])
    assert np.all(td.weights() == 0)  # nothing changed
