"""Start-up warm-up: after it, the wall check's and the fit check's compiled kernels are
there, so the first run in a pipe compiles nothing."""

from __future__ import annotations

import pytest

from app.core.tracked import fit_compiled, wall_sweep_jit, warmup

pytestmark = pytest.mark.skipif(not wall_sweep_jit.AVAILABLE, reason="needs numba")


def test_warm_kernels_leaves_both_kernels_compiled():
    fit_compiled.select(None)
    warmup.warm_kernels()
    assert wall_sweep_jit._kernel.signatures, "the wall sweep was not compiled"
    assert fit_compiled.kernel_name() == "numba"


def test_warm_in_background_starts_one_thread_per_process():
    first = warmup.warm_in_background()
    assert warmup.warm_in_background() is first
    first.join(120)
    assert not first.is_alive()
