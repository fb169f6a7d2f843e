"""A continuous-time plant written outside the project's FMUs, as a pythonfmu model.

tests/test_continuous.py builds it into an FMU at test time and runs Example 1's
loop with it in place of the Rust ContinuousPlant. Same variables as
ContinuousPlant (num[0..8], den[0..8], input u, output y), but its own method:

    den(s) w = u with w = (w_0, ..., w_{n-1}) the derivatives of w_0,
    w_k' = w_{k+1} (k < n-1),  w_{n-1}' = (u - Σ_k den[k] w_k) / den[n],
    y = Σ_k num[k] w_k   (num of degree below n: strictly proper),

integrated with the classical Runge-Kutta method (RK4), `substeps` steps per
communication step, the input held over it. RK4's global error is O(dt^4) for
dt = h / substeps: the tests check the order, and the agreement with the exact
plant it implies. It imports nothing from the project.
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

COEFFICIENTS = 9  # num[0..8], den[0..8]


class ForeignContinuousPlant(Fmi2Slave):
    """G(s) = num(s) / den(s) from rest, by RK4."""

    description = "Continuous-time transfer function by RK4, in Python (ContinuousPlant's interface)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.num = [1.0] + [0.0] * (COEFFICIENTS - 1)
        self.den = [1.0, 1.0] + [0.0] * (COEFFICIENTS - 2)
        self.substeps = 10
        self.u = 0.0
        self.y = 0.0
        self.w = []

        parameter = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        for name in ("num", "den"):
            values = getattr(self, name)
            for i in range(COEFFICIENTS):
                self.register_variable(Real(
                    f"{name}[{i}]", **parameter,
                    getter=lambda values=values, i=i: values[i],
                    setter=lambda value, values=values, i=i: values.__setitem__(i, value),
                ))
        self.register_variable(Integer("substeps", **parameter))
        self.register_variable(Real("u", causality=Fmi2Causality.input,
                                    variability=Fmi2Variability.continuous))
        self.register_variable(Real("y", causality=Fmi2Causality.output,
                                    variability=Fmi2Variability.continuous))

    def exit_initialization_mode(self):
        # pythonfmu turns an exception into fmi2Fatal and logs its message.
        order = max((i for i, c in enumerate(self.den) if c != 0.0), default=None)
        if order is None:
            raise ValueError(f"{self.instance_name}: den is all zero")
        if any(c != 0.0 for c in self.num[order:]):
            raise ValueError(f"{self.instance_name}: num must have a degree below {order}")
        if self.substeps < 1:
            raise ValueError(f"{self.instance_name}: substeps = {self.substeps} must be >= 1")
        self.order = order
        self.w = [0.0] * order
        self.y = 0.0

    def _derivative(self, w, u):
        n = self.order
        top = (u - sum(self.den[k] * w[k] for k in range(n))) / self.den[n]
        return w[1:] + [top]

    def do_step(self, current_time, step_size):
        dt = step_size / self.substeps
        w, u = self.w, self.u
        for _ in range(self.substeps):
            k1 = self._derivative(w, u)
            k2 = self._derivative([a + dt / 2 * b for a, b in zip(w, k1)], u)
            k3 = self._derivative([a + dt / 2 * b for a, b in zip(w, k2)], u)
            k4 = self._derivative([a + dt * b for a, b in zip(w, k3)], u)
            w = [a + dt / 6 * (p + 2 * q + 2 * r + s) for a, p, q, r, s in zip(w, k1, k2, k3, k4)]
        self.w = w
        self.y = sum(self.num[k] * w[k] for k in range(self.order))
        return True
