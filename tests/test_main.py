"""`python -m app` starts the whole studio (API + viewer) on one port."""

import os
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from app.__main__ import build_parser, main


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_cli_defaults():
    args = build_parser().parse_args([])
    assert args.command is None and args.host is None and args.port is None
    args = build_parser().parse_args(["--host", "0.0.0.0", "--port", "9000"])
    assert (args.host, args.port) == ("0.0.0.0", 9000)


def test_serve_one_port(tmp_path):
    port = _free_port()
    env = {**os.environ, "STUDIO_DATA_DIR": str(tmp_path)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "app", "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )
    try:
        first_line = proc.stdout.readline()
        assert f"http://127.0.0.1:{port}/" in first_line
        base = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 30
        while True:
            try:
                with urllib.request.urlopen(base + "/api/health", timeout=2) as r:
                    assert r.status == 200
                    break
            except OSError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise
                time.sleep(0.2)
        with urllib.request.urlopen(base + "/", timeout=5) as r:
            assert r.status == 200 and b"<html" in r.read().lower()
        with urllib.request.urlopen(base + "/viewer/", timeout=5) as r:  # no design: home
            assert r.status == 200 and r.url == base + "/"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


@pytest.mark.parametrize("blank", ["", "   "])
@pytest.mark.parametrize("host", ["127.0.0.1", "0.0.0.0"])
def test_a_blank_token_is_refused_before_anything_starts(monkeypatch, capsys, blank, host):
    """STUDIO_TOKEN set but empty guards nothing: a clear error, no login link printed (it
    would carry ``?token=``), whether or not the address is a loopback one."""
    from app.core.config import get_settings

    monkeypatch.setenv("STUDIO_TOKEN", blank)
    monkeypatch.setenv("STUDIO_HOST", "127.0.0.1")  # restored afterwards: serve() sets both
    monkeypatch.setenv("STUDIO_PORT", "8000")
    try:
        assert main(["--host", host]) == 2  # returns before any socket is bound
    finally:
        get_settings.cache_clear()
    out = capsys.readouterr()
    assert "STUDIO_TOKEN is set but empty" in out.err
    assert "token=" not in out.out + out.err and "Log a browser in" not in out.out


def test_the_login_link_carries_the_token_and_only_a_real_one():
    from app.api.security import login_url
    from app.core.config import Settings

    base = "http://127.0.0.1:8000/"
    assert login_url(base, Settings(token="s3cret")) == "http://127.0.0.1:8000/login?token=s3cret"
    assert login_url(base, Settings(token="")) is None
    assert login_url(base, Settings()) is None
