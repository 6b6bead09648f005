"""Heavy routes run in their own bounded process pool, so the cheap ones stay fast.

A route marked ``@heavy`` (simulations, auto-fit, envelope, elbow passage, gait, drive
torques and traction, exports,
optimisation: anything that can take more than a few milliseconds) no longer runs in the
server's thread pool, where forty slow simulations held every thread and the GIL while
``/api/health`` waited 34 s.  Instead:

* FastAPI still parses and validates the request in the server process (a bad request is
  the same 422 as before);
* the route's own function, and the JSON encoding of its result by the route's
  ``response_model``, run in a worker of the app's :class:`~app.core.bounded_pool.BoundedPool`
  (``STUDIO_HEAVY_WORKERS`` processes); the server process only awaits the bytes;
* when ``workers + STUDIO_HEAVY_QUEUE`` heavy requests are already waiting or running, a new
  one gets ``503`` with ``Retry-After`` at once (as does one that waited longer than its
  budget for a worker);
* a run past its budget (``STUDIO_HEAVY_TIMEOUT_S``; the optimisation its own) is stopped,
  its worker killed and replaced, and the request answers ``422`` of type ``timeout``;
* a client that closes its connection while its task waits or runs gives the task up: it
  is dropped or its worker killed and replaced, so the next request does not wait for it.

The marked function must be a module-level sync function whose parameters are plain request
data (bodies, queries, settings): they are pickled to the worker.  A design-store parameter
arrives there as a :class:`DesignSnapshot`: the designs the request's body names by
``design_id``, read in the server process (a worker has no connection to the store, and the
in-memory store is not shared between processes).
"""

from __future__ import annotations

import asyncio
import functools
import importlib
import inspect
import typing
import weakref
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any

from fastapi import FastAPI, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel, TypeAdapter

from app.api.errors import error_body
from app.core.bounded_pool import BoundedPool, PoolBusy, PoolClosed, TaskTimeout
from app.core.config import Settings
from app.core.designs import Design, DesignNotFound, DesignRepository

#: Modules a worker imports when it starts (the heavy routes and what they call).
PRELOAD = (
    "app.api.routes.tracked",
    "app.api.routes.tracked_fit",
    "app.api.routes.tracked_drives",
    "app.api.routes.rolling",
    "app.api.routes.sweeps",
    "app.api.routes.optimize",
    "app.api.routes.control",
)

_REQUEST = "heavy_request__"
_POOLS: weakref.WeakSet[BoundedPool] = weakref.WeakSet()  # every app's, for close_pools
_NOT_PICKLABLE = (Request, Response)


class DesignSnapshot:
    """The designs a heavy request names, read before it goes to a worker: ``get`` as the
    store's (``DesignNotFound`` for one that does not exist); the store's other methods are
    not available in a worker."""

    def __init__(self, designs: dict[str, Design | None]) -> None:
        self._designs = designs

    @classmethod
    def of(cls, store: DesignRepository, kwargs: dict[str, Any]) -> DesignSnapshot:
        ids = {
            v.design_id
            for v in kwargs.values()
            if isinstance(v, BaseModel) and isinstance(getattr(v, "design_id", None), str)
        }
        found: dict[str, Design | None] = {}
        for design_id in ids:
            try:
                found[design_id] = store.get(design_id)
            except DesignNotFound:
                found[design_id] = None
        return cls(found)

    def get(self, design_id: str) -> Design:
        design = self._designs.get(design_id)
        if design is None:
            raise DesignNotFound(design_id)
        return design


def default_budget(settings: Settings) -> float:
    return settings.heavy_timeout_s


@dataclass(frozen=True)
class _Shape:
    """How FastAPI would have encoded the route's result (from its ``APIRoute``)."""

    model: Any
    status_code: int
    exclude_none: bool
    exclude_unset: bool
    exclude_defaults: bool
    by_alias: bool

    @classmethod
    def of(cls, route: Any) -> _Shape:
        return cls(
            model=getattr(route, "response_model", None),
            status_code=getattr(route, "status_code", None) or 200,
            exclude_none=getattr(route, "response_model_exclude_none", False),
            exclude_unset=getattr(route, "response_model_exclude_unset", False),
            exclude_defaults=getattr(route, "response_model_exclude_defaults", False),
            by_alias=getattr(route, "response_model_by_alias", True),
        )


