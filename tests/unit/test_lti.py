"""autopilot.control.lti against python-control: the routines the vehicles design with at build
time (without importing python-control) must give python-control's numbers, so that a gain,
an observer and every trajectory flown on them stay what they were."""

import sys

import control as ct
import numpy as np
import pytest

from autopilot.control import lti


def _plant(n=6, m=2, seed=4):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n)) - 1.5 * np.eye(n)
    B = rng.normal(size=(n, m))
    return A, B


def _exact(a, b):
    """Bit for bit, and nothing non-finite to hide behind."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and np.all(np.isfinite(a))
    assert np.array_equal(a, b), np.max(np.abs(a - b))


def test_c2d_zoh_is_control_c2d():
    A, B = _plant()
    sysd = ct.c2d(ct.ss(A, B, np.eye(6), 0), 0.02, method="zoh")
    Ad, Bd = lti.c2d_zoh(A, B, 0.02)
    _exact(Ad, sysd.A)
    _exact(Bd, sysd.B)


def test_lqr_is_control_lqr():
    A, B = _plant()
    Q, R = np.diag([1.0, 2.0, 3.0, 0.5, 0.1, 10.0]), np.diag([0.3, 2.0])
    for got, want in zip(lti.lqr(A, B, Q, R), ct.lqr(A, B, Q, R)):
        _exact(got, want)


def test_dlqr_is_control_dlqr():
    A, B = _plant()
    Ad, Bd = lti.c2d_zoh(A, B, 0.01)
    Q, R = np.diag([100.0, 1000.0, 0.0, 0.0, 1.0, 0.0]), 3.0 * np.eye(2)
    for got, want in zip(lti.dlqr(Ad, Bd, Q, R), ct.dlqr(Ad, Bd, Q, R)):
        _exact(got, want)


def test_dlqe_is_control_dlqe():
    A, _ = _plant(n=9, m=3)
    Ad, _ = lti.c2d_zoh(A, np.zeros((9, 1)), 0.01)
    C = np.eye(9)[:3]
    QN, RN = np.diag(np.linspace(0.0, 1.0, 9)) * 0.01, np.diag([3240.0, 3240.0, 0.01])
    for got, want in zip(lti.dlqe(Ad, np.eye(9), C, QN, RN), ct.dlqe(Ad, np.eye(9), C, QN, RN)):
        _exact(got, want)


def test_place_is_control_place_and_places_the_poles():
    A, B = _plant(n=4, m=2)
    poles = [-0.8, complex(-0.35, 0.357), complex(-0.35, -0.357), -0.0346]
    K = lti.place(A, B, poles)
    _exact(K, ct.place(A, B, poles))
    got = np.sort_complex(np.linalg.eigvals(A - B @ K))
    assert got == pytest.approx(np.sort_complex(np.asarray(poles, dtype=complex)), abs=1e-9)


def test_ctrb_is_control_ctrb():
    A, B = _plant()
    assert lti.ctrb(A, B) == pytest.approx(ct.ctrb(A, B), rel=1e-12, abs=1e-12)


def test_linear_model_round_trips_through_statespace():
    A, B = _plant(n=3, m=1)
    m = lti.LinearModel.of(A, B, states=["a", "b", "c"], inputs=["u"], name="t")
    s = m.to_statespace()
    assert (m.nstates, m.ninputs, m.noutputs) == (3, 1, 3)
    _exact(s.A, A)
    _exact(s.D, np.zeros((3, 1)))
    assert tuple(s.state_labels) == ("a", "b", "c") and tuple(s.input_labels) == ("u",)
    with pytest.raises(ValueError, match="inconsistent"):
        lti.LinearModel.of(A, B[:2])


POLES = [-0.8, complex(-0.35, 0.357), complex(-0.35, -0.357), -0.0346]


def test_place_memo_reads_back_the_same_bits_without_importing_scipy_signal(tmp_path, monkeypatch):
    monkeypatch.setenv("MAVSITL_CACHE_DIR", str(tmp_path))
    A, B = _plant(n=4, m=2, seed=7)
    want = ct.place(A, B, POLES)
    _exact(lti.place(A, B, POLES), want)
    assert len(list(tmp_path.glob("place-yt-*.npy"))) == 1
    monkeypatch.setitem(sys.modules, "scipy.signal", None)  # any import of it now fails
    _exact(lti.place(A, B, POLES), want)
    with pytest.raises(ImportError):
        lti.place(A, B, [-1.0, -2.0, -3.0, -4.0])  # another key: computed, so scipy.signal needed


def test_place_memo_recomputes_a_stored_gain_that_does_not_place_the_poles(tmp_path, monkeypatch):
    monkeypatch.setenv("MAVSITL_CACHE_DIR", str(tmp_path))
    A, B = _plant(n=4, m=2, seed=7)
    lti.place(A, B, POLES)
    (entry,) = tmp_path.glob("place-yt-*.npy")
    np.save(entry, np.zeros((2, 4)))  # right shape, wrong gain
    _exact(lti.place(A, B, POLES), ct.place(A, B, POLES))
    _exact(np.load(entry), ct.place(A, B, POLES))  # and the entry is put right
    entry.write_bytes(b"not an array")
    _exact(lti.place(A, B, POLES), ct.place(A, B, POLES))


def test_place_memo_off_or_unwritable_still_places(tmp_path, monkeypatch):
    A, B = _plant(n=4, m=2, seed=7)
    monkeypatch.setenv("MAVSITL_CACHE_DIR", "")
    _exact(lti.place(A, B, POLES), ct.place(A, B, POLES))
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    monkeypatch.setenv("MAVSITL_CACHE_DIR", str(blocker / "sub"))  # cannot be created
    _exact(lti.place(A, B, POLES), ct.place(A, B, POLES))
    assert list(tmp_path.iterdir()) == [blocker]


def test_a_fresh_placement_has_the_memos_layout_so_products_give_the_same_bits(tmp_path, monkeypatch):
    """A memoised gain comes back C-ordered; the fresh one must too, else a product with it
    (another BLAS path) differs in the last bits between a machine's first launch and later
    ones (DORA's observer gain did, and its compiled observer check then failed)."""
    A, B = _plant(n=9, m=3, seed=11)
    poles = [-0.5, -0.6, -0.7, -0.8, -0.9, -1.0, -1.1, -1.2, -1.3]
    monkeypatch.setenv("MAVSITL_CACHE_DIR", str(tmp_path))
    fresh = lti.place(A, B, poles)
    memo = lti.place(A, B, poles)
    assert fresh.flags.c_contiguous and memo.flags.c_contiguous
    v = np.random.default_rng(3).normal(size=(9, 200))
    assert np.array_equal(fresh.T @ v[:3], memo.T @ v[:3]) and np.array_equal(fresh @ v, memo @ v)
