"""The compiled fit kernel (numba) gives the numpy kernel's arrays, and the numpy kernel still
answers where the compiled one is not there (not chosen, numba missing, not compiled yet).

Comparison: flags, wall codes and shapes exactly; floats to 1e-12 (m, rad).  Both kernels do
the same float operations in the same order with fastmath off - on this machine the arrays
are bit-identical - but sin/cos/atan2 come from the C library in the compiled kernel and from
numpy's own loops in the other, which may round the last bit differently on another CPU.
"""

from __future__ import annotations

import inspect
import math
import os
from pathlib import Path

import numpy as np
import pytest

from app.core.tracked import fit_compiled
from app.core.tracked.autofit import pose_family
from app.core.tracked.fit import ANGLE_TOL, GAP_TOL, check_fit_batch, resolve_mode
from app.core.tracked.fit_batches import PipeRows
from app.core.tracked.fit_kernel import EPS, SELF_PARTS, kernel
from app.core.tracked.mechanism import (
    JOINT_NAMES,
    Mechanism,
    joint_limits,
    joints_within_limits,
)
from app.core.tracked.pipes import Pipe

pytestmark = pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
M = Mechanism()
PIPES = {
    "round, resting": Pipe(diameter=0.25),
    "round, pressing": Pipe(diameter=0.25, orientation="vertical"),
    "duct, resting": Pipe(shape="rectangular", width=0.25, height=0.22),
    "duct, pressing": Pipe(shape="rectangular", width=0.25, height=0.22, orientation="vertical"),
}


def _rows(pipe: Pipe, n: int, seed: int, mode: str | None = None) -> np.ndarray:
    """n joint rows: a quarter on the pipe's own pose family (many fit), the rest uniform in a
    box 5 % wider than the joint limits (some outside them), a few NaN and infinite values."""
    rng = np.random.default_rng(seed)
    mode = resolve_mode(pipe, mode)
    k = n // 4
    if mode == "pressing":
        size = 2 * pipe.half_extents[0]  # the extension between the walls (a chord in a pipe)
        if pipe.shape == "circular":
            size = math.sqrt(size**2 - M.track_width**2)
        fam = pose_family(M, pipe, mode, 0.0, rng.uniform(0.9 * size, 1.05 * size, k))
    else:
        (lo, hi), (f_lo, f_hi) = (
            ((0.05, 1.1), (0.0, 0.04)) if pipe.shape == "circular" else ((0.05, 0.1), (0.02, 0.08))
        )
        fam = pose_family(M, pipe, mode, rng.uniform(lo, hi, k), rng.uniform(f_lo, f_hi, k))
    lim = joint_limits(M)
    box = []
    for name in JOINT_NAMES:
        lo, hi = lim[name]
        pad = 0.05 * (hi - lo)
        box.append(rng.uniform(lo - pad, hi + pad, n - len(fam)))
    q = np.vstack([fam, np.column_stack(box)])
    q[rng.choice(len(q), 6, replace=False), rng.integers(0, 6, 6)] = [np.nan, np.inf, -np.inf] * 2
    return q


@pytest.fixture
def jit():
    """The compiled kernel (compiled or loaded from numba's cache here if need be)."""
    pytest.importorskip("numba")
    from app.core.tracked import fit_kernel_jit

    fit_compiled.select("auto")
    assert fit_compiled.warm(wait=True) is not None
    yield fit_kernel_jit.fit_rows
    fit_compiled.select(None)


def assert_same(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for key in b:
        x, y = np.asarray(a[key]), np.asarray(b[key])
        assert x.shape == y.shape and x.dtype == y.dtype, key
        if x.dtype.kind == "f":
            assert np.array_equal(np.isnan(x), np.isnan(y)), key
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-12, err_msg=key)
        else:
            np.testing.assert_array_equal(x, y, err_msg=key)


@pytest.mark.parametrize("label", list(PIPES))
def test_compiled_kernel_gives_the_numpy_kernels_arrays(jit, label):
    pipe = PIPES[label]
    mode = resolve_mode(pipe, None)
    q = _rows(pipe, 6000, seed=len(label))
    want = kernel(M, q, pipe, mode, GAP_TOL, ANGLE_TOL)
    assert_same(jit(M, q, pipe, mode, GAP_TOL, ANGLE_TOL), want)
    # the comparison covers every verdict: fitting and not, in and outside the limits,
    # interfering, stable, unstable, and (resting in a round pipe) no pose at all
    for flag in ("fits", "valid", "interference", "stable"):
        assert 0 < want[flag].sum() < len(q), flag
    if label == "round, resting":
        assert 0 < want["no_settle"].sum() < len(q)


