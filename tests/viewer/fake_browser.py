"""The viewer tests' stand-in for a browser tab: :mod:`tests.support.headless` under the names the
tests have always imported (``FakeBrowser``, ``PROTOCOL``, ``wait_for``).

The client lives in the product so that the benchmarks can drive a session too without
importing from ``tests/``.
"""

from __future__ import annotations

from tests.support.headless import PROTOCOL, open_session, wait_for
from tests.support.headless import HeadlessClient as FakeBrowser

__all__ = ["PROTOCOL", "FakeBrowser", "open_session", "wait_for"]
