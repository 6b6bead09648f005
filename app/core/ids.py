"""Unguessable ids (UUID4, as hex) read from the OS's random source many at a time.

``uuid.uuid4()`` reads 16 bytes from ``os.urandom`` for each id: a system call that lets go of
the GIL, and on a busy server the thread that made it then waits until another thread hands
the GIL back (up to the interpreter's switch interval, 5 ms). On the event loop, for every
design created, that wait held up every other request. Here one call reads the bytes of
:data:`BLOCK` ids; each id is still 16 bytes of the OS's cryptographic source, used once
(a forked child starts with an empty block, so it never repeats its parent's ids).
"""

from __future__ import annotations

import os
import threading
import uuid

BLOCK = 256
_SIZE = 16

_lock = threading.Lock()
_block = b""
_at = 0


def _forget() -> None:
    global _block, _at
    _block, _at = b"", 0


os.register_at_fork(after_in_child=_forget)


def new_id() -> str:
    """A random UUID4 as 32 hex digits (what ``uuid.uuid4().hex`` gives)."""
    global _block, _at
    with _lock:
        if _at >= len(_block):
            _block, _at = os.urandom(_SIZE * BLOCK), 0
        raw = _block[_at : _at + _SIZE]
        _at += _SIZE
    return uuid.UUID(bytes=raw, version=4).hex
