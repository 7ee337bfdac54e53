import control
import numpy as np
import pytest

from aodi.errors import ModelError
from aodi.models import TransferFunction
from aodi.statespace import StateSpace, append, close_loop


def test_close_loop_matches_python_control_feedback():
    G = TransferFunction([1.0, 2.0], [1.0, 3.0, 1.0, 4.0]).to_ss()
    K = TransferFunction([5.0, 1.0], [1.0, 0.0]).to_ss()
    blocks = append(K, G)  # in [e, u], out [u, y]
    # e = r - y, u_G = u ; output y
    loop = close_loop(blocks, M=[[0, -1], [1, 0]], N=[[1], [0]], outputs=[[0, 1]])
    ref = control.feedback(
        control.tf([5.0, 1.0], [1.0, 0.0]) * control.tf([1.0, 2.0], [1.0, 3.0, 1.0, 4.0]), 1
    )
    w = np.logspace(-2, 2, 30)
    np.testing.assert_allclose(loop.freqresp(w)[:, 0, 0], ref(1j * w), rtol=1e-10)
    np.testing.assert_allclose(
        np.sort_complex(loop.poles()), np.sort_complex(ref.poles()), rtol=1e-8
    )


def test_ill_posed_loop_is_rejected():
    one = StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[1.0]])
    with pytest.raises(ModelError, match="ill-posed"):
        close_loop(one, M=[[1.0]], N=[[1.0]])


def test_shapes_are_checked_and_objects_are_immutable():
    with pytest.raises(ModelError, match="B has shape"):
        StateSpace([[0.0]], [[1.0, 2.0]], [[1.0]], [[0.0]])
    with pytest.raises(ModelError, match="NaN"):
        StateSpace([[np.nan]], [[1.0]], [[1.0]], [[0.0]])
    sys = StateSpace([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(AttributeError):
        sys.A = 3  # type: ignore[misc]
    with pytest.raises(ValueError):
        sys.A[0, 0] = 2.0


def test_balancing_keeps_the_transfer_function():
    sys = StateSpace([[-1.0, 1e4], [0.0, -2.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    bal = sys.balanced()
    w = np.logspace(-1, 2, 10)
    np.testing.assert_allclose(bal.freqresp(w), sys.freqresp(w), rtol=1e-12)
    assert np.abs(bal.A).max() < np.abs(sys.A).max()


def test_a_state_space_pickles_and_stays_immutable():
    import pickle

    sys = StateSpace([[-1.0, 2.0], [0.0, -3.0]], [[1.0], [1.0]], [[1.0, 0.0]], [[0.5]], delay=0.2)
    w = np.array([0.0, 1.0, 10.0])
    before = sys.freqresp(w)  # with its Hessenberg form cached
    copy = pickle.loads(pickle.dumps(sys))
    for name in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(copy, name), getattr(sys, name))
    assert copy.delay == 0.2
    np.testing.assert_array_equal(copy.freqresp(w), before)
    with pytest.raises(AttributeError):
        copy.delay = 1.0  # type: ignore[misc]


def test_close_loop_refuses_a_delay_and_connect_keeps_it():
    # close_loop() used to drop a StateSpace's delay silently
    from aodi.delay import connect
    from aodi.errors import ModelError

    G = StateSpace([[-1.0]], [[1.0]], [[1.0]], [[0.0]], delay=0.3)
    with pytest.raises(ModelError, match="delay"):
        close_loop(G, M=[[-1.0]], N=[[1.0]])
    loop = connect(G, M=[[-1.0]], N=[[1.0]])  # y/r = e^{-0.3 s}/(s + 1 + e^{-0.3 s})
    s = 1j * np.array([0.1, 1.0, 5.0])
    expected = np.exp(-0.3 * s) / (s + 1 + np.exp(-0.3 * s))
    np.testing.assert_allclose(loop.evaluate(s)[:, 0, 0], expected, rtol=1e-12)
    assert loop.delays == (0.3,)


@pytest.mark.parametrize("seed", range(5))
def test_block_diagonal_is_scipys(seed):
    # the independent check: scipy.linalg.block_diag, with empty blocks among the others
    import scipy.linalg

    from aodi.statespace import block_diagonal

    rng = np.random.default_rng(seed)
    blocks = [rng.normal(size=(int(rng.integers(0, 4)), int(rng.integers(0, 4)))) for _ in range(4)]
    np.testing.assert_array_equal(block_diagonal(*blocks), scipy.linalg.block_diag(*blocks))
