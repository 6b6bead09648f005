"""Benchmark of the design store (run: python bench/bench_designs.py).

Prints wall-clock figures only; nothing here asserts on them. On a temporary SQLite database
(WAL, synchronous=FULL: every save is on disk when it returns) and, for comparison, the
in-memory store:

1. save (update, one revision each) and load (get) latency: median and 95th percentile;
2. saves per second from 1 thread and from 4 threads on different designs, and from 4
   threads on the same design (compare-and-set with retries: conflicts counted);
3. list latency (a page of 50 out of 1000 designs, with and without a name search);
4. PUT /api/designs/{id} and GET through ``fastapi.testclient.TestClient``.
"""

from __future__ import annotations

import sys
import tempfile
import threading
import time
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.core.designs import Design, InMemoryDesignRepository, RevisionConflict  # noqa: E402
from app.core.storage import SqlDesignRepository  # noqa: E402
from bench._timing import latencies, spread  # noqa: E402

SAVES = 300
summary = partial(spread, width=34)  # this bench's label column


def save_loop(repo, design_id: str, n: int, conflicts: list[int]) -> None:
    for _ in range(n):
        while True:
            cur = repo.get(design_id)
            try:
                repo.update(
                    cur.model_copy(update={"notes": str(int(cur.notes or 0) + 1)}),
                    base_revision=cur.revision,
                )
                break
            except RevisionConflict:
                conflicts.append(1)


def throughput(repo, label: str, threads: int, same: bool, per_thread: int) -> None:
    shared = repo.create(Design(name="shared", notes="0")).id
    ids = [
        shared if same else repo.create(Design(name=f"t{i}", notes="0")).id for i in range(threads)
    ]
    conflicts: list[int] = []
    workers = [
        threading.Thread(target=save_loop, args=(repo, ids[i], per_thread, conflicts))
        for i in range(threads)
    ]
    t0 = time.perf_counter()
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    elapsed = time.perf_counter() - t0
    saves = threads * per_thread
    extra = f", {len(conflicts)} conflicts retried" if same else ""
    print(f"  {label:<34} {saves / elapsed:8.0f} saves/s ({saves} saves in {elapsed:.2f} s{extra})")


def bench_store(name: str, repo) -> None:
    print(f"== {name}")
    d = repo.create(Design(name="bench", notes="0"))
    state = {"d": d}

    def save(_i: int) -> None:
        cur = state["d"]
        state["d"] = repo.update(
            cur.model_copy(update={"notes": str(_i)}), base_revision=cur.revision
        )

    summary("save (update + revision)", latencies(save, SAVES))
    summary("load (get)", latencies(lambda _i: repo.get(d.id), SAVES))
    summary("create", latencies(lambda i: repo.create(Design(name=f"design {i}")), SAVES))
    throughput(repo, "1 thread", 1, False, SAVES)
    throughput(repo, "4 threads, different designs", 4, False, SAVES // 4)
    throughput(repo, "4 threads, the same design", 4, True, SAVES // 4)
    while repo.list(limit=1)[1] < 1000:
        repo.create(Design(name=f"filler {repo.list(limit=1)[1]}"))
    summary("list 50 of 1000+", latencies(lambda _i: repo.list(limit=50), 50))
    summary("list, name search", latencies(lambda _i: repo.list(query="filler 9", limit=50), 50))


def bench_http(data_dir: Path) -> None:
    from fastapi.testclient import TestClient

    from app.api.main import create_app
    from app.core.config import Settings

    print("== HTTP (TestClient, SQLite)")
    with TestClient(
        create_app(Settings(viewer_enabled=False, data_dir=data_dir)), base_url="http://127.0.0.1"
    ) as client:
        d = client.post("/api/designs", json={"name": "http bench"}).json()
        state = {"rev": d["revision"]}

        def put(i: int) -> None:
            r = client.put(
                f"/api/designs/{d['id']}", json={"revision": state["rev"], "notes": str(i)}
            )
            state["rev"] = r.json()["revision"]

        summary("PUT /api/designs/{id}", latencies(put, 200))
        summary(
            "GET /api/designs/{id}",
            latencies(lambda _i: client.get(f"/api/designs/{d['id']}"), 200),
        )


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="bench-designs-") as tmp:
        sql = SqlDesignRepository.open(f"sqlite:///{Path(tmp) / 'studio.db'}")
        try:
            bench_store("SQLite store", sql)
        finally:
            sql.close()
        bench_store("in-memory store", InMemoryDesignRepository())
        bench_http(Path(tmp) / "http")


if __name__ == "__main__":
    main()
