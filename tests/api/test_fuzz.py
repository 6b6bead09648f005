"""Schemathesis over the whole OpenAPI schema: every operation gets generated requests (valid
and invalid), with a fixed seed and a bounded number of examples, and every response must be
no 5xx, conform to the response schema the operation declares, and come back within the
request budget (the heavy-request budget of the app under test plus a margin for this shared
machine). The app runs under uvicorn on 127.0.0.1 (its lifespan once, as in production);
schemathesis reads the schema from the app itself."""

from __future__ import annotations

import shutil
import tempfile
import time

import pytest
import schemathesis
from hypothesis import HealthCheck, seed, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import response_schema_conformance

from app.api.main import create_app
from app.core.config import Settings
from tests.support.live import serve_app

#: Examples per operation: about 45 operations x this, a few minutes on two cores.
EXAMPLES = 4
#: The slowest a response may be (s): the app's budget of a heavy request (a simulation, an
#: auto-fit, ...) and a margin for this shared machine.
HEAVY_BUDGET_S = 5.0
OPTIMIZE_BUDGET_S = 3.0  # no evaluation starts after it; stopped outright HEAVY_BUDGET_S later
REQUEST_BUDGET_S = OPTIMIZE_BUDGET_S + HEAVY_BUDGET_S + 5.0

_DATA = tempfile.mkdtemp(prefix="studio-fuzz-")
SETTINGS = Settings(
    viewer_enabled=False,
    storage="memory",
    data_dir=_DATA,
    simulation_timeout_s=HEAVY_BUDGET_S - 1,  # a simulation's own budget answers first
    heavy_timeout_s=HEAVY_BUDGET_S,
    optimize_budget_s=OPTIMIZE_BUDGET_S,
    max_samples=20_000,
    max_sweep_points=200,
)
# The schema as the app declares it (no lifespan run: the app that serves is the live one).
schema = schemathesis.openapi.from_dict(create_app(SETTINGS).openapi())


@pytest.fixture(scope="module")
def live():
    try:
        with serve_app(SETTINGS) as app:
            yield app
    finally:
        shutil.rmtree(_DATA, ignore_errors=True)


@schema.parametrize()
@seed(20261221)
@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=list(HealthCheck),
)
def test_every_operation(case, live):
    started = time.perf_counter()
    response = case.call(base_url=live.base_url, timeout=2 * REQUEST_BUDGET_S)
    elapsed = time.perf_counter() - started
    if response.status_code == 503 and "retry-after" in response.headers:
        # Back-pressure, not a failure: the heavy executor is full on this shared machine
        # and says when to come back (its own tests check when it must not happen).
        return
    case.validate_response(response, checks=[not_a_server_error, response_schema_conformance])
    assert elapsed < REQUEST_BUDGET_S, f"{case.method} {case.path} took {elapsed:.1f} s"
