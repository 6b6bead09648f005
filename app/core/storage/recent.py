"""The designs this process wrote last, each with the document text it wrote.

A save reads the stored design before it changes it (``update_with``). Parsing and
validating the stored document again was a quarter of a save's time in the writer thread
(90 µs of the 400 µs of CPU a tracked design's save spent there, holding the GIL that the
event loop needs). When the stored text is the text this process wrote, the design it wrote
is that document's design (``load_design(dump_design(d)) == d``, which the storage tests
check): it is taken from here instead. The key is the text itself, read in the save's own
transaction: a save by another process, a write rolled back, a design deleted and brought
back, all leave another text (or the same design) in the database, and are never answered
from here.

A write's answer is that same text (``written_json``): the route sends it instead of encoding
the design a second time on the event loop.

The designs held are copies (``model_copy``): a caller assigning a field of what a save
returned does not change what is held. Their parts are shared: nothing in the studio
changes a design's parts in place (they are values, replaced by validation).
"""

from __future__ import annotations

import threading
from collections import OrderedDict

from app.core.designs import Design

#: Designs held (the most recently written): a few per user, the bench's 128 saved ones.
RECENT_DESIGNS = 256


class RecentDesigns:
    """Thread-safe: PostgreSQL's writes run on several threads."""

    def __init__(self, size: int = RECENT_DESIGNS) -> None:
        self._size = size
        self._items: OrderedDict[str, tuple[str, Design]] = OrderedDict()
        self._lock = threading.Lock()

    def put(self, design: Design, document: str) -> None:
        """``design`` was written as ``document`` (its ``dump_design``)."""
        held = design.model_copy()
        with self._lock:
            self._items[design.id] = (document, held)
            self._items.move_to_end(design.id)
            while len(self._items) > self._size:
                self._items.popitem(last=False)

    def text(self, design: Design) -> str | None:
        """The text written for ``design`` (a design a write returned), if it is still the
        last one written for its id: the same revision written at the same time."""
        with self._lock:
            item = self._items.get(design.id)
        if item is None:
            return None
        document, held = item
        if held.revision != design.revision or held.updated != design.updated:
            return None
        return document

    def get(self, design_id: str, document: str) -> Design | None:
        """The design whose stored text is ``document``, if this process wrote it last."""
        with self._lock:
            item = self._items.get(design_id)
        if item is None or item[0] != document:
            return None
        return item[1].model_copy()
