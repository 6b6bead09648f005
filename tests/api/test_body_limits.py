"""Bounded bodies: 413 over the limit (declared or streamed), and large bodies one slot each
(the rest wait, then get 503 with Retry-After) so that concurrent uploads cannot pile up."""

from __future__ import annotations

import asyncio
import json

from app.api.limits import BodySizeLimitMiddleware

LIMIT, LARGE = 10_000, 1_000


class Handler:
    """An app that reads its body whole, then waits until released; records what it read."""

    def __init__(self) -> None:
        self.bodies: list[bytes] = []
        self.release = asyncio.Event()
        self.inside = 0

    async def __call__(self, scope, receive, send) -> None:
        body = b""
        while True:
            message = await receive()
            body += message.get("body", b"")
            if not message.get("more_body"):
                break
        self.inside += 1
        self.bodies.append(body)
        await self.release.wait()
        self.inside -= 1
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"ok"})


async def call(app, body: bytes, chunked: bool = False, parts: int = 4) -> tuple[int, dict, bytes]:
    headers = (
        [(b"transfer-encoding", b"chunked")]
        if chunked
        else [(b"content-length", str(len(body)).encode())]
    )
    scope = {"type": "http", "method": "POST", "path": "/", "headers": headers}
    step = max(1, len(body) // parts)
    pieces = [body[i : i + step] for i in range(0, len(body), step)] or [b""]
    queue = [
        {"type": "http.request", "body": p, "more_body": i < len(pieces) - 1}
        for i, p in enumerate(pieces)
    ]
    sent: list[dict] = []

    async def receive():
        return queue.pop(0) if queue else {"type": "http.disconnect"}

    async def send(message):
        sent.append(message)

    await app(scope, receive, send)
    start = sent[0]
    return start["status"], dict(start["headers"]), b"".join(m.get("body", b"") for m in sent[1:])


def test_a_body_over_the_limit_is_413_declared_or_streamed():
    async def run():
        inner = Handler()
        app = BodySizeLimitMiddleware(inner, max_bytes=LIMIT, large_bytes=LARGE)
        for chunked in (False, True):
            status, _, body = await call(app, b"x" * (LIMIT + 1), chunked=chunked)
            assert status == 413, chunked
            assert json.loads(body)["detail"][0]["type"] == "too_large"
        assert inner.bodies == []  # the app never saw them

    asyncio.run(run())


def test_a_streamed_body_reaches_the_app_whole():
    async def run():
        inner = Handler()
        inner.release.set()
        app = BodySizeLimitMiddleware(inner, max_bytes=LIMIT, large_bytes=LARGE)
        payload = bytes(range(256)) * 20  # 5120 bytes in four parts
        assert (await call(app, payload, chunked=True))[0] == 200
        assert inner.bodies == [payload]

    asyncio.run(run())


def test_large_bodies_take_turns_and_the_excess_is_503():
    async def run():
        inner = Handler()
        app = BodySizeLimitMiddleware(
            inner, max_bytes=LIMIT, large_bytes=LARGE, max_large=2, wait_s=0.2
        )
        big = b"y" * (LARGE * 5)
        holders = [asyncio.create_task(call(app, big, chunked=c)) for c in (False, True)]
        for _ in range(100):
            if inner.inside == 2:
                break
            await asyncio.sleep(0.01)
        assert inner.inside == 2  # both slots held
        # A third large body, declared or streamed, waits 0.2 s and is refused.
        for chunked in (False, True):
            status, headers, body = await call(app, big, chunked=chunked)
            assert status == 503 and headers[b"retry-after"] == b"1", chunked
            assert json.loads(body)["detail"][0]["type"] == "busy"
        # A small body does not need a slot.
        small = asyncio.create_task(call(app, b"z" * 100))
        for _ in range(100):
            if inner.inside == 3:
                break
            await asyncio.sleep(0.01)
        assert inner.inside == 3
        inner.release.set()
        results = await asyncio.gather(*holders, small)
        assert [r[0] for r in results] == [200, 200, 200]
        # The slots were given back: a large body goes through again.
        assert (await call(app, big))[0] == 200

    asyncio.run(run())
