"""Benchmark of the tracked robot's dynamics, simulation and API (run: python bench/bench_tracked.py).

Prints wall-clock times only; nothing here asserts on them.  Sections:

1. inverse dynamics over 10⁵ states, vectorized (both equation variants);
2. forward dynamics, 10 s at 1 kHz output: constant torques, a motion-function torque, an
   IF step, and a stiff run (torque below the rolling resistance);
3. profile runs (inverse dynamics along a straight run and an arc, 1 kHz output);
4. request latency of POST /api/tracked/kinematics, /torques and /simulate through
   ``fastapi.testclient.TestClient(app.api.main.create_app())``;
5. the run in the pipe: a 10 s run at 1 kHz with the wall check at every output sample
   (``app.core.tracked.wall_contacts``) beside the same run without it, for a straight run
   (all samples the same pose: checked once), a drifting heading and the spiral (10 001
   poses each, every contact reported).

``python bench/bench_tracked.py pipe`` runs section 5 only (names: inverse, forward,
profiles, api, pipe).
"""

from __future__ import annotations

import math
import statistics
import sys
import time
import warnings
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from app.core.tracked.dynamics import TrackedModel  # noqa: E402
from app.core.tracked.params import TrackedParams  # noqa: E402
from app.core.tracked.profiles import ArcProfile, StraightProfile  # noqa: E402
from app.core.tracked.simulate import METHOD, InitialState, simulate  # noqa: E402
from bench import _timing  # noqa: E402
from bench._timing import timed  # noqa: E402

line = partial(_timing.line, width=52, places=2)  # this bench's columns


def bench_inverse_dynamics() -> None:
    print("1. Inverse dynamics, 10^5 states, vectorized")
    rng = np.random.default_rng(0)
    n = 100_000
    alpha_dot = rng.uniform(-10, 10, (n, 2))
    alpha_ddot = rng.uniform(-50, 50, (n, 2))
    beta = rng.uniform(-np.pi, np.pi, n)
    gamma = rng.uniform(-0.5, 0.5, n)
    for variant in ("consistent", "published"):
        model = TrackedModel(TrackedParams(), variant=variant)
        sec, _ = timed(lambda m=model: m.inverse_dynamics(alpha_dot, alpha_ddot, beta, gamma), 5)
        line(f"{variant}", sec, f"{n / sec:,.0f} states/s")


def bench_forward() -> None:
    print(f"2. Forward dynamics, 10 s at 1 kHz output ({METHOD}, rtol 1e-10, atol 1e-12)")
    model = TrackedModel(TrackedParams())
    cases = [
        ("constant torques (0.15, 0.15) N·m", (0.15, 0.15), model),
        (
            "motion function 0.15 + 0.01*sin(2*pi*time), both",
            ("0.15 + 0.01*sin(2*pi*time)",) * 2,
            model,
        ),
        (
            "IF step IF(time-5: 0.14, 0.14, 0.16), both",
            ("IF(time-5: 0.14, 0.14, 0.16)",) * 2,
            model,
        ),
        ("motion function on track 1 only (spiral)", ("0.15 + 0.01*sin(2*pi*time)", 0.15), model),
        (
            "stiff: W_t = 2 N, torque 0.01 N·m (creep)",
            (0.01, 0.01),
            TrackedModel(TrackedParams(P_u=0.0, W_t1=2.0, W_t2=2.0, M_p=0.3)),
        ),
    ]
    for label, torques, m in cases:
        sec, res = timed(lambda tq=torques, mm=m: simulate(mm, torques=tq, t_end=10.0, dt=1e-3), 2)
        line(label, sec, f"{res.t.size} samples, y_C(10 s) = {res.y_C[-1]:.4g} m")
    sec, res = timed(
        lambda: simulate(
            model,
            torques=(0.15, 0.16),
            t_end=10.0,
            dt=1e-3,
            initial=InitialState(alpha_dot1=3.0, alpha_dot2=3.0),
        ),
        2,
    )
    line("turning from a start speed (0.15, 0.16) N·m", sec, f"β(10 s) = {res.beta[-1]:.4g} rad")


def bench_profiles() -> None:
    print("3. Profile runs (kinematics + pose quadrature + vectorized inverse dynamics)")
    model = TrackedModel(TrackedParams())
    for label, prof in (
        ("straight 1 m, 0.1 m/s, 0.2 m/s² (Fig. 11 type), 1 kHz", StraightProfile()),
        ("arc R = 0.5 m, 90°, 1 kHz", ArcProfile()),
    ):
        sec, res = timed(lambda p=prof: simulate(model, profile=p, dt=1e-3), 3)
        line(label, sec, f"{res.t.size} samples, max M_n1 = {res.M_n1.max():.4g} N·m")


