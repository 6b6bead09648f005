"""Fast numpy dynamics of the tracked in-pipe robot (paper section 4).

Equations of motion in the kinematic parameters ``e = (α1, α2)``::

    M(q) ë + c(q, ė) = θ(q, ė)

derived by Maggi's formalism (eq. 4.16) with the constraint matrix of eq. 4.18 (see
:mod:`.derivation`; the tests check every term against the sympy derivation).  Both
variants have, with equal track masses, a kinetic energy ``E(q, q̇)`` that does not
depend on q (the track-offset cross terms ``∓ m ẋ H β̇ sin β …`` of the two tracks
cancel), so with ``a_i = ½ r (1 − s_i)``, ``b = (−r(1 − s1)/H, r(1 − s2)/H)`` and the
translational direction ``d(β, γ)`` of eq. 4.18 (``v_C = V d``)::

    M_ij = (m_R + 2m) (d·d) a_i a_j + J b_i b_j + I_X δ_ij
    c_i  = (m_R + 2m) a_i (d·∂d/∂β) V β̇
    J    = I_R + 2 I_Z + m H²/2   (consistent, offsets ±H/2, eqs 3.5–3.6)
    J    = I_R + 2 I_Z + 2 m H²   (published, offsets H as printed in 4.14–4.15 / 4.20)

Printed slope form: ``d·d = sin²β + cos²β cos²γ + sin²γ`` and
``c_i = (m_R + 2m) a_i V β̇ sin β cos β sin²γ``; corrected form: ``d·d = 1``, ``c = 0``.

Generalized forces (eq. 4.19, from the virtual power ``θ_i = ∂P/∂ė_i``)::

    consistent: θ_i = M_ni − a_i (P_u + σ_V F_D) − (G − F_w) a_i d_z − σ_i W_ti r (1 − s_i)
                      − σ_β M_p b_i
    published:  θ_i = M_ni − a_i (P_u + F_D) − (G − F_w) a_i d_z − ½ W_ti r (1 − s_i)
                      − M_p b_i                                         (eq. 4.19 as printed)

with ``d_z = sin γ`` (printed) or ``cos β sin γ`` (corrected) and the signs
``σ_V = sgn V``, ``σ_i = sgn α̇_i``, ``σ_β = sgn β̇`` of the dissipative resistances.
In :meth:`TrackedModel.generalized_forces` (and hence the inverse dynamics) the exact
sign is used, so a resistance contributes 0 when its rate is exactly 0; for forward
dynamics (:meth:`TrackedModel.accelerations`) ``sgn u`` is regularised as
``tanh(u / ε)`` with ``ε = TrackedModel.smooth_eps`` (rad/s; the argument is β̇ for
M_p, α̇_i for W_ti and V/r for F_D).  No sympy at runtime.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .kinematics import heading_vectors
from .params import SlopeForm, TrackedParams, Variant

__all__ = ["DEFAULT_SMOOTH_EPS", "InverseDynamics", "TrackedModel"]

#: Default regularisation rate ε [rad/s] of sgn(·) ≈ tanh(·/ε) in forward dynamics.
DEFAULT_SMOOTH_EPS = 1e-2


@dataclass(frozen=True)
class InverseDynamics:
    """Result of :meth:`TrackedModel.inverse_dynamics`.

    ``M_n`` (...,2) drive torques, ``mass_matrix`` (...,2,2), ``velocity_terms`` (...,2),
    ``generalized_forces`` (...,2) evaluated at ``M_n = 0`` (so
    ``M_n = M ë + c − generalized_forces``).
    """

    M_n: np.ndarray
    mass_matrix: np.ndarray
    velocity_terms: np.ndarray
    generalized_forces: np.ndarray


@dataclass(frozen=True)
class TrackedModel:
    """Equations of motion ``M ë + c = θ`` of the two-track robot (eqs 4.16–4.20).

    ``variant`` – ``"consistent"`` (default, derived) or ``"published"`` (derived from
    the printed energies 4.14–4.15 with the printed forces 4.19); ``slope_form`` –
    ``"printed"`` (eq. 3.2 as printed, default) or ``"corrected"``; ``smooth_eps`` –
    regularisation rate ε [rad/s] of the resistance signs in :meth:`accelerations`
    (``0`` → exact sign).  All methods broadcast over leading dimensions; ``gamma=None``
    means ``params.gamma``.
    """

    params: TrackedParams
    variant: Variant = "consistent"
    slope_form: SlopeForm = "printed"
    smooth_eps: float = DEFAULT_SMOOTH_EPS

    def __post_init__(self) -> None:
        if not isinstance(self.params, TrackedParams):
            raise TypeError("params must be a TrackedParams")
        if self.variant not in ("consistent", "published"):
            raise ValueError(f"variant must be 'consistent' or 'published', got {self.variant!r}")
        if self.slope_form not in ("printed", "corrected"):
            raise ValueError(
                f"slope_form must be 'printed' or 'corrected', got {self.slope_form!r}"
            )
        eps = self.smooth_eps
        if not isinstance(eps, (int, float)) or not math.isfinite(eps) or eps < 0:
            raise ValueError(f"smooth_eps must be a finite number >= 0, got {eps!r}")

    # ------------------------------------------------------------------ constants
    @property
    def translational_mass(self) -> float:
        """``m_R + 2 m`` (frame plus both track modules)."""
        return self.params.m_R + 2.0 * self.params.m

    @property
    def turning_inertia(self) -> float:
        """Coefficient J of ``½ J β̇²``: ``I_R + 2 I_Z + m H²/2`` (consistent) or
        ``I_R + 2 I_Z + 2 m H²`` (published, as in eq. 4.20)."""
        p = self.params
        factor = 0.5 if self.variant == "consistent" else 2.0
        return p.I_R + 2.0 * p.I_Z + factor * p.m * p.H**2

    @property
    def _a(self) -> np.ndarray:
        p = self.params
        return 0.5 * p.r * np.array([1.0 - p.s1, 1.0 - p.s2])

    @property
    def _b(self) -> np.ndarray:
        p = self.params
        return np.array([-p.r * (1.0 - p.s1) / p.H, p.r * (1.0 - p.s2) / p.H])

    @property
    def _v(self) -> np.ndarray:
        """``r (1 − s_i)``: track ground speed per sprocket rate."""
        p = self.params
        return p.r * np.array([1.0 - p.s1, 1.0 - p.s2])

    # ------------------------------------------------------------------ helpers
    def _gamma(self, gamma) -> np.ndarray:
        return np.asarray(self.params.gamma if gamma is None else gamma, dtype=float)

    @staticmethod
    def _pair(x, name: str) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.ndim == 0 or x.shape[-1] != 2:
            raise ValueError(f"{name} must have a trailing dimension of size 2, got {x.shape}")
        return x

    def _geometry(self, beta, gamma):
        """``d·d`` and ``d·∂d/∂β`` in closed form (derived in :mod:`.derivation`).

        printed: ``d·d = sin²β + cos²β cos²γ + sin²γ = 1 + sin²β sin²γ``,
        ``d·∂d/∂β = sin β cos β sin²γ``; corrected: ``1`` and ``0``.
        """
        beta = np.asarray(beta, dtype=float)
        gamma = self._gamma(gamma)
        shape = np.broadcast_shapes(beta.shape, gamma.shape)
        if self.slope_form == "corrected":
            return np.ones(shape), np.zeros(shape)
        sb, sg2 = np.sin(beta), np.sin(gamma) ** 2
        return 1.0 + sb**2 * sg2, sb * np.cos(beta) * sg2

    def _rates(self, alpha_dot: np.ndarray):
        """``V`` (speed of C along the track direction) and ``β̇`` (eq. 3.2)."""
        # elementwise (not matmul/FMA) so that symmetric inputs give exactly V = 0 or
        # beta_dot = 0, where the exact resistance signs switch
        a, b = self._a, self._b
        V = a[0] * alpha_dot[..., 0] + a[1] * alpha_dot[..., 1]
        beta_dot = b[0] * alpha_dot[..., 0] + b[1] * alpha_dot[..., 1]
        return V, beta_dot

    def _sign(self, u: np.ndarray, smooth: bool) -> np.ndarray:
        if smooth and self.smooth_eps > 0:
            return np.tanh(u / self.smooth_eps)
        return np.sign(u)

    # ------------------------------------------------------------------ API
    def constraint_matrix(self, beta, gamma=None) -> np.ndarray:
        """The 6×2 matrix C of eq. 4.18, ``q̇ = C ė``; shape (...,6,2)."""
        d, _, _ = heading_vectors(beta, self._gamma(gamma), self.slope_form)
        shape = d[0].shape
        C = np.zeros((*shape, 6, 2))
        a = self._a
        for k in range(3):
            C[..., k, :] = d[k][..., None] * a
        C[..., 3, :] = self._b
        C[..., 4, 0] = 1.0
        C[..., 5, 1] = 1.0
        return C

    def mass_matrix(self, beta, gamma=None) -> np.ndarray:
        """Mass matrix ``M = Cᵀ M_q C`` of the Maggi equations (eqs 4.16, 4.18, 4.20)."""
        dd, _ = self._geometry(beta, gamma)
        a, b = self._a, self._b
        aa = np.outer(a, a)
        const = self.turning_inertia * np.outer(b, b) + self.params.I_X * np.eye(2)
        return self.translational_mass * dd[..., None, None] * aa + const

    def velocity_terms(self, alpha_dot, beta, gamma=None) -> np.ndarray:
        """Velocity terms ``c = Cᵀ M_q Ċ ė`` of the Maggi equations (eqs 4.16, 4.20).

        ``c_i = (m_R + 2m) a_i (d·∂d/∂β) V β̇``; printed slope form
        ``∝ sin β cos β sin² γ``, corrected form ``0``.
        """
        alpha_dot = self._pair(alpha_dot, "alpha_dot")
        _, ddb = self._geometry(beta, gamma)
        V, beta_dot = self._rates(alpha_dot)
        scal = self.translational_mass * ddb * V * beta_dot
        return scal[..., None] * self._a

    def generalized_forces(
        self, alpha_dot, beta, gamma=None, M_n=None, *, smooth: bool = False
    ) -> np.ndarray:
        """Generalized forces θ of eq. 4.19 (virtual power; module docstring).

        ``M_n`` (...,2) drive torques, ``None`` → 0.  ``smooth=True`` regularises the
        resistance signs of the consistent variant with ``tanh(u/ε)``.
        """
        p = self.params
        alpha_dot = self._pair(alpha_dot, "alpha_dot")
        d, _, _ = heading_vectors(beta, self._gamma(gamma), self.slope_form)
        V, beta_dot = self._rates(alpha_dot)
        a, b, v = self._a, self._b, self._v
        W = np.array([p.W_t1, p.W_t2])
        along = (p.G - p.F_w) * d[2]  # gravity and buoyancy through ż
        if self.variant == "published":
            along = along + p.P_u + p.F_D
            theta = -along[..., None] * a - 0.5 * W * v - p.M_p * b
            theta = np.array(
                np.broadcast_to(theta, np.broadcast_shapes(theta.shape, alpha_dot.shape))
            )
        else:
            sig_V = self._sign(V / p.r, smooth)
            sig_i = self._sign(alpha_dot, smooth)
            sig_b = self._sign(beta_dot, smooth)
            along = along + p.P_u + p.F_D * sig_V
            theta = -along[..., None] * a - sig_i * (W * v) - (p.M_p * sig_b)[..., None] * b
        if M_n is not None:
            theta = theta + self._pair(M_n, "M_n")
        return theta

    def inverse_dynamics(self, alpha_dot, alpha_ddot, beta, gamma=None) -> InverseDynamics:
        """Drive torques ``M_n = M ë + c − θ(M_n = 0)`` from eq. 4.20 (vectorized).

        Resistance signs are exact (``sgn 0 = 0``): e.g. M_p does not act at β̇ = 0.
        """
        alpha_dot = self._pair(alpha_dot, "alpha_dot")
        alpha_ddot = self._pair(alpha_ddot, "alpha_ddot")
        M = self.mass_matrix(beta, gamma)
        c = self.velocity_terms(alpha_dot, beta, gamma)
        theta0 = self.generalized_forces(alpha_dot, beta, gamma)
        M_n = np.einsum("...ij,...j->...i", M, alpha_ddot) + c - theta0
        shape = M_n.shape
        return InverseDynamics(
            M_n=M_n,
            mass_matrix=np.broadcast_to(M, (*shape[:-1], 2, 2)),
            velocity_terms=np.broadcast_to(c, shape),
            generalized_forces=np.broadcast_to(theta0, shape),
        )

    def accelerations(self, alpha_dot, beta, M_n, gamma=None) -> np.ndarray:
        """Forward dynamics ``ë = M⁻¹ (θ(M_n) − c)`` of eq. 4.20, shape (...,2).

        Uses the regularised resistance signs (``smooth_eps``).
        """
        M = self.mass_matrix(beta, gamma)
        c = self.velocity_terms(alpha_dot, beta, gamma)
        rhs = self.generalized_forces(alpha_dot, beta, gamma, M_n, smooth=True) - c
        det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
        e1 = (M[..., 1, 1] * rhs[..., 0] - M[..., 0, 1] * rhs[..., 1]) / det
        e2 = (M[..., 0, 0] * rhs[..., 1] - M[..., 1, 0] * rhs[..., 0]) / det
        return np.stack([e1, e2], axis=-1)

    def kinetic_energy(self, alpha_dot, beta, gamma=None) -> np.ndarray:
        """Kinetic energy E of eq. 4.1 (eqs 4.3, 4.13–4.15) from the body velocities.

        Consistent: track centres offset ±H/2 (eqs 3.5–3.6, in-plane offsets for the
        corrected slope form); published: offset H as printed in eq. 4.14.
        """
        p = self.params
        alpha_dot = self._pair(alpha_dot, "alpha_dot")
        beta = np.asarray(beta, dtype=float)
        d, _, o = heading_vectors(beta, self._gamma(gamma), self.slope_form)
        V, beta_dot = self._rates(alpha_dot)
        if self.variant == "published":
            o = (np.sin(beta) + 0 * d[0], np.cos(beta) + 0 * d[0], 0 * d[0])
            offset = p.H * beta_dot
        else:
            offset = 0.5 * p.H * beta_dot
        vc = [V * dk for dk in d]
        vo = [offset * ok for ok in o]
        vc2 = sum(x**2 for x in vc)
        vf2 = sum((x - y) ** 2 for x, y in zip(vc, vo, strict=True))
        vg2 = sum((x + y) ** 2 for x, y in zip(vc, vo, strict=True))
        return (
            0.5 * p.m_R * vc2
            + 0.5 * p.m * (vf2 + vg2)
            + 0.5 * (p.I_R + 2.0 * p.I_Z) * beta_dot**2
            + 0.5 * p.I_X * (alpha_dot[..., 0] ** 2 + alpha_dot[..., 1] ** 2)
        )
