"""The scalar right-hand side of the forward run against the numpy dynamics and kinematics."""

import math

import numpy as np
import pytest

from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.forward_rhs import scalar_accelerations, state_rates
from app.core.tracked.kinematics import body_velocities
from app.core.tracked.params import TrackedParams

# every term active: unequal slips, drag, track and turning resistances, buoyancy, a slope
PFULL = TrackedParams(s1=0.02, s2=0.07, F_D=2.0, W_t1=1.3, W_t2=0.7, M_p=0.05, F_w=3.0)
CASES = [
    (variant, slope_form, gamma, eps)
    for variant in ("consistent", "published")
    for slope_form in ("printed", "corrected")
    for gamma in (0.0, 0.3, -1.1)
    for eps in (1e-2, 0.0)
]


def _states(n, seed):
    rng = np.random.default_rng(seed)
    ad = rng.normal(size=(n, 2)) * 5
    ad[: n // 10] = 0.0  # at rest: the exact signs are 0 there
    ad[n // 10 : n // 5, 1] = ad[n // 10 : n // 5, 0]  # straight ahead: β̇ = 0
    return ad, rng.uniform(-7.0, 7.0, n), rng.normal(size=(n, 2))


def _close(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * max(np.abs(b).max(), 1e-300))


@pytest.mark.parametrize(("variant", "slope_form", "gamma", "eps"), CASES)
def test_scalar_accelerations_match_numpy(variant, slope_form, gamma, eps):
    model = TrackedModel(PFULL.model_copy(update={"gamma": gamma}), variant, slope_form, eps)
    ad, beta, Mn = _states(400, 11)
    acc = scalar_accelerations(model)
    rows = zip(ad.tolist(), beta.tolist(), Mn.tolist(), strict=True)
    got = np.array([acc(*a, b, *m) for a, b, m in rows])
    _close(got, model.accelerations(ad, beta, Mn))


@pytest.mark.parametrize(("variant", "slope_form", "gamma", "eps"), CASES[::3])
def test_state_rates_match_numpy(variant, slope_form, gamma, eps):
    params = PFULL.model_copy(update={"gamma": gamma})
    model = TrackedModel(params, variant, slope_form, eps)
    ad, beta, Mn = _states(200, 12)
    rng = np.random.default_rng(13)
    seen = []

    def torques_at(t, y):  # closed loop: the torques read the state
        seen.append((t, list(y)))
        k = int(y[4])
        return float(Mn[k, 0]), float(Mn[k, 1])

    rates = state_rates(model, torques_at)
    for k in range(len(beta)):
        y = [*rng.normal(size=3).tolist(), float(beta[k]), float(k), rng.normal(), *ad[k].tolist()]
        y.append(rng.normal())
        got = rates(0.25 * k, y)
        assert seen[-1] == (0.25 * k, y)
        bv = body_velocities(params, ad[k, 0], ad[k, 1], beta[k], slope_form=slope_form)
        e = model.accelerations(ad[k], beta[k], Mn[k])
        rho = params.r * np.array([1 - params.s1, 1 - params.s2])
        s_dot = 0.5 * (rho @ ad[k]) * math.cos(beta[k])  # along the pipe axis: V cos β
        want = [bv.x_dot, bv.y_dot, bv.z_dot, bv.beta_dot, ad[k, 0], ad[k, 1], e[0], e[1], s_dot]
        _close(got, np.array(want, dtype=float))
