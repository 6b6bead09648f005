"""Design ids: random UUID4s as 32 hex digits, never repeated, a forked child's own."""

from __future__ import annotations

import os
import uuid

from app.core import ids


def test_ids_are_uuid4_hex_and_unique():
    made = [ids.new_id() for _ in range(3 * ids.BLOCK + 5)]  # across several blocks
    assert len(set(made)) == len(made)
    for i in made[:50]:
        assert len(i) == 32 and uuid.UUID(hex=i).version == 4 and uuid.UUID(hex=i).hex == i


def test_a_forked_child_does_not_repeat_its_parents_ids():
    ids.new_id()  # a block is held
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: its next ids, to the parent
        os.close(read)
        os.write(write, "".join(ids.new_id() for _ in range(8)).encode())
        os._exit(0)
    os.close(write)
    child = os.read(read, 4096).decode()
    os.close(read)
    os.waitpid(pid, 0)
    parent = [ids.new_id() for _ in range(8)]
    assert not {child[i : i + 32] for i in range(0, len(child), 32)} & set(parent)
