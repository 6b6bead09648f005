"""Scalar right-hand side of the tracked robot's forward run (pure-float, :mod:`math`).

The ODE solver calls the right-hand side hundreds of times per second of motion with one
state at a time; numpy's per-call overhead on two-element arrays (broadcasting, small
temporaries) cost ~20x the arithmetic.  This module evaluates the same equations as
:meth:`TrackedModel.accelerations` (Maggi's equations 4.20 with the forces of eq. 4.19) and
:func:`body_velocities` (eq. 3.2) on Python floats, with the model's constants folded once
per run.  The numpy versions stay the reference; the tests compare both over random states
to 1e-12 (relative).

State ``y = (x_C, y_C, z_C, β, α1, α2, α̇1, α̇2, s_C)``; ``torques_at(t, y) -> (M_n1, M_n2)``
gives both drive torques in one call.  The state is passed so a closed-loop controller can
stand in for open-loop torques without another right-hand side.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .dynamics import TrackedModel

__all__ = ["TorquePair", "scalar_accelerations", "state_rates"]

TorquePair = Callable[[float, Sequence[float]], tuple[float, float]]
"""``(t, y) -> (M_n1, M_n2)``: both drive torques at one instant [N·m]."""


def _sgn(u: float) -> float:
    return 1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)


def scalar_accelerations(
    model: TrackedModel,
) -> Callable[[float, float, float, float, float], tuple[float, float]]:
    """``f(α̇1, α̇2, β, M_n1, M_n2) -> (α̈1, α̈2)``: forward dynamics ``ë = M⁻¹ (θ − c)`` of
    eq. 4.20 on floats at the model's γ, with the regularised signs of
    :meth:`TrackedModel.accelerations` (``tanh(u/ε)``; exact sign when ε = 0).

    Same operations in the same order as the numpy method, so the two agree to rounding.
    """
    p = model.params
    v1, v2 = p.r * (1.0 - p.s1), p.r * (1.0 - p.s2)  # r (1 − s_i)
    a1, a2 = 0.5 * p.r * (1.0 - p.s1), 0.5 * p.r * (1.0 - p.s2)
    b1, b2 = -p.r * (1.0 - p.s1) / p.H, p.r * (1.0 - p.s2) / p.H
    mt, J, I_X = model.translational_mass, model.turning_inertia, p.I_X
    k11, k12, k22 = J * (b1 * b1) + I_X, J * (b1 * b2), J * (b2 * b2) + I_X
    aa11, aa12, aa22 = a1 * a1, a1 * a2, a2 * a2
    sg = math.sin(p.gamma)
    sg2 = sg**2
    printed = model.slope_form == "printed"
    published = model.variant == "published"
    weight = p.G - p.F_w
    r, eps = p.r, model.smooth_eps
    Wv1, Wv2 = p.W_t1 * v1, p.W_t2 * v2
    half_Wv1, half_Wv2 = 0.5 * p.W_t1 * v1, 0.5 * p.W_t2 * v2
    Mp_b1, Mp_b2 = p.M_p * b1, p.M_p * b2
    P_u, F_D, M_p = p.P_u, p.F_D, p.M_p
    smooth = eps > 0
    # On level ground (γ = 0) and in the corrected form d·d = 1 and d·∂d/∂β = 0: the mass
    # matrix is constant and the velocity terms vanish.
    flat = sg2 == 0.0 or not printed
    M11, M12, M22 = mt * aa11 + k11, mt * aa12 + k12, mt * aa22 + k22
    det0 = M11 * M22 - M12 * M12
    sin, cos, tanh = math.sin, math.cos, math.tanh

    def accelerations(
        ad1: float, ad2: float, beta: float, M1: float, M2: float
    ) -> tuple[float, float]:
        V = a1 * ad1 + a2 * ad2
        bd = b1 * ad1 + b2 * ad2
        along = weight * (sg if printed else cos(beta) * sg)  # (G − F_w) d_z
        if published:
            along = along + P_u + F_D
            rhs1 = -along * a1 - half_Wv1 - Mp_b1 + M1
            rhs2 = -along * a2 - half_Wv2 - Mp_b2 + M2
        else:
            if smooth:
                sV, s1, s2, sbd = (
                    tanh(V / r / eps),
                    tanh(ad1 / eps),
                    tanh(ad2 / eps),
                    tanh(bd / eps),
                )
            else:
                sV, s1, s2, sbd = _sgn(V / r), _sgn(ad1), _sgn(ad2), _sgn(bd)
            along = along + P_u + F_D * sV
            sbd = M_p * sbd
            rhs1 = -along * a1 - s1 * Wv1 - sbd * b1 + M1
            rhs2 = -along * a2 - s2 * Wv2 - sbd * b2 + M2
        if flat:
            return (M22 * rhs1 - M12 * rhs2) / det0, (M11 * rhs2 - M12 * rhs1) / det0
        sb = sin(beta)
        m_dd = mt * (1.0 + sb**2 * sg2)  # (m_R + 2m) d·d, eq. 4.18
        scal = mt * (sb * cos(beta) * sg2) * V * bd  # velocity terms c_i = scal a_i
        rhs1, rhs2 = rhs1 - scal * a1, rhs2 - scal * a2
        m11, m12, m22 = m_dd * aa11 + k11, m_dd * aa12 + k12, m_dd * aa22 + k22
        det = m11 * m22 - m12 * m12
        return (m22 * rhs1 - m12 * rhs2) / det, (m11 * rhs2 - m12 * rhs1) / det

    return accelerations


def _accelerations_of(model: TrackedModel):
    """:func:`scalar_accelerations`, or the model's own numpy method when a subclass
    redefines its forward dynamics."""
    if type(model).accelerations is TrackedModel.accelerations:
        return scalar_accelerations(model)

    def accelerations(ad1, ad2, beta, M1, M2):
        e1, e2 = np.asarray(model.accelerations(np.array([ad1, ad2]), beta, np.array([M1, M2])))
        return float(e1), float(e2)

    return accelerations


def state_rates(
    model: TrackedModel, torques_at: TorquePair
) -> Callable[[float, Sequence[float]], list[float]]:
    """``f(t, y) -> ẏ``: the forward run's ODE on the 9-element state (module docstring).

    Pose rates from eq. 3.2 as in :func:`body_velocities` (``model.slope_form``), sprocket
    accelerations from :func:`scalar_accelerations`, ``ṡ_C = V cos β`` along the pipe axis.
    """
    p = model.params
    acc = _accelerations_of(model)
    v1, v2 = p.r * (1.0 - p.s1), p.r * (1.0 - p.s2)
    H = p.H
    sg, cg = math.sin(p.gamma), math.cos(p.gamma)
    printed = model.slope_form == "printed"
    sin, cos = math.sin, math.cos

    def rates(t: float, y: Sequence[float]) -> list[float]:
        beta, ad1, ad2 = y[3], y[6], y[7]
        e1, e2 = acc(ad1, ad2, beta, *torques_at(t, y))
        w1, w2 = v1 * ad1, v2 * ad2
        V = 0.5 * (w1 + w2)
        sb, cb = sin(beta), cos(beta)
        return [
            V * sb,
            V * (cb * cg),
            V * sg if printed else V * (cb * sg),
            (w2 - w1) / H,
            ad1,
            ad2,
            e1,
            e2,
            V * cb,
        ]

    return rates
