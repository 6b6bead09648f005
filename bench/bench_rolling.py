"""Benchmark of the rolling quadrupeds (run: python bench/bench_rolling.py).

Prints wall-clock times only; nothing here asserts on them.  Sections:

1. ``analyze`` latency: the core call (rigorous and paper) and POST /api/rolling/sqr/analyze;
2. the paper's 80 s square run: the studio's 3-D model (numpy/scipy, DOP853) beside MuJoCo
   simulating the same run (the cross rig with point-mass legs held on their motor law by
   internal forces; stiff no-slip contact, 1e-4 s steps), with the agreement of the paths;
3. a 40 s circle (λ = 15.3°): studio beside MuJoCo's own stepping (no Python controller);
4. POST /api/rolling/sqr/simulate latency (square, circle) and /api/rolling/gait.

MuJoCo is a test dependency (``pip install -e '.[test]'``); without it sections 2–3 print
the studio's times only.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
import warnings
from dataclasses import replace
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from app.core.motion import compile_expression  # noqa: E402
from app.core.rolling import analyze  # noqa: E402
from app.core.rolling.design import get_preset  # noqa: E402
from app.core.rolling.spatial import (  # noqa: E402
    circle_fit,
    cross_rig,
    pendulum_rig,
    simulate_cross,
    simulate_pendulum,
    sphere_params,
)
from app.core.rolling.trajectories import (  # noqa: E402
    DEFAULT_GAMMA_V,
    PAPER_SQUARE_MOTORS,
    SQUARE_SWITCH_TIMES,
    square_path,
)
from bench import _timing  # noqa: E402
from bench._timing import timed  # noqa: E402

try:
    import mujoco

    from app.core.validation.mujoco_rolling import cross_xml, run_cross_mujoco, run_pendulum_mujoco
except ImportError:  # mujoco is a test dependency
    mujoco = None

DESIGN = get_preset("sqr-default")
line = partial(_timing.line, width=56, places=2)  # this bench's columns


def _client():
    with warnings.catch_warnings():  # starlette's httpx deprecation notice
        warnings.simplefilter("ignore")
        from fastapi.testclient import TestClient

    from app.api.main import create_app
    from app.core.config import Settings

    return TestClient(create_app(Settings(viewer_enabled=False)), base_url="http://127.0.0.1")


def bench_analyze(client) -> None:
    print("1. analyze latency (sqr-default)")
    for model in ("rigorous", "paper"):
        n = 200
        t0 = time.perf_counter()
        for _ in range(n):
            out = analyze(DESIGN, model=model, gamma=0.05, T_c=0.002, gamma_v=0.01, omega=1.0)
        line(
            f"core analyze(model={model!r}), mean of {n}",
            (time.perf_counter() - t0) / n,
            f"phi_ddot = {out['phi_ddot']:.5g} rad/s²",
        )
    if client is not None:
        times = []
        for _ in range(50):
            t0 = time.perf_counter()
            resp = client.post("/api/rolling/sqr/analyze", json={"model": "rigorous"})
            times.append(time.perf_counter() - t0)
        line(
            "POST /api/rolling/sqr/analyze, median of 50",
            statistics.median(times),
            f"HTTP {resp.status_code}",
        )


def bench_square() -> None:
    print("2. The paper's 80 s square (four motor functions, γ_v = 0.01 N·m·s)")
    sec, tr = timed(lambda: square_path(DESIGN, dt=0.02), 3)
    line(
        "studio square_path (cross rig, legs with inertia)",
        sec,
        f"{tr.t.size} samples, corners {np.round(tr.summary['corners'], 3).tolist()}",
    )
    sp = sphere_params(DESIGN)
    rig = replace(cross_rig(DESIGN), inertia=np.zeros(4))  # point-mass legs, as in MuJoCo
    laws = [compile_expression(m) for m in PAPER_SQUARE_MOTORS]
    sec, run = timed(
        lambda: simulate_cross(
            sp, rig, laws, t_end=80.0, dt=0.02, gamma_v=DEFAULT_GAMMA_V, rtol=1e-8, atol=1e-10
        ),
        3,
    )
    line(
        "studio simulate_cross (point-mass legs, as MuJoCo)",
        sec,
        f"{run.n_rhs} right-hand-side calls",
    )
    if mujoco is None:
        print("  MuJoCo not installed: skipped")
        return
    table = [(1, 1, -1, -1), (-1, 1, 1, -1), (-1, -1, 1, 1), (1, -1, -1, 1), (0, 0, 0, 0)]

    def speeds(t):
        return table[sum(t > s for s in SQUARE_SWITCH_TIMES)]

    t0 = time.perf_counter()
    out = run_cross_mujoco(sp, rig, speeds, 80.0, gamma_v=DEFAULT_GAMMA_V, ts=1e-4, every=200)
    sec = time.perf_counter() - t0
    xi = np.interp(run.t, out[:, 0], out[:, 1])
    yi = np.interp(run.t, out[:, 0], out[:, 2])
    err = np.hypot(xi - run.x, yi - run.y)
    line(
        "MuJoCo, 800 000 steps of 1e-4 s + Python PD controller",
        sec,
        f"max path difference {err.max() * 1e3:.3f} mm over {np.ptp(run.x):.2f} m sides",
    )
    m = mujoco.MjModel.from_xml_string(cross_xml(sp, rig, gamma_v=DEFAULT_GAMMA_V, ts=1e-4))
    d = mujoco.MjData(m)
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, nstep=800_000)
    line("  of which MuJoCo physics alone (mj_step C loop, same model)", time.perf_counter() - t0)


def bench_circle() -> None:
    print("3. A 40 s circle, λ = 15.3°, drive 2 rad/s, γ_v = 0.03 N·m·s")
    lam, gv = math.radians(15.3), 0.03
    sp, rig = sphere_params(DESIGN), pendulum_rig(DESIGN)
    sec, run = timed(
        lambda: simulate_pendulum(
            sp, rig, 2.0, lam, t_end=40.0, dt=0.01, gamma_v=gv, rtol=1e-8, atol=1e-10
        ),
        3,
    )
    R = circle_fit(run.x[run.t > 20], run.y[run.t > 20])[2]
    line("studio simulate_pendulum", sec, f"radius {R:.6f} m")
    if mujoco is None:
        print("  MuJoCo not installed: skipped")
        return
    t0 = time.perf_counter()
    out, _ = run_pendulum_mujoco(DESIGN, lam, 2.0, 40.0, gamma_v=gv)
    sec = time.perf_counter() - t0
    Rm = circle_fit(out[out[:, 0] > 20, 1], out[out[:, 0] > 20, 2])[2]
    line(
        "MuJoCo, 400 000 steps of 1e-4 s (C stepping)",
        sec,
        f"radius {Rm:.6f} m ({(R / Rm - 1) * 100:+.4f} %)",
    )


def bench_api(client) -> None:
    print("4. API request latency (TestClient, median of 5)")
    for path, body in (
        ("/api/rolling/sqr/simulate", {"trajectory": {"kind": "square"}, "dt": 0.02}),
        ("/api/rolling/sqr/simulate", {"trajectory": {"kind": "circle"}, "dt": 0.02}),
        ("/api/rolling/sqr/simulate", {"trajectory": {"kind": "constant"}, "dt": 0.01}),
        ("/api/rolling/gait", {"state": "open", "cycles": 2}),
    ):
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            resp = client.post(path, json=body)
            times.append(time.perf_counter() - t0)
        kind = body.get("trajectory", {}).get("kind", "")
        line(
            f"POST {path} {kind}",
            statistics.median(times),
            f"HTTP {resp.status_code}, {len(resp.content):,} bytes",
        )


def main() -> None:
    print(
        f"Locomotion Studio rolling-robot benchmark (numpy {np.__version__}, "
        f"mujoco {getattr(mujoco, '__version__', 'not installed')})"
    )
    try:
        client = _client()
    except Exception as exc:  # the API is optional for this benchmark
        print(f"  API not available: {type(exc).__name__}: {exc}")
        client = None
    bench_analyze(client)
    bench_square()
    bench_circle()
    if client is not None:
        bench_api(client)


if __name__ == "__main__":
    main()
