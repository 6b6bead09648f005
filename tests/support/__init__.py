"""Test harness shared by the tests and the benchmarks: the real app in a thread (``live``), a
headless viser client (``headless``) and Chromium helpers (``browser_support``). Not part of the
product: nothing in ``app/`` imports it."""