@pytest.mark.parametrize("shape", ["circular", "rectangular"])
@pytest.mark.parametrize("mode", ["resting", "pressing"])
def test_compiled_kernel_with_a_pipe_size_per_row(jit, shape, mode):
    """The batched searches' and the envelope's pass: several pipe sizes in one pass, other
    tolerances than the defaults."""
    sizes = (0.19, 0.23, 0.3, 0.45) if mode == "resting" else (0.21, 0.23, 0.25, 0.27)
    if shape == "circular":
        pipes = [Pipe(diameter=d) for d in sizes]
    else:
        pipes = [Pipe(shape=shape, width=d, height=0.9 * d) for d in sizes]
    rows = [_rows(p, 1500, seed=k, mode=mode) for k, p in enumerate(pipes)]
    q = np.concatenate(rows)
    sizes = PipeRows.repeat(pipes, [len(r) for r in rows])
    want = kernel(M, q, sizes, mode, 2e-3, math.radians(3.0))
    assert_same(jit(M, q, sizes, mode, 2e-3, math.radians(3.0)), want)
    assert want["fits"].any() and not want["fits"].all()


def test_batch_entry_points_use_the_compiled_kernel_when_ready(jit):
    pipe = PIPES["round, resting"]
    q = _rows(pipe, 5000, seed=3)
    assert fit_compiled.kernel_name() == "numba"
    got = check_fit_batch(M, q, pipe)
    want = kernel(M, q, pipe, "resting", GAP_TOL, ANGLE_TOL)
    assert_same({k: got[k] for k in want}, want)
    assert list(got["part_names"])[0] == "body"


def test_numpy_chosen_answers_with_the_numpy_kernel():
    """STUDIO_FIT_KERNEL=numpy: the fallback, whether or not numba is installed."""
    fit_compiled.select("numpy")
    try:
        assert fit_compiled.kernel_name() == "numpy"
        assert fit_compiled.warm(wait=True) is None
        pipe = PIPES["duct, resting"]
        q = _rows(pipe, 2000, seed=5)
        got = check_fit_batch(M, q, pipe)
        want = kernel(M, q, pipe, "resting", GAP_TOL, ANGLE_TOL)
        for key in want:  # the numpy kernel itself: equal to the last bit
            np.testing.assert_array_equal(got[key], want[key], err_msg=key)
    finally:
        fit_compiled.select(None)


def test_without_numba_the_numpy_kernel_answers(monkeypatch):
    """numba missing (the compiled module cannot be imported): auto falls back to numpy."""
    monkeypatch.setitem(__import__("sys").modules, "app.core.tracked.fit_kernel_jit", None)
    for name in ("_compiled", "_thread", "_seconds", "_failure"):
        monkeypatch.setattr(fit_compiled, name, None)
    monkeypatch.setattr(fit_compiled, "_choice", "auto")
    assert fit_compiled.warm(wait=True) is None
    assert fit_compiled.kernel_name() == "numpy"
    assert "numba is not installed" in fit_compiled._failure
    pipe = PIPES["round, pressing"]
    q = _rows(pipe, 1000, seed=2)
    got = fit_compiled.batch_kernel(M, q, pipe, "pressing", GAP_TOL, ANGLE_TOL)
    want = kernel(M, q, pipe, "pressing", GAP_TOL, ANGLE_TOL)
    for key in want:
        np.testing.assert_array_equal(got[key], want[key], err_msg=key)


def test_compiled_kernel_constants_are_the_numpy_kernels():
    pytest.importorskip("numba")
    from app.core.tracked import fit_kernel_jit as jk

    assert tuple(zip(jk._SELF_A, jk._SELF_B, strict=True)) == SELF_PARTS
    assert jk.EPS == EPS
    assert jk.LIMIT_TOL == inspect.signature(joints_within_limits).parameters["tol"].default


def test_numba_cache_goes_to_the_data_dir_when_the_package_is_read_only(tmp_path, monkeypatch):
    package = tmp_path / "site" / "tracked"
    package.mkdir(parents=True)
    writable = os.access
    monkeypatch.setattr(
        fit_compiled.os,
        "access",
        lambda p, m: writable(p, m) and package not in Path(p).parents and Path(p) != package,
    )
    assert (
        fit_compiled.cache_folder(package, tmp_path / "data")
        == (tmp_path / "data" / "numba-cache").resolve()
    )
    assert (tmp_path / "data" / "numba-cache").is_dir()
    # a writable package: numba's default, beside the source
    monkeypatch.setattr(fit_compiled.os, "access", writable)
    assert fit_compiled.cache_folder(package, tmp_path / "data") is None
