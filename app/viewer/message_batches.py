"""Keeping a batch of messages apart from the next one on its way to the browser.

viser's client applies a batch of GUI-only messages as soon as it arrives, but holds a batch
that touches the 3D scene until its next frame (and then draws one for it) - without a GPU a
frame costs tens of milliseconds. So a GUI update (a run's plots) should not share a batch with
the scene changes that follow it (the run's path). ``client.atomic()`` groups messages, and
``client.flush()`` asks viser to send them, but the sending happens later on viser's event
loop: messages queued meanwhile join the same window. :func:`send_apart` waits until the
window holding everything queued so far is formed.

This reads two fields of viser 1.1.1's message buffer (``message_counter``, the id of the next
message; ``generator_cursors``, the last id the client's window generator took), as
:mod:`app.viewer.routing` reads the connection's request path: viser is pinned and
``tests/viewer/test_message_order.py`` checks the effect end to end.
"""

from __future__ import annotations

import time
from typing import Any

#: Longest wait for viser's event loop to take the window (it forms one every 1/60 s): past
#: it the next messages may share the window, as they would without the wait.
MAX_WAIT_S = 0.1


def send_apart(client: Any, timeout: float = MAX_WAIT_S) -> bool:
    """Send what is queued for ``client`` and return once it is in a window of its own
    (``False``: the event loop did not take it within ``timeout``)."""
    buffer = client._websock_connection.get_message_buffer()
    last = buffer.message_counter - 1
    client.flush()
    deadline = time.monotonic() + timeout
    while buffer.generator_cursors.get(client.client_id, -1) < last:
        if buffer.done or time.monotonic() > deadline:
            return False
        time.sleep(0.001)
    return True
