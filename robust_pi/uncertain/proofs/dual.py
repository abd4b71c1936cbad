"""First-order forward-mode derivatives in ball arithmetic, for mean-value (centred) enclosures.

A ``Dual`` carries a value f and the gradient (df/dx_1, ..., df/dx_n), each an arb or acb ball.
Evaluated with the variables set to the balls of a whole box X, the gradient components enclose
grad f(X). For f analytic on X, the mean-value theorem applied to the real and imaginary parts
(or, for complex f, f(x) - f(x0) = int_0^1 grad f(x0 + s(x - x0)) . (x - x0) ds, which lies in
the convex ball sum_i grad_i f(X) [-r_i, r_i]) gives the centred form

    f(X) in f(x0) + sum_i grad_i f(X) * [-r_i, r_i],     x0 the box centre, r_i its half-widths

(Moore, Kearfott & Cloud, *Introduction to Interval Analysis*, SIAM 2009, sec. 6.4). Its width
shrinks with the box even where f itself is a small difference of large terms, which is what
defeats the naive enclosure near the Nyquist frequency (sampled_proof.py).
"""

from __future__ import annotations

from dataclasses import dataclass

from flint import acb, arb


@dataclass(frozen=True)
class Dual:
    val: object  # arb or acb
    grad: tuple

    @staticmethod
    def variable(value: arb, index: int, count: int) -> "Dual":
        return Dual(value, tuple(arb(1) if i == index else arb(0) for i in range(count)))

    def _lift(self, other) -> "Dual":
        return other if isinstance(other, Dual) else Dual(other, tuple(arb(0) for _ in self.grad))

    def __add__(self, other):
        if not isinstance(other, Dual):
            return Dual(self.val + other, self.grad)
        return Dual(self.val + other.val, tuple(a + b for a, b in zip(self.grad, other.grad)))

    __radd__ = __add__

    def __neg__(self):
        return Dual(-self.val, tuple(-g for g in self.grad))

    def __sub__(self, other):
        if not isinstance(other, Dual):
            return Dual(self.val - other, self.grad)
        return Dual(self.val - other.val, tuple(a - b for a, b in zip(self.grad, other.grad)))

    def __rsub__(self, other):
        return Dual(other - self.val, tuple(-g for g in self.grad))

    def __mul__(self, other):
        if not isinstance(other, Dual):
            return Dual(self.val * other, tuple(g * other for g in self.grad))
        return Dual(self.val * other.val, tuple(self.val * b + other.val * a for a, b in zip(self.grad, other.grad)))

    __rmul__ = __mul__

    def __truediv__(self, other):
        if not isinstance(other, Dual):
            return Dual(self.val / other, tuple(g / other for g in self.grad))
        q = self.val / other.val
        return Dual(q, tuple((a - q * b) / other.val for a, b in zip(self.grad, other.grad)))

    def __rtruediv__(self, other):
        return self._lift(other) / self

    def exp(self) -> "Dual":
        e = self.val.exp()
        return Dual(e, tuple(e * g for g in self.grad))


def spread(box_value: Dual, radii) -> arb:
    """sum_i |grad_i f(X)| r_i: |f(x) - f(x0)| <= this for every x in the box (module docstring)."""
    return sum((abs(g) * r for g, r in zip(box_value.grad, radii)), arb(0)).upper()


def modulus_bounds(point_value, box_value: Dual, radii) -> tuple[arb, arb, list[float]]:
    """(lower, upper) bounds of |f| on the box, and each variable's |grad_i f(X)| r_i.

    With v = conj(f(x0)) (its float midpoint, an exact complex number) and f(x) = f(x0) + delta,
    delta in sum_i grad_i f(X) [-r_i, r_i]: Re(v delta) is at most R = sum |Re(v g_i)| r_i in
    modulus and Im(v delta) at most I = sum |Im(v g_i)| r_i, so
    Re(v f0) - R <= |v f(x)| <= sqrt((|Re(v f0)| + R)^2 + (|Im(v f0)| + I)^2), divided by |v|.
    A phase change of f (tangential gradient) then costs only I^2, second order in the box size.
    """
    f0 = acb(point_value)
    v = acb(f0.real.mid(), -f0.imag.mid())
    if v == 0:
        bound = sum((abs(g) * r for g, r in zip(box_value.grad, radii)), arb(0)) + abs(f0)
        return arb(0), bound.upper(), [float((abs(g) * r).upper()) for g, r in zip(box_value.grad, radii)]
    size = abs(v)
    radial = [abs((v * g).real) * r for g, r in zip(box_value.grad, radii)]
    tangential = [abs((v * g).imag) * r for g, r in zip(box_value.grad, radii)]
    R, I = sum(radial, arb(0)).upper(), sum(tangential, arb(0)).upper()
    vf0 = v * f0
    upper = (((abs(vf0.real) + R) ** 2 + (abs(vf0.imag) + I) ** 2).sqrt() / size).upper()
    lower = ((vf0.real - R) / size).lower()
    shares = [float((abs(g) * r).upper()) for g, r in zip(box_value.grad, radii)]
    return (lower if lower > 0 else arb(0)), upper, shares
