"""An ARX plant written outside the project's FMUs, as a pythonfmu model.

tests/test_foreign_plant.py builds it into an FMU at test time and runs the
paper's loop with it in place of the Rust ArxPlant. Same variables as ArxPlant
and the behaviour of docs/semantics.md, "ArxPlant":

    y(-j) = y0[j] (j = 0..8),  u(τ) = 0 for τ < 0,
    a0 y(t) = Σ_{j=0..8} b_j u(t-d-j) - Σ_{j=1..8} a_j y(t-j) + noiseStd g(seed, t)   (t >= 1)

with g the counter-based standard normal of semantics.md, "Random numbers".
It imports nothing from the project (only pythonfmu and the standard library):
a match with ArxPlant then says the two implementations agree, not that they
share code. The module's name is unique on purpose: pythonfmu imports the
model's module into the host interpreter's sys.modules, where a second FMU
whose module had the same name would silently get this one's class.
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

COEFFICIENTS = 9  # A[0..8], B[0..8], y0[0..8]
_MASK64 = (1 << 64) - 1
_NOISE_RADIUS_STREAM, _NOISE_ANGLE_STREAM = 3, 4


def _finalise(x):
    """SplitMix64's finaliser of x + 0x9E3779B97F4A7C15 (semantics.md `mix`), 64-bit wrapping."""
    x = (x + 0x9E3779B97F4A7C15) & _MASK64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK64
    return x ^ (x >> 31)


def _unit(seed, index, stream):
    """U(seed, index, stream) in [0, 1): the top 53 bits of mix(mix(mix(seed) ^ stream) ^ index)."""
    word = _finalise(_finalise(_finalise(seed & _MASK64) ^ stream) ^ (index & _MASK64))
    return (word >> 11) / float(1 << 53)


def _normal(seed, t):
    """g(seed, t): Box-Muller on streams 3 (radius) and 4 (angle)."""
    radius = math.sqrt(-2.0 * math.log(1.0 - _unit(seed, t, _NOISE_RADIUS_STREAM)))
    return radius * math.cos(2.0 * math.pi * _unit(seed, t, _NOISE_ANGLE_STREAM))


class ForeignArxPlant(Fmi2Slave):
    """A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t); one doStep of Ts is one sample."""

    description = "ARX plant with seeded Gaussian noise, in Python (ArxPlant's interface)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.Ts = 1.0
        self.A = [1.0] + [0.0] * (COEFFICIENTS - 1)
        self.B = [0.0] * COEFFICIENTS
        self.delay = 1
        self.y0 = [0.0] * COEFFICIENTS
        self.noiseStd = 0.0
        self.seed = 0
        self.u = 0.0
        self.y = 0.0
        self.sample = 0
        self.past_y = []  # past_y[j] = y(t-1-j)
        self.past_u = []  # past_u[j] = u(t-1-j)

        parameter = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        self.register_variable(Real("Ts", **parameter))
        for name in ("A", "B"):
            self._register_array(name, parameter)
        self.register_variable(Integer("delay", **parameter))
        self._register_array("y0", parameter)
        self.register_variable(Real("noiseStd", **parameter))
        self.register_variable(Integer("seed", **parameter))
        self.register_variable(Real("u", causality=Fmi2Causality.input,
                                    variability=Fmi2Variability.continuous))
        self.register_variable(Real("y", causality=Fmi2Causality.output,
                                    variability=Fmi2Variability.continuous))

    def _register_array(self, name, parameter):
        values = getattr(self, name)
        for i in range(COEFFICIENTS):
            self.register_variable(Real(
                f"{name}[{i}]", **parameter,
                getter=lambda i=i: values[i],
                setter=lambda value, i=i: values.__setitem__(i, value),
            ))

    def exit_initialization_mode(self):
        # pythonfmu turns an exception into fmi2Fatal and logs its message (when loggingOn).
        name = self.instance_name
        if self.A[0] == 0.0:
            raise ValueError(f"{name}: parameter A[0] must be nonzero (it scales y(t))")
        if self.delay < 1:
            raise ValueError(f"{name}: parameter delay = {self.delay} must be >= 1")
        if not self.noiseStd >= 0.0:
            raise ValueError(f"{name}: parameter noiseStd = {self.noiseStd} must be >= 0")
        self.sample = 0
        self.y = self.y0[0]
        self.past_y = list(self.y0[1:])
        self.past_u = [0.0] * (self.delay + COEFFICIENTS - 1)

    def do_step(self, current_time, step_size):
        """Commit u(t) and compute y(t+1)."""
        where = f"{self.instance_name}: fmi2DoStep"
        if abs(step_size - self.Ts) > 1e-9 * self.Ts:
            raise ValueError(f"{where}: step size {step_size} must be Ts = {self.Ts}")
        if round(current_time / self.Ts) != self.sample:
            raise ValueError(f"{where}: communication point {current_time} is not the "
                             f"current sample {self.sample} times Ts = {self.Ts}")
        self.past_y.insert(0, self.y)
        self.past_y.pop()
        self.past_u.insert(0, self.u)
        self.past_u.pop()
        self.sample += 1
        # Same order of operations as the equation above: the B sum, the A sum, the noise.
        acc = 0.0
        for j, b in enumerate(self.B):
            acc += b * self.past_u[self.delay - 1 + j]
        for j in range(1, COEFFICIENTS):
            acc -= self.A[j] * self.past_y[j - 1]
        if self.noiseStd > 0.0:
            acc += self.noiseStd * _normal(self.seed, self.sample)
        self.y = acc / self.A[0]
        return True
