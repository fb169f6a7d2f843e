"""Numpy reference implementation of networked predictive control.

Written from Liu, Mu, Rees and Chai (IFAC 2005) with its ERRATA and from
docs/semantics.md, which fixes the sample-by-sample behaviour. Polynomials in
z^-1 are coefficient arrays: index k multiplies z^-k.

Every component is advanced by calling its methods once per sample, with
t = 0, 1, 2, ... in the dependency order of `simulate_loop`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .config import (
    ChannelConfig,
    CompensatorConfig,
    GeneratorConfig,
    LoopConfig,
    PlantConfig,
    Reference,
    reference_function,
    sample_count,
)
from .descriptions import PacketWidths, committed_packet_widths

# ---------------------------------------------------------------- random numbers

MASK64 = (1 << 64) - 1
GOLDEN_GAMMA = 0x9E3779B97F4A7C15
STREAM_DELAY, STREAM_DROP, STREAM_NOISE_RADIUS, STREAM_NOISE_ANGLE = 1, 2, 3, 4


def mix64(x: int) -> int:
    """SplitMix64's step and finaliser, with 64-bit wrapping: mix(k·γ) for k = 0, 1, ...
    is the sequential SplitMix64 stream seeded 0."""
    z = (x + GOLDEN_GAMMA) & MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return z ^ (z >> 31)


def bits(seed: int, index: int, stream: int) -> int:
    """Counter-based draw: seed and index are taken as 64-bit two's complement."""
    return mix64(mix64(mix64(seed & MASK64) ^ stream) ^ (index & MASK64))


def uniform01(seed: int, index: int, stream: int) -> float:
    """U(seed, index, stream) in [0, 1), 53 bits."""
    return (bits(seed, index, stream) >> 11) * 2.0**-53


def uniform_int(seed: int, index: int, stream: int, lo: int, hi: int) -> int:
    """Uniform integer on lo..hi by the 128-bit multiply-shift (no modulo bias)."""
    if hi < lo:
        raise ValueError(f"empty range {lo}..{hi}")
    return lo + ((bits(seed, index, stream) * (hi - lo + 1)) >> 64)


def gaussian(seed: int, t: int) -> float:
    """Standard normal g(seed, t) by Box-Muller on streams 3 and 4."""
    radius = math.sqrt(-2.0 * math.log(1.0 - uniform01(seed, t, STREAM_NOISE_RADIUS)))
    return radius * math.cos(2.0 * math.pi * uniform01(seed, t, STREAM_NOISE_ANGLE))


# ---------------------------------------------------------------- polynomials


def trim(p: Sequence[float]) -> np.ndarray:
    """Coefficients up to the last nonzero one (the degree, as the FMUs read it)."""
    p = np.asarray(p, dtype=float)
    nonzero = np.flatnonzero(p)
    return p[: nonzero[-1] + 1].copy() if nonzero.size else np.zeros(1)


def diophantine(A: Sequence[float], j: int) -> tuple[np.ndarray, np.ndarray]:
    """E_j, F_j with A E_j + z^-j F_j = 1, deg E_j = j - 1, deg F_j = n - 1
    (eq. (7) as corrected by errata 1; used with j = d + i + f)."""
    A = trim(A)
    if A[0] == 0.0 or j < 1:
        raise ValueError("need A(0) != 0 and j >= 1")
    n = A.size - 1
    E = np.zeros(j)
    # Long division of 1 by A: the first j coefficients of 1/A.
    for k in range(j):
        acc = 1.0 if k == 0 else 0.0
        for i in range(1, min(k, n) + 1):
            acc -= A[i] * E[k - i]
        E[k] = acc / A[0]
    remainder = -np.convolve(A, E)
    remainder[0] += 1.0
    F = np.zeros(max(n, 1))
    tail = remainder[j:]
    F[: tail.size] = tail
    return E, F


