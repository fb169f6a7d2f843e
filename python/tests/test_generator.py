"""The control prediction generator (Section 2.2) against a direct rollout.

The rollout below follows semantics.md literally: it runs the model (1)
recursively for every prediction and solves the controller equations (3) one
by one, using neither the Diophantine equation nor the matrices of (10)-(20).
"""

import numpy as np
import pytest

from npc_fmu.config import (
    DC_MOTOR_C,
    DC_MOTOR_D,
    PENDULUM_C,
    PENDULUM_D,
    GeneratorConfig,
    example1,
    example2,
)
from npc_fmu.reference import Generator, PredictiveDesign, diophantine, trim

from cases import RANDOM_MODEL
from conftest import WIDTHS


@pytest.mark.parametrize("seed", range(20))
def test_diophantine_identity(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 9))
    A = rng.normal(size=n + 1)
    A[0] = rng.choice([-1, 1]) * rng.uniform(0.5, 2.0)
    A[-1] = A[-1] if n == 0 else rng.choice([-1, 1]) * rng.uniform(0.1, 1.0)
    j = int(rng.integers(1, 30))
    E, F = diophantine(A, j)
    assert E.size == j and F.size == max(n, 1)
    lhs = np.convolve(A, E)
    lhs[j : j + F.size] += F
    expected = np.zeros(lhs.size)
    expected[0] = 1.0
    scale = max(1.0, np.abs(np.convolve(A, E)).max())
    np.testing.assert_allclose(lhs, expected, rtol=0, atol=1e-12 * scale)


def model_output(a, b, d, y, u, tau):
    """y(τ) of A y = z^-d B u from the callables y(·) and u(·)."""
    acc = sum(b[j] * u(tau - d - j) for j in range(b.size))
    acc -= sum(a[j] * y(tau - j) for j in range(1, a.size))
    return acc / a[0]


def rollout_packet(cfg: GeneratorConfig, measured: dict, U: list, R: list, t: int):
    """u(t+i|t), i = 0..N, by recursion, from the accepted measurements, the
    generator's own past first controls U and the received references R."""
    a, b, c, dd = trim(cfg.A), trim(cfg.B), trim(cfg.C), trim(cfg.D)
    d, N, f, p = cfg.delay, cfg.N, cfg.feedback_delay, cfg.preview

    Y: dict[int, float] = {}

    def Y_t(tau):
        return Y[tau] if tau >= 0 else 0.0

    def U_past(tau):
        return U[tau] if tau >= 0 else 0.0

    for tau in range(t - f + 1):
        Y[tau] = measured[tau] if tau in measured else model_output(a, b, d, Y_t, U_past, tau)

    def r_hat(tau):
        k = min(tau - p, t)
        return R[k] if k >= 0 else 0.0

    def predict(origin, controls, target):
        """The model run from Y_t up to `origin`, evaluated at `target`."""
        run: dict[int, float] = {}

        def y(tau):
            return run[tau] if tau > origin else Y_t(tau)

        for tau in range(origin + 1, target + 1):
            run[tau] = model_output(a, b, d, y, controls, tau)
        return y(target)

    future: list[float] = []

    def controls_now(tau):
        return U_past(tau) if tau < t else future[tau - t]

    def residual(i):
        """C ũ - D ẽ of equation i of (3), with u(t+i|t) = future[i]."""
        lhs = sum(c[l] * (future[i - l] if l <= i else U_past(t + i - l)) for l in range(c.size))
        rhs = 0.0
        for l in range(dd.size):
            if l <= i:
                tau = t + d + i - l
                error = r_hat(tau) - predict(t - f, controls_now, tau)
            else:
                tau = t + i - l  # the error predicted at its own time τ
                error = r_hat(tau + d) - predict(tau - f, U_past, tau + d)
            rhs += dd[l] * error
        return lhs - rhs

    for i in range(N + 1):
        # Equation i is affine in u(t+i|t): find its root from two evaluations.
        future.append(0.0)
        r0 = residual(i)
        future[i] = 1.0
        r1 = residual(i)
        future[i] = -r0 / (r1 - r0)
    return np.array(future), Y_t, U_past, r_hat


GENERATORS = {
    "example1": (example1("random").generator, 45),
    "example2": (example2("c").generator, 80),
    "random-model": (RANDOM_MODEL, 80),
    "no-horizon": (
        GeneratorConfig(
            A=(1.0, -0.9), B=(0.3,), delay=1, C=(1.0, -1.0), D=DC_MOTOR_D,
            N=0, feedback_delay=0, preview=0,
        ),
        60,
    ),
}


