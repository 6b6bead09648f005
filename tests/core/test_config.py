import pytest
from pydantic import ValidationError

from app.core.config import Settings


def test_defaults():
    s = Settings()
    assert (s.host, s.port, s.max_samples) == ("127.0.0.1", 8000, 200_000)


def test_environment_prefix(monkeypatch, tmp_path):
    monkeypatch.setenv("STUDIO_PORT", "8123")
    monkeypatch.setenv("STUDIO_DATA_DIR", str(tmp_path))
    s = Settings()
    assert s.port == 8123 and s.data_dir == tmp_path


def test_bad_port_rejected(monkeypatch):
    monkeypatch.setenv("STUDIO_PORT", "70000")
    with pytest.raises(ValidationError):
        Settings()