def bench_api() -> None:
    print("4. API request latency (TestClient, median of 20)")
    try:
        with warnings.catch_warnings():  # starlette's httpx deprecation notice
            warnings.simplefilter("ignore")
            from fastapi.testclient import TestClient

        from app.api.main import create_app

        client = TestClient(create_app(), base_url="http://127.0.0.1")
    except Exception as exc:  # the API is optional for this benchmark
        print(f"  API not available: {type(exc).__name__}: {exc}")
        return
    requests = [
        ("/api/tracked/kinematics", {"alpha_dot": [3.0, 3.2], "beta": 0.1}),
        ("/api/tracked/torques", {"alpha_dot": [3.0, 3.2], "alpha_ddot": [1.0, 0.5]}),
        ("/api/tracked/simulate", {"torques": [0.15, 0.15], "t_end": 10.0, "dt": 0.001}),
        ("/api/tracked/simulate", {"profile": {"kind": "straight"}, "dt": 0.001}),
    ]
    for path, body in requests:
        times = []
        status = None
        for _ in range(20):
            t0 = time.perf_counter()
            resp = client.post(path, json=body)
            times.append(time.perf_counter() - t0)
            status = resp.status_code
        label = f"POST {path}" + (" (profile)" if "profile" in body else "")
        line(label, statistics.median(times), f"HTTP {status}, {len(resp.content):,} bytes")


def bench_in_pipe() -> None:
    print("5. Run in a Ø250 mm pipe: 10 s at 1 kHz, with and without the per-sample wall check")
    from app.core.tracked.mechanism import Joints, Mechanism
    from app.core.tracked.pipe_run import run_in_pipe
    from app.core.tracked.pipes import Pipe
    from app.core.tracked.wall_contacts import wall_check
    from app.core.tracked.wall_sweep_jit import AVAILABLE

    print("  (wall check: " + ("the compiled loop, numba)" if AVAILABLE else "numpy, no numba)"))
    mech, joints, pipe = Mechanism(), Joints(), Pipe(diameter=0.25)
    model = TrackedModel(TrackedParams())
    for label, torques in (
        ("straight, constant (0.15, 0.15) N·m", (0.15, 0.15)),
        ("heading drifting, 0.15 + 0.002*sin(time) on track 1", ("0.15 + 0.002*sin(time)", 0.15)),
        ("spiral, IF(time-1: 0, 0.3, 0.2) on track 1, 0.2", ("IF(time-1: 0, 0.3, 0.2)", 0.2)),
    ):
        run_s, res = timed(lambda tq=torques: simulate(model, torques=tq, t_end=10.0, dt=1e-3), 3)
        check_s, wall = timed(lambda r=res: wall_check(mech, joints, pipe, r.t, r.x_C, r.beta), 3)

        def in_pipe(tq=torques, policy="continue"):
            return run_in_pipe(
                TrackedParams(),
                pipe,
                mech,
                joints,
                torques=tq,
                t_end=10.0,
                dt=1e-3,
                contact_policy=policy,
            )

        both_s, run = timed(in_pipe, 2)
        stop_s, stopped = timed(lambda: in_pipe(policy="stop"), 2)
        moves = np.r_[True, (np.diff(res.x_C) != 0) | (np.diff(res.beta) != 0)].sum()
        turn = math.degrees(float(np.ptp(res.beta)))
        line(f"{label}: run alone", run_s, f"{res.t.size} samples")
        line(
            "  wall check of its samples",
            check_s,
            f"{check_s / run_s:.2f} × the run; {moves} poses, β over {turn:.4g}°, "
            f"{len(wall.contacts)} contacts",
        )
        line(
            "  run in the pipe, every contact (run + check + traction)",
            both_s,
            f"{run.traction.motion}, first contact "
            + (f"t = {run.contacts[0].time:.3g} s" if run.contacts else "none"),
        )
        line(
            "  run in the pipe, stopped at the first contact (default)",
            stop_s,
            f"{stopped.wall.t.size} samples checked, {stopped.result.t.size} kept",
        )


SECTIONS = {
    "inverse": bench_inverse_dynamics,
    "forward": bench_forward,
    "profiles": bench_profiles,
    "api": bench_api,
    "pipe": bench_in_pipe,
}


def main(names: list[str]) -> None:
    """Every section, or the ones named (e.g. ``python bench/bench_tracked.py pipe``)."""
    print(f"Locomotion Studio tracked-robot benchmark (numpy {np.__version__})")
    for name in names or SECTIONS:
        SECTIONS[name]()


if __name__ == "__main__":
    main(sys.argv[1:])