def _shifted(p: np.ndarray, shift: int, width: int) -> np.ndarray:
    """z^-shift p as a row of `width` coefficients."""
    row = np.zeros(width)
    row[shift : shift + p.size] = p
    return row


# ---------------------------------------------------------------- generator design


class PredictiveDesign:
    """The matrices of Section 2.2 for horizon N and backward delay f.

    Row i of every object belongs to u(t+i|t) (i = 0..N). Polynomial vectors are
    2-D arrays whose row i holds the coefficients of the i-th polynomial in the
    history it multiplies (errata 10: past values are those computed at their own
    time):
      F, DF  on Y(t-f-k)          (eqs. (11), (18))
      G, H, Gamma, GammaH  on U(t-1-k) = u(t-1-k|t-1-k)  (eqs. (10), (17), (19))
      DR     on r(t+d+N-k)         (the reference of eq. (21))
    M1, L, M are the (N+1)x(N+1) matrices of (10), (17), (19).
    """

    def __init__(self, A, B, d: int, C, D, N: int, f: int):
        self.A, self.B, self.C, self.D = trim(A), trim(B), trim(C), trim(D)
        self.d, self.N, self.f = d, N, f
        n, m = self.A.size - 1, self.B.size - 1
        nc, nd = self.C.size - 1, self.D.size - 1
        rows = N + 1
        width_y = nd + max(n, 1)
        width_u = max(nc, nd + m + d + f - 1, 1)
        width_r = N + nd + 1

        # eq. (8): y^(t+d+i|t) = F_{d+i+f} y(t-f) + B E_{d+i+f} u(t+i)
        self.E, F_list, self.BE = [], [], []
        for i in range(rows):
            E, F = diophantine(self.A, d + i + f)
            self.E.append(E)
            F_list.append(F)
            self.BE.append(np.convolve(self.B, E))
        self.F = np.array([_shifted(F, 0, width_y) for F in F_list])

        # eq. (10): split B E_{d+i+f} u(t+i) into future (M1) and past (G) controls.
        self.M1 = np.zeros((rows, rows))
        self.G = np.zeros((rows, width_u))
        for i, BE in enumerate(self.BE):
            self.M1[i, : i + 1] = BE[i::-1]
            self.G[i] = _shifted(BE[i + 1 :], 0, width_u)

        # eq. (17): C u(t+i|t) = H_i u(t-1|t-1) + (L U)_i
        self.L = np.zeros((rows, rows))
        self.H = np.zeros((rows, width_u))
        for i in range(rows):
            for l, c in enumerate(self.C):
                if l <= i:
                    self.L[i, i - l] = c
                else:
                    self.H[i, l - i - 1] = c

        # eqs. (18)-(19): D applied to the predictions and references. A term
        # d_l with l > i reaches back to the prediction y^(τ+d|τ) made at
        # τ = t+i-l < t, i.e. F_{d+f} y(τ-f) + B E_{d+f} u(τ) with past controls.
        self.M = np.zeros((rows, rows))
        self.Gamma = np.zeros((rows, width_u))
        self.DF = np.zeros((rows, width_y))
        self.DR = np.zeros((rows, width_r))
        for i in range(rows):
            for l, dl in enumerate(self.D):
                self.DR[i, N - i + l] = dl
                if l <= i:
                    self.M[i] += dl * self.M1[i - l]
                    self.Gamma[i] += dl * self.G[i - l]
                    self.DF[i] += dl * self.F[i - l]
                else:
                    self.Gamma[i] += dl * _shifted(self.BE[0], l - i - 1, width_u)
                    self.DF[i] += dl * _shifted(F_list[0], l - i, width_y)
        self.GammaH = self.Gamma + self.H
        self.LM = self.L + self.M
        if not np.all(np.isfinite(self.LM)) or np.any(np.diag(self.LM) == 0.0):
            raise ValueError("c0 + d0 b0 / a0 must be nonzero")

    def solve(self, r_hist: np.ndarray, y_hist: np.ndarray, u_hist: np.ndarray) -> np.ndarray:
        """U(t|t) of eq. (20): (L+M) U = D R - (D F) y - (Gamma + H) u, with
        r_hist[k] = r(t+d+N-k), y_hist[k] = Y(t-f-k), u_hist[k] = U(t-1-k)."""
        rhs = self.DR @ r_hist - self.DF @ y_hist - self.GammaH @ u_hist
        return np.linalg.solve(self.LM, rhs)

    def closed_form(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """P, Q, S of eq. (21): U(t|t) = P r(t+d+N) - Q y(t-f) - S u(t-1|t-1),
        row i holding the coefficients of P_i, Q_i, S_i."""
        solve = lambda rhs: np.linalg.solve(self.LM, rhs)  # noqa: E731
        return solve(self.DR), solve(self.DF), solve(self.GammaH)


# ---------------------------------------------------------------- components


class Plant:
    """ArxPlant: a0 y(t) = -Σ a_j y(t-j) + Σ b_j u(t-d-j) + noiseStd g(seed, t) for t >= 1,
    y(-j) = y0[j] for j = 0..8, u(τ) = 0 for τ < 0."""

    def __init__(self, cfg: PlantConfig):
        self.A, self.B, self.d = trim(cfg.A), trim(cfg.B), cfg.delay
        if self.A[0] == 0.0 or self.d < 1:
            raise ValueError("the plant needs a0 != 0 and delay >= 1")
        self.noise_std, self.seed = cfg.noise_std, cfg.seed
        self._y0 = np.zeros(9)
        self._y0[: len(cfg.y0)] = cfg.y0
        self._y: list[float] = []
        self._u: list[float] = []

    def _past_y(self, tau: int) -> float:
        return self._y[tau] if tau >= 0 else self._y0[-tau]

    def _past_u(self, tau: int) -> float:
        return self._u[tau] if tau >= 0 else 0.0

    def output(self, t: int) -> float:
        """y(t); it depends only on inputs up to t - d."""
        assert t == len(self._y)
        if t == 0:
            return float(self._y0[0])
        acc = sum(b * self._past_u(t - self.d - j) for j, b in enumerate(self.B))
        acc -= sum(a * self._past_y(t - j) for j, a in enumerate(self.A) if j > 0)
        acc += self.noise_std * gaussian(self.seed, t)
        return acc / self.A[0]

    def apply(self, t: int, u: float) -> None:
        """Commit sample t with input u(t)."""
        self._y.append(self.output(t))
        self._u.append(u)


class Generator:
    """NpcGenerator: the control prediction generator of Section 2.2, sending
    packets of `widths.controls` entries and reading `widths.measurements` outputs."""

    def __init__(self, cfg: GeneratorConfig, widths: PacketWidths):
        if not 0 <= cfg.N < widths.controls or cfg.feedback_delay < 0 or cfg.preview < 0:
            raise ValueError(
                f"need 0 <= N <= {widths.controls - 1}, feedbackDelay >= 0, preview >= 0"
            )
        if cfg.delay < 1:
            raise ValueError("the generator needs delay >= 1")
        self.design = PredictiveDesign(
            cfg.A, cfg.B, cfg.delay, cfg.C, cfg.D, cfg.N, cfg.feedback_delay
        )
        self.d, self.N, self.f, self.p = cfg.delay, cfg.N, cfg.feedback_delay, cfg.preview
        self.widths = widths
        self._last_stamp = -1  # newest accepted measurement stamp
        self._measured: dict[int, float] = {}
        self._Y: list[float] = []  # effective outputs Y_t(0..t-f)
        self._first_stale = 0  # Y from here on must be recomputed
        self._U: list[float] = []  # U(τ) = u(τ|τ)
        self._R: list[float] = []  # R(τ) = the r received at τ = r(τ+p)

    def _accept(self, t: int, stamp: int, y: Sequence[float]) -> None:
        y = np.asarray(y[: self.widths.measurements], dtype=float)
        if not (self._last_stamp < stamp <= t and np.all(np.isfinite(y))):
            return
        self._last_stamp = stamp
        for j, value in enumerate(y):
            if stamp - j >= 0:
                self._measured[stamp - j] = float(value)
        self._first_stale = min(self._first_stale, max(stamp - y.size + 1, 0))

    def _y_at(self, tau: int) -> float:
        return self._Y[tau] if tau >= 0 else 0.0

    def _u_at(self, tau: int) -> float:
        return self._U[tau] if tau >= 0 else 0.0

    def _update_outputs(self, t: int) -> None:
        """Y_t(τ) for τ <= t - f: measured where a packet provided it, else the
        model's prediction from earlier Y_t and the generator's own controls U."""
        a, b, d = self.design.A, self.design.B, self.d
        del self._Y[self._first_stale :]
        for tau in range(len(self._Y), t - self.f + 1):
            if tau in self._measured:
                value = self._measured[tau]
            else:
                acc = sum(bj * self._u_at(tau - d - j) for j, bj in enumerate(b))
                acc -= sum(a[j] * self._y_at(tau - j) for j in range(1, a.size))
                value = acc / a[0]
            self._Y.append(value)
        self._first_stale = len(self._Y)

    def _r_hat(self, t: int, tau: int) -> float:
        """r̂_t(τ) = R(min(τ - p, t)): the reference as known at t, held beyond t + p."""
        k = min(tau - self.p, t)
        return self._R[k] if k >= 0 else 0.0

    def step(self, t: int, meas_stamp: int, meas_y: Sequence[float], r: float):
        """Outputs (ctrl.stamp, ctrl.u[0..32]) at sample t, and commit sample t."""
        assert t == len(self._U)
        self._accept(t, meas_stamp, meas_y)
        self._R.append(float(r))
        self._update_outputs(t)
        design, d, N, f = self.design, self.d, self.N, self.f
        r_hist = np.array([self._r_hat(t, t + d + N - k) for k in range(design.DR.shape[1])])
        y_hist = np.array([self._y_at(t - f - k) for k in range(design.DF.shape[1])])
        u_hist = np.array([self._u_at(t - 1 - k) for k in range(design.GammaH.shape[1])])
        U = design.solve(r_hist, y_hist, u_hist)
        self._U.append(float(U[0]))
        packet = np.zeros(self.widths.controls)
        packet[: N + 1] = U
        return t, packet


class Compensator:
    """NpcCompensator: eq. (23), the newest prediction for the current sample;
    control packets of `widths.controls` entries, measurement packets of
    `widths.measurements`."""

    def __init__(self, cfg: CompensatorConfig, widths: PacketWidths):
        if not 0 <= cfg.N < widths.controls or cfg.fallback not in (0, 1, 2):
            raise ValueError(f"need 0 <= N <= {widths.controls - 1} and fallback in 0, 1, 2")
        self.N, self.u_default, self.fallback = cfg.N, cfg.u_default, cfg.fallback
        self.compensate = cfg.compensate
        self.widths = widths
        self._stamp = -1
        self._packet = np.zeros(widths.controls)
        self._u_prev = cfg.u_default
        self._y: list[float] = []

    def measure(self, t: int, y: float) -> tuple[int, np.ndarray]:
        """(meas.stamp, meas.y[0..7]) = (t, y(t-j)), 0 before sample 0."""
        assert t == len(self._y)
        self._y.append(float(y))
        past = [self._y[t - j] if t - j >= 0 else 0.0 for j in range(self.widths.measurements)]
        return t, np.array(past)

    def control(self, t: int, stamp: int, u: Sequence[float]) -> tuple[float, int, bool]:
        """(u, age, starved) at sample t, and commit sample t."""
        u = np.asarray(u, dtype=float)
        if self._stamp < stamp <= t and np.all(np.isfinite(u[: self.N + 1])):
            self._stamp = stamp
            self._packet = u.copy()
        age = t - self._stamp if self._stamp >= 0 else -1
        if not self.compensate:
            # plain networked control: u(s|s) of the newest packet s, however old
            starved = age < 0
            value = self.u_default if starved else float(self._packet[0])
            if starved and self.fallback == 0:
                value = self._u_prev
            self._u_prev = value
            return value, age, starved
        starved = not 0 <= age <= self.N
        if not starved:
            value = float(self._packet[age])
        elif self.fallback == 0:
            value = self._u_prev
        elif self.fallback == 1 and self._stamp >= 0:
            value = float(self._packet[self.N])
        else:
            value = self.u_default
        self._u_prev = value
        return value, age, starved


def read_trace(path: str | Path) -> list[int | None]:
    """Trace entries: a delay in samples (0..10000) or None for `drop`;
    blank lines and text after '#' are ignored."""
    entries: list[int | None] = []
    for number, line in enumerate(Path(path).read_text().splitlines(), 1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        if text == "drop":
            entries.append(None)
        elif text.isdigit() and int(text) <= 10000:
            entries.append(int(text))
        else:
            raise ValueError(f"{path}:{number}: not a delay or 'drop': {text!r}")
    if not entries:
        raise ValueError(f"{path}: no entries")
    return entries


class ChannelOutput(NamedTuple):
    stamp: int
    x: np.ndarray
    arrived: bool
    sent: int
    delivered: int
    dropped: int
    superseded: int


class Channel:
    """NetworkDelay: one channel with per-packet delays and drops drawn from the
    packet's stamp; of the packets arriving together the newest stamp wins.
    Packets are passed on whatever their width; before the first arrives the
    output packet is zeros of the input's width."""

    def __init__(self, cfg: ChannelConfig):
        self.cfg = cfg
        self._trace = read_trace(cfg.trace) if cfg.trace else None
        if self._trace is None and not 0 <= cfg.delay_min <= cfg.delay_max:
            raise ValueError("need 0 <= delayMin <= delayMax")
        self._previous_stamp = -1  # nothing was sent before sample 0
        self._in_flight: list[tuple[int, int, np.ndarray]] = []  # (arrival, stamp, x)
        self._stamp, self._x = -1, None
        self.sent = self.delivered = self.dropped = self.superseded = 0

    def fate(self, stamp: int) -> int | None:
        """The delay of the packet with this stamp, None when it is lost."""
        cfg = self.cfg
        if uniform01(cfg.seed, stamp, STREAM_DROP) < cfg.drop_probability:
            return None
        if self._trace is not None:
            return self._trace[stamp % len(self._trace)]
        return uniform_int(cfg.seed, stamp, STREAM_DELAY, cfg.delay_min, cfg.delay_max)

    def step(self, t: int, stamp: int, x: Sequence[float]) -> ChannelOutput:
        """Outputs at sample t for input packet (stamp, x), and commit sample t."""
        if stamp >= 0 and stamp != self._previous_stamp:
            self.sent += 1
            delay = self.fate(stamp)
            if delay is None:
                self.dropped += 1
            else:
                self._in_flight.append((t + delay, stamp, np.array(x, dtype=float)))
        self._previous_stamp = stamp
        arriving = [p for p in self._in_flight if p[0] == t]
        self._in_flight = [p for p in self._in_flight if p[0] != t]
        if arriving:
            # max() keeps the first of equal keys; reversed: the last sent wins ties.
            _, self._stamp, self._x = max(reversed(arriving), key=lambda p: p[1])
            self.delivered += 1
            self.superseded += len(arriving) - 1
        x_out = np.zeros(len(x)) if self._x is None else self._x.copy()
        return ChannelOutput(
            self._stamp, x_out, bool(arriving),
            self.sent, self.delivered, self.dropped, self.superseded,
        )


# ---------------------------------------------------------------- the closed loop

_CHANNEL_FIELDS = [
    ("stamp", np.int64), ("arrived", np.bool_), ("sent", np.int64),
    ("delivered", np.int64), ("dropped", np.int64), ("superseded", np.int64),
]

# One row per sample t. Each channel's fields, under fwd_ (controls) and bwd_
# (measurements): stamp of the packet delivered last (-1: none yet; a late
# packet can bring an older stamp, which the receiver ignores), arrived (one
# arrived at t), and the counts so far of packets sent, delivered, dropped and
# superseded (arrived at the same sample as a newer one).
RESULT_DTYPE = np.dtype(
    [
        ("time", np.float64),  # t Ts [s]
        ("r", np.float64),  # r(t), the reference at this sample
        ("r_gen", np.float64),  # the generator's input r(t + preview)
        ("y", np.float64),  # the plant's output y(t)
        ("u", np.float64),  # the control applied to the plant
        ("u_gen", np.float64),  # u(t|t), the first control of this sample's packet
        ("age", np.int64),  # t - s of the newest control packet s, -1 before any
        ("starved", np.bool_),  # no prediction for t (age < 0 or > N): the fallback acts
    ]
    + [(f"fwd_{name}", kind) for name, kind in _CHANNEL_FIELDS]
    + [(f"bwd_{name}", kind) for name, kind in _CHANNEL_FIELDS]
)


def record_channel(row: np.void, prefix: str, values: Sequence) -> None:
    """Store (stamp, arrived, sent, delivered, dropped, superseded) under `prefix`."""
    for (name, _), value in zip(_CHANNEL_FIELDS, values, strict=True):
        row[f"{prefix}_{name}"] = value


def simulate_loop(
    config: LoopConfig,
    steps: int,
    reference: Reference = 0.0,
    widths: PacketWidths | None = None,
) -> np.ndarray:
    """The closed loop of eq. (27) in numpy, sample by sample in dependency order:
    plant -> compensator (measurements) -> backward channel -> generator ->
    forward channel -> compensator (control) -> plant. Returns RESULT_DTYPE rows.

    `widths` are the packets' (default: those of the committed model
    descriptions); the measurement packet is padded with zeros to the control
    packet's width, as both channels are the same NetworkDelay."""
    steps = sample_count("simulate_loop", "steps", steps)
    widths = widths or committed_packet_widths()
    r_of = reference_function(reference)
    plant = Plant(config.plant)
    compensator = Compensator(config.compensator, widths)
    backward = Channel(config.backward)
    generator = Generator(config.generator, widths)
    forward = Channel(config.forward)
    result = np.zeros(steps, RESULT_DTYPE)
    for t in range(steps):
        row = result[t]
        y = plant.output(t)
        meas_stamp, meas_y = compensator.measure(t, y)
        meas_x = np.zeros(widths.controls)
        meas_x[: meas_y.size] = meas_y
        bwd = backward.step(t, meas_stamp, meas_x)
        r_gen = r_of(t + generator.p)
        ctrl_stamp, ctrl_u = generator.step(t, bwd.stamp, bwd.x[: meas_y.size], r_gen)
        fwd = forward.step(t, ctrl_stamp, ctrl_u)
        u, age, starved = compensator.control(t, fwd.stamp, fwd.x)
        plant.apply(t, u)
        row["time"], row["r"], row["r_gen"] = t * config.Ts, r_of(t), r_gen
        row["y"], row["u"], row["u_gen"] = y, u, ctrl_u[0]
        row["age"], row["starved"] = age, starved
        record_channel(row, "fwd", [fwd.stamp, fwd.arrived, *fwd[3:]])
        record_channel(row, "bwd", [bwd.stamp, bwd.arrived, *bwd[3:]])
    return result
