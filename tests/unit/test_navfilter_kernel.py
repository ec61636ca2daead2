"""The compiled navigation filter (autopilot/navfilter_kernel.py) against filterpy's
KalmanFilter, the reference: the same state and covariance, bit for bit."""

from __future__ import annotations

import functools
from types import SimpleNamespace

import numpy as np
import pytest
from support import compiled_kernel_or_skip

from autopilot.estimation import Estimator

pytest.importorskip("filterpy")


@pytest.fixture(scope="module")
def kernel():
    return compiled_kernel_or_skip("autopilot.navfilter_kernel")


@pytest.mark.parametrize("imu_hz", [100, 400])
def test_compiled_predict_and_updates_equal_filterpys_bit_for_bit(kernel, imu_hz):
    e = Estimator(imu_rate_hz=imu_hz)
    gps, baro = (e._r_gps, e._h_gps), (e._r_baro, e._h_baro)
    assert kernel.agrees(e._make_kf(), e._make_kf(), gps, baro, n=500)


def test_a_chain_of_steps_stays_equal_to_filterpys(kernel):
    """Predicts and updates in a flight's order, each from the filter's own last result."""
    e = Estimator(imu_rate_hz=100)
    ref, fast = e._make_kf(), e._make_kf()
    methods = kernel.fast_methods(fast)
    rng = np.random.default_rng(5)
    for k in range(1000):
        u = rng.normal(size=3)
        ref.predict(u=u)
        methods["predict"](u=u)
        if k % 2 == 0:
            z = ref.x[2:3] + rng.normal(size=1) * 0.4
            ref.update(z, R=e._r_baro, H=e._h_baro)
            methods["update"](z, R=e._r_baro, H=e._h_baro)
        if k % 10 == 0:
            z = ref.x[[0, 1, 3, 4, 5]] + rng.normal(size=5) * 0.5
            ref.update(z, R=e._r_gps, H=e._h_gps)
            methods["update"](z, R=e._r_gps, H=e._h_gps)
        assert np.array_equal(ref.x, fast.x) and np.array_equal(ref.P, fast.P)
    assert np.trace(ref.P) < 100.0  # the updates did converge it


def test_a_kernel_that_differs_is_refused_and_filterpy_stays(kernel, capsys):
    def off_methods(kf):
        """The real kernel with its predict one ulp off."""
        m = kernel.fast_methods(kf)

        def predict(u=None):
            m["predict"](u)
            kf.x = np.nextafter(kf.x, np.inf)

        return {**m, "predict": predict}

    off = SimpleNamespace(
        attitude_agrees=kernel.attitude_agrees,
        attitude_step=kernel.attitude_step,
        fast_methods=off_methods,
        agrees=functools.partial(kernel.agrees, methods=off_methods),
    )
    e = Estimator(imu_rate_hz=100)
    assert not e.use_compiled_filter(off)
    assert "differ from the Python ones" in capsys.readouterr().err
    assert "predict" not in vars(e.kf)  # the library's method
    assert "_attitude_step" not in vars(e)  # the Python attitude step


def test_compiled_attitude_step_equals_the_python_one(kernel):
    assert kernel.attitude_agrees(n=3000, seed=9)


def test_the_swap_reaches_a_filter_built_before_or_after_it(kernel):
    before, after = Estimator(imu_rate_hz=100), Estimator(imu_rate_hz=100)
    kf = before.kf
    assert before.use_compiled_filter(kernel) and after.use_compiled_filter(kernel)
    assert "predict" in vars(kf) and "update" in vars(kf)
    assert "predict" in vars(after.kf) and "update" in vars(after.kf)
    assert before._attitude_step is kernel.attitude_step
