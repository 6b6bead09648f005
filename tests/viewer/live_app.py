"""The real studio app in a thread, for relay and browser tests: :mod:`app.viewer.live` under
the names the tests import (the benchmarks use it too, so it lives in the product)."""

from __future__ import annotations

from app.viewer.live import LiveApp, free_port, serve_app

__all__ = ["LiveApp", "free_port", "serve_app"]