@pytest.mark.parametrize("name", GENERATORS)
def test_generator_matches_rollout_and_closed_form(name):
    """Eq. (20) solved per sample equals the direct rollout, and so does the
    closed form (21) evaluated on the rollout's own histories."""
    cfg, steps = GENERATORS[name]
    d, N, f = cfg.delay, cfg.N, cfg.feedback_delay
    generator = Generator(cfg, WIDTHS)
    P, Q, S = PredictiveDesign(cfg.A, cfg.B, d, cfg.C, cfg.D, N, f).closed_form()
    rng = np.random.default_rng(len(name))
    measured: dict[int, float] = {}
    last_accepted, U, R = -1, [], []
    for t in range(steps):
        # Packets of every kind: fresh, late, duplicated, from the future, none, NaN.
        kind = rng.random()
        stamp = t - int(rng.integers(0, f + 4))
        if kind < 0.1:
            stamp = -1
        elif kind < 0.15:
            stamp = t + 1
        elif kind < 0.25:
            stamp = last_accepted
        y = rng.normal(size=WIDTHS.measurements)
        if rng.random() < 0.05:
            y[int(rng.integers(0, WIDTHS.measurements))] = np.nan
        r = float(rng.normal())
        if 0 <= stamp <= t and stamp > last_accepted and np.all(np.isfinite(y)):
            last_accepted = stamp
            measured.update({stamp - j: y[j] for j in range(WIDTHS.measurements) if stamp - j >= 0})
        R.append(r)

        out_stamp, packet = generator.step(t, stamp, y, r)
        expected, Y_t, U_past, r_hat = rollout_packet(cfg, measured, U, R, t)
        U.append(expected[0])

        scale = max(1.0, np.abs(expected).max())
        assert out_stamp == t
        np.testing.assert_allclose(packet[: N + 1], expected, rtol=0, atol=1e-10 * scale)
        assert np.all(packet[N + 1 :] == 0.0)
        r_hist = [r_hat(t + d + N - k) for k in range(P.shape[1])]
        y_hist = [Y_t(t - f - k) for k in range(Q.shape[1])]
        u_hist = [U_past(t - 1 - k) for k in range(S.shape[1])]
        closed = P @ r_hist - Q @ y_hist - S @ u_hist
        np.testing.assert_allclose(closed, expected, rtol=0, atol=1e-10 * scale)


def test_closed_form_degrees_match_the_paper():
    """Degrees below eq. (21): P_i <= nd + N, Q_i <= nd + n - 1,
    S_i <= max(nc - i - 1, nd + m + f + d - 2)."""
    cfg = RANDOM_MODEL
    design = PredictiveDesign(cfg.A, cfg.B, cfg.delay, cfg.C, cfg.D, cfg.N, cfg.feedback_delay)
    P, Q, S = design.closed_form()
    n, m, nc, nd = len(cfg.A) - 1, len(cfg.B) - 1, len(cfg.C) - 1, len(cfg.D) - 1
    f, d = cfg.feedback_delay, cfg.delay
    assert P.shape[1] == nd + cfg.N + 1
    assert Q.shape[1] == nd + n
    assert S.shape[1] == max(nc, nd + m + f + d - 1)
    assert np.abs(P[:, -1]).max() > 0 and np.abs(Q[:, -1]).max() > 0 and np.abs(S[:, -1]).max() > 0


def test_design_rejects_a_singular_controller():
    # c0 + d0 b0 / a0 = 1 - 2 * 0.5 = 0: equation (3) cannot be solved for u(t+i|t).
    with pytest.raises(ValueError):
        PredictiveDesign([1.0, -0.5], [0.5], 1, [1.0], [-2.0], 2, 0)


def test_l_plus_m_is_lower_triangular_with_the_spec_denominator():
    for A, B, C, D in [
        ((1.0, -2.099, 1.0), (-0.005041, -0.005041), PENDULUM_C, PENDULUM_D),
        ((1.0, -1.088, 0.2369), (0.009201, 0.005709), DC_MOTOR_C, DC_MOTOR_D),
    ]:
        design = PredictiveDesign(A, B, 1, C, D, 4, 2)
        # (L+M) is lower triangular with c0 + d0 b0 / a0 on its diagonal.
        assert np.allclose(np.triu(design.LM, 1), 0.0)
        assert np.allclose(np.diag(design.LM), C[0] + D[0] * B[0] / A[0])
