"""The HHT-α step's coefficients for a step of any length Δt (numerics §4–5), written once.

``constants.prepare`` builds a run's ``Constants`` with them, and the split step of
``kernels.step.events`` builds those of its two sub-steps, each with the banded matrix of its own
length: S(Δt) = I − (1+α)(βΔt²a² + γΔt d̄)ℍ and the tip's response w = S(Δt)⁻¹e₀.
"""

import math

from kernels.containers import SCHEME_MONOLITHIC, Constants
from kernels.jit import njit


@njit(nogil=True, cache=True)
def hht_parameters(alpha: float) -> tuple:
    """(γ, β) of the second-order HHT family for α ∈ [−⅓, 0] (seed §3.2)."""
    gamma = 0.5 - alpha
    beta = 0.25 * (1.0 - alpha) ** 2
    return gamma, beta


@njit(nogil=True, cache=True)
def matrix_coefficient(alpha, a2, dbar, h, dt):
    """c of S = I − c·(h⁴ℍ) (``banded.fill_hht_band``) for a step dt: (1+α)(βΔt²a² +
    γΔt d̄)/h⁴ (numerics §4)."""
    gamma, beta = hht_parameters(alpha)
    return (1.0 + alpha) * (beta * dt * dt * a2 + gamma * dt * dbar) / h**4


@njit(nogil=True, cache=True)
def with_step(k, dt, w0, alpha):
    """``k`` (a run's ``Constants``) for a step of length ``dt`` of the HHT family member
    ``alpha`` whose factored matrix has the tip response ``w0`` = (S⁻¹e₀)₀: every field that
    depends on Δt or α recomputed (the Newmark predictors' and updates' factors, the bracket
    of r, the α-weights, the contact equation's q of numerics §5, the drive's rotation), the
    others kept."""
    gamma, beta = hht_parameters(alpha)
    opa, a2, dbar = 1.0 + alpha, k.a2, k.dbar
    h4 = k.h**4
    c1 = dt * dt * (0.5 - beta)
    c2 = dt * (1.0 - gamma)
    # the rail's damper and spring are implicit in the slider's own equation: its new
    # acceleration divides by the effective mass m_e (numerics §14; m itself without them)
    inv_m = 1.0 / (k.m + opa * (k.c_r * gamma * dt + k.k_r * beta * dt * dt))
    q_b = beta * dt * dt * k.two_h * w0
    if k.scheme == SCHEME_MONOLITHIC:
        q = beta * dt * dt * opa * (inv_m + k.two_h * w0)
        cf = opa * k.two_h
        q_b = opa * q_b
    else:
        q = q_b  # slider frozen at x_n, contact unweighted (seed)
        cf = k.two_h
    # the stops' damping acts on the gap's rate, which moves with fc by γ/(βΔt) of the gap
    # (numerics §14): the contact equation's compliance grows by that factor
    cs_k = k.c_s / k.kappa
    damped = 1.0 + (cs_k * (gamma / (beta * dt)) if k.c_s > 0.0 else 0.0)
    return Constants(
        dt=dt, c1=c1, c2=c2, bdt2=beta * dt * dt, gdt=gamma * dt,
        zu=k.zu,
        zv=(opa * (a2 * dt + dbar) - alpha * dbar) / h4,
        za=opa * (a2 * c1 + dbar * c2) / h4,
        alpha=alpha, opa=opa, two_h=k.two_h, a2=a2, dbar=dbar, E=k.E, omega=k.omega,
        kappa=k.kappa, g1=k.g1, g2=k.g2, inv_m=inv_m, alpha_m=alpha * inv_m,
        # 1/(q + 1/κ), not 1/(1 + qκ): numerics §5's stable form, exact up to κ = ∞ (contact)
        q=q, inv_q_kappa=1.0 / (q * damped + 1.0 / k.kappa), cf=cf,
        cos_dt=math.cos(k.omega * dt), sin_dt=math.sin(k.omega * dt),
        scheme=k.scheme, forcing=k.forcing, f_lo=k.f_lo, h=k.h, m=k.m, split=k.split,
        F_r=k.F_r, c_r=k.c_r, k_r=k.k_r, c_s=k.c_s, cs_k=cs_k,
        q_b=q_b, inv_qb_kappa=1.0 / (q_b * damped + 1.0 / k.kappa), inv_mass=1.0 / k.m,
    )  # fmt: skip


@njit(nogil=True, cache=True)
def contact_resolution(kappa, m, M, dt):
    """Δt times the contact frequency √(κ(2/h + 1/m)) (numerics §8): ≤ RESOLVED_CONTACT resolves
    impacts."""
    return dt * math.sqrt(kappa * (2.0 * M + 1.0 / m))