@dataclass(frozen=True)
class _Rendered:
    """A finished response as plain data (what travels back from the worker)."""

    status_code: int
    raw_headers: list[tuple[bytes, bytes]]
    body: bytes

    def response(self) -> Response:
        out = Response(content=self.body, status_code=self.status_code)
        out.raw_headers = list(self.raw_headers)
        return out


@functools.lru_cache(maxsize=64)
def _adapter(model: Any) -> TypeAdapter:
    return TypeAdapter(model)


def _encode(result: Any, shape: _Shape) -> _Rendered:
    """``result`` as the route's JSON response (a ``Response`` passes through)."""
    if isinstance(result, Response):
        return _Rendered(result.status_code, list(result.raw_headers), bytes(result.body))
    model = shape.model if shape.model is not None else Any
    adapter = _adapter(model)
    if not (isinstance(model, type) and isinstance(result, model)):
        result = adapter.validate_python(result)
    body = adapter.dump_json(
        result,
        exclude_none=shape.exclude_none,
        exclude_unset=shape.exclude_unset,
        exclude_defaults=shape.exclude_defaults,
        by_alias=shape.by_alias,
    )
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
    return _Rendered(shape.status_code, headers, body)


def run_endpoint(module: str, name: str, kwargs: dict[str, Any], shape: _Shape) -> _Rendered:
    """In the worker: the marked route's own function, its result encoded."""
    endpoint = getattr(importlib.import_module(module), name)
    fn = getattr(endpoint, "__wrapped__", endpoint)
    return _encode(fn(**kwargs), shape)


def heavy(
    endpoint: Callable[..., Any] | None = None,
    *,
    budget: Callable[[Settings], float] = default_budget,
) -> Any:
    """Mark a route (put it under ``@router.post(...)``) to run in the heavy pool with a hard
    time budget of ``budget(settings)`` seconds."""
    if endpoint is None:
        return functools.partial(heavy, budget=budget)
    if inspect.iscoroutinefunction(endpoint) or "." in endpoint.__qualname__:
        raise TypeError("@heavy takes a module-level sync function")
    hints = typing.get_type_hints(endpoint, include_extras=True)
    params = []
    stores = []  # the design-store parameters (a snapshot goes to the worker)
    for p in inspect.signature(endpoint).parameters.values():
        hint = hints.get(p.name, p.annotation)
        base = typing.get_origin(hint) is typing.Annotated and typing.get_args(hint)[0] or hint
        if isinstance(base, type) and issubclass(base, _NOT_PICKLABLE):
            raise TypeError(f"@heavy routes cannot take {base.__name__} ({endpoint.__name__})")
        if base is DesignRepository:
            stores.append(p.name)
        params.append(p.replace(annotation=hint))
    params.append(inspect.Parameter(_REQUEST, inspect.Parameter.KEYWORD_ONLY, annotation=Request))
    module, name = endpoint.__module__, endpoint.__name__

    @functools.wraps(endpoint)
    async def offloaded(**kwargs: Any) -> Response:
        request: Request = kwargs.pop(_REQUEST)
        for store in stores:  # a store read may wait on the database: not on the event loop
            kwargs[store] = await run_in_threadpool(DesignSnapshot.of, kwargs[store], kwargs)
        pool: BoundedPool = request.app.state.heavy
        shape = _Shape.of(request.scope.get("route"))
        timeout_s = budget(request.app.state.settings)
        future = pool.submit(run_endpoint, module, name, kwargs, shape, timeout_s=timeout_s)
        rendered = await _unless_client_leaves(request, pool, future)
        if rendered is None:
            return Response(status_code=CLIENT_GONE)
        return rendered.response()

    offloaded.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
        params, return_annotation=hints.get("return", inspect.Signature.empty)
    )
    offloaded.__annotations__ = {}
    offloaded.studio_heavy = True  # type: ignore[attr-defined]  # OpenAPI documents its 503
    return offloaded


