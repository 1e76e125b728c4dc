"""simulate() and plot_trajectory()."""
from __future__ import annotations

import numpy as np
import pytest

from core.sim.simulate import plot_trajectory, simulate


def test_simulate_times_and_plot(body, tmp_path):
    tr = simulate(body, None, [20.0], duration=1.05, dt=0.1)
    assert tr.states.shape == (12, 12) and tr.times[-1] == pytest.approx(1.05)
    np.testing.assert_allclose(np.diff(tr.times), 1.05 / 11)
    assert tr.velocity[-1, 0] > 0 and tr.position[-1, 0] > 0
    out = plot_trajectory(tr, tmp_path / "traj.png", title="test")
    assert out.stat().st_size > 10_000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_per_step_thrusts(body):
    thrusts = np.r_[np.full(5, 30.0), np.zeros(5)][:, None]
    tr = simulate(body, None, thrusts, duration=1.0, dt=0.1)
    u = tr.velocity[:, 0]
    assert np.all(np.diff(u[:6]) > 0) and np.all(np.diff(u[6:]) < 0)  # speeds up, then coasts down
