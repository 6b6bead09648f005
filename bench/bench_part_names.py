"""Benchmark of the names in the scene: what a click on a part costs (run: python
bench/bench_part_names.py [--clicks N] [--moves N]).

Prints wall-clock figures and message counts only; nothing here asserts on them.

1. the words of a part (``part_labels.tracked_part_text`` from a fit check), per part;
2. on a real viser server (port 0) with the studio's session, driven by
   ``tests.support.headless``'s client (it decodes and timestamps what the server sends): for
   clicks alternating between two parts (the browser's two messages per click), the time from
   sending the click to receiving the new label, and the messages the server sent per click;
3. the messages a slider move of the Fit tab sends with no part picked and with one picked
   (its label and panel line follow the new check: at most two more), and the time to the
   verdict in both cases.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from viser import _messages  # noqa: E402

from app.core.designs import Design  # noqa: E402
from app.core.tracked.design import TrackedDesign  # noqa: E402
from app.core.tracked.mechanism import Joints, Mechanism, robot_parts  # noqa: E402
from app.core.tracked.pipes import Pipe  # noqa: E402
from app.viewer import part_labels as pl  # noqa: E402
from app.viewer import tracked_run as run  # noqa: E402
from app.viewer.routing import upstream_path  # noqa: E402
from bench._timing import spread  # noqa: E402
from tests.support.headless import open_session  # noqa: E402
from tests.support.live import sqlite_viewer  # noqa: E402

RAY = dict(ray_origin=(0.5, -0.8, 0.5), ray_direction=(0.0, 1.0, 0.0))


def words(n: int = 200) -> None:
    print("1. the words of a part from a fit check")
    mech, pipe, joints = Mechanism(), Pipe(diameter=0.25), Joints()
    view = run.fit_design(mech, joints, pipe)
    links = run.driven_links(mech)
    parts = robot_parts(mech, joints)
    times = []
    for _ in range(n):
        for p in parts:
            t0 = time.perf_counter()
            pl.tracked_part_text(p.name, p.link, view.fit, None, links)
            times.append(time.perf_counter() - t0)
    spread(f"tracked_part_text ({len(parts)} parts × {n})", times)


def _click(client, session, node: str, pos: tuple[float, float]) -> None:
    client.send(
        _messages.SceneNodeClickMessage(
            name=node,
            instance_index=None,
            screen_pos=pos,
            modifier=None,
            owner=str(session.client_id),
            **RAY,
        )
    )
    client.send(
        _messages.ScenePointerMessage(event_type="click", screen_pos=(pos,), modifier=None, **RAY)
    )


def _wait(client, t0: float, pred, limit: float = 5.0) -> float | None:
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        t = client.first_after(t0, pred)
        if t is not None:
            return t
        time.sleep(0.0002)
    return None


def _sent_between(client, t0: float, t1: float) -> int:
    with client._lock:
        return sum(1 for t, _, _ in client.events if t0 <= t <= t1)


def over_the_websocket(clicks: int, moves: int) -> None:
    print(f"2. {clicks} clicks alternating between two parts, on a real viser server")
    client = None
    with sqlite_viewer("bench-part-names-") as (viewer, repo):
        try:
            design = repo.create(Design(name="bench", tracked=TrackedDesign()))
            client, session = open_session(
                viewer, upstream_path(design.id), record=True, timeout=20
            )
            studio = session.view
            deadline = time.monotonic() + 30  # the envelope's figures arrive late: not a click's
            while studio.fitting.envelope is None and time.monotonic() < deadline:
                time.sleep(0.01)
            time.sleep(0.5)
            fit = studio.scene.fit
            line = studio.gui.fit.picked._impl.uuid
            nodes = [fit.node_of("right_track"), fit.node_of("left_front_ring")]
            arrive, counts, missed = [], [], 0
            for k in range(clicks):
                node = nodes[k % 2]
                label = f"{node}/{pl.LABEL_SUFFIX}"
                t0 = time.perf_counter()
                _click(client, session, node, (0.3 + 0.01 * (k % 7), 0.5))
                t = _wait(client, t0, lambda kind, key, label=label: key == label)
                end = _wait(client, t0, lambda kind, key: key == line)
                if t is None or end is None:
                    missed += 1
                    continue
                time.sleep(0.05)  # anything else the click sent has arrived by now
                arrive.append(t - t0)
                counts.append(_sent_between(client, t0, time.perf_counter()))
            spread("click sent → new label received", arrive)
            print(
                f"  messages per click: median {statistics.median(counts):.0f}, max "
                f"{max(counts)} (the label, the previous label removed, the panel line); "
                f"missed {missed}"
            )

            print(f"3. {moves} slider moves of the left arm, without and with a part picked")
            slider = studio.gui.fit.joints["left_arm"]
            verdict = studio.gui.fit.verdict._impl.uuid
            names = studio.fitting.names
            for picked in (False, True):
                if picked:
                    _click(client, session, nodes[0], (0.9, 0.9))
                else:  # a click on the background clears
                    client.send(
                        _messages.ScenePointerMessage(
                            event_type="click", screen_pos=((0.05, 0.05),), modifier=None, **RAY
                        )
                    )
                deadline = time.monotonic() + 5
                while (names.picked is not None) != picked and time.monotonic() < deadline:
                    time.sleep(0.001)
                time.sleep(0.2)
                per_move, times = [], []
                for value in np.linspace(30.0, 60.0, moves):
                    before = studio.fitting.checks
                    t0 = time.perf_counter()
                    client.set_value(slider, float(round(value, 1)))
                    end = _wait(client, t0, lambda kind, key: key == verdict)
                    deadline = time.monotonic() + 5
                    while studio.fitting.checks == before and time.monotonic() < deadline:
                        time.sleep(0.0002)
                    if end is None:
                        continue
                    time.sleep(0.03)
                    times.append(end - t0)
                    per_move.append(_sent_between(client, t0, time.perf_counter()))
                what = "a part picked" if picked else "nothing picked"
                spread(f"move sent → verdict received, {what}", times)
                print(
                    f"  messages per move, {what}: median {statistics.median(per_move):.0f}, "
                    f"max {max(per_move)}"
                )
        finally:
            if client is not None:
                client.close()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--clicks", type=int, default=60)
    ap.add_argument("--moves", type=int, default=60)
    args = ap.parse_args()
    words()
    over_the_websocket(args.clicks, args.moves)


if __name__ == "__main__":
    main()