async def offload(
    request: Request, fn: Callable[..., Any], *args: Any, timeout_s: float | None = None
) -> Any:
    """``fn(*args)`` in the app's heavy pool (budget ``timeout_s``, default
    ``heavy_timeout_s``), for a route that does part of its work in the server process."""
    if timeout_s is None:
        timeout_s = request.app.state.settings.heavy_timeout_s
    pool: BoundedPool = request.app.state.heavy
    result = await _unless_client_leaves(request, pool, pool.submit(fn, *args, timeout_s=timeout_s))
    if result is None:
        raise ClientGone
    return result


class ClientGone(Exception):
    """The client closed its connection while its heavy task ran (answered with
    :data:`CLIENT_GONE`, which nobody reads)."""


#: Status of the answer to a client that is gone ("client closed request", as nginx logs it).
CLIENT_GONE = 499


async def _unless_client_leaves(request: Request, pool: BoundedPool, future: Future) -> Any:
    """The task's result, or None once the client has closed its connection: the task is
    then given up (``BoundedPool.abandon``), so that a client gone does not keep a worker
    busy up to the task's budget while the next requests wait."""
    result = asyncio.ensure_future(asyncio.wrap_future(future))
    gone = asyncio.ensure_future(_disconnected(request))
    try:
        await asyncio.wait({result, gone}, return_when=asyncio.FIRST_COMPLETED)
    finally:
        gone.cancel()
    if result.done():
        return result.result()
    pool.abandon(future)
    result.cancel()
    return None


async def _disconnected(request: Request) -> None:
    """Returns when the client has gone (the body was read: what arrives now is the end)."""
    while (await request.receive())["type"] != "http.disconnect":
        pass


def make_pool(settings: Settings) -> BoundedPool:
    """The app's heavy pool (its processes start with the first heavy request)."""
    pool = BoundedPool(
        settings.heavy_workers,
        settings.heavy_queue,
        queue_timeout_s=settings.heavy_timeout_s,
        preload=PRELOAD,
    )
    _POOLS.add(pool)
    return pool


def close_pools(grace_s: float) -> None:
    """When the server is told to stop: heavy requests waiting or new get 503 now, running
    ones are stopped after ``grace_s`` (with a 503, before the server cancels what is left,
    which would answer a bare 500)."""
    for pool in list(_POOLS):
        pool.close(grace_s)


def stop_workers(pool: BoundedPool) -> None:
    """Stop every worker process the app started: the heavy pool's and the sweeps' local
    pool (the forkserver and the resource tracker then end with the server process)."""
    from app.core.sweeps import executor

    pool.shutdown()
    executor.shutdown()


def install_heavy_handlers(app: FastAPI) -> None:
    """``PoolBusy`` → 503 with ``Retry-After``; ``TaskTimeout`` → 422 ``timeout``; a client
    gone → an empty 499 (nobody reads it)."""

    @app.exception_handler(PoolBusy)
    async def _busy(_: Request, exc: PoolBusy) -> JSONResponse:
        return JSONResponse(
            status_code=503,
            content=error_body((), f"the server is busy: {exc}; retry later", "busy"),
            headers={"Retry-After": str(exc.retry_after)},
        )

    @app.exception_handler(PoolClosed)
    async def _closed(_: Request, exc: PoolClosed) -> JSONResponse:
        return JSONResponse(
            status_code=503,
            content=error_body((), str(exc), "busy"),
            headers={"Retry-After": "5"},
        )

    @app.exception_handler(TaskTimeout)
    async def _timeout(_: Request, exc: TaskTimeout) -> JSONResponse:
        return JSONResponse(status_code=422, content=error_body(("body",), str(exc), "timeout"))

    @app.exception_handler(ClientGone)
    async def _gone(_: Request, exc: ClientGone) -> Response:
        return Response(status_code=CLIENT_GONE)
