"""compose.yaml (the team set-up; no container engine here to run it) is checked for what can
go wrong silently: every STUDIO_* variable is a setting the studio reads, the studios use the
token, each service has a health check, and its commands are the ones the tests start."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from app.core.config import Settings

ROOT = Path(__file__).resolve().parents[1]
STUDIOS = ("studio-a", "studio-b")


@pytest.fixture(scope="module")
def compose() -> dict:
    return yaml.safe_load((ROOT / "compose.yaml").read_text())


def _setting_names() -> set[str]:
    """The environment variable names Settings reads (``STUDIO_<FIELD>`` and aliases)."""
    names = set()
    prefix = Settings.model_config.get("env_prefix", "")
    for name, field in Settings.model_fields.items():
        names.add(f"{prefix}{name}".upper())
        alias = field.validation_alias
        for choice in getattr(alias, "choices", [alias] if isinstance(alias, str) else []):
            if isinstance(choice, str):
                names.add(choice.upper())
    return names


def test_every_studio_variable_is_a_setting(compose):
    known = _setting_names()
    seen = set()
    for name, service in compose["services"].items():
        for var in service.get("environment") or {}:
            if var.startswith("STUDIO_"):
                seen.add(var)
                assert var in known, f"{name}: {var} is not a setting of app.core.config"
    assert {
        "STUDIO_DATABASE_URL",
        "STUDIO_DASK_SCHEDULER",
        "STUDIO_TOKEN",
        "STUDIO_SWEEPS_DIR",
    } <= seen


def test_the_values_are_valid_settings(compose, monkeypatch):
    env = compose["services"]["studio-a"]["environment"]
    for var, value in env.items():
        value = re.sub(r"\$\{(\w+):\?[^}]*\}", "secret", str(value))  # required from the shell
        monkeypatch.setenv(var, value)
    s = Settings()
    assert s.database_url.startswith("postgresql+psycopg://studio:secret@db:5432/")
    assert s.dask_scheduler == "tcp://scheduler:8786"
    assert s.token is not None and s.token.get_secret_value() == "secret"
    assert s.resolved_sweeps_dir().is_relative_to(s.data_dir)


def test_two_studios_share_the_database_the_sweeps_and_the_token(compose):
    services = compose["services"]
    a, b = (services[n] for n in STUDIOS)
    assert a == b  # one definition (a YAML anchor)
    assert a["environment"]["STUDIO_TOKEN"].startswith("${STUDIO_TOKEN:?")  # required
    assert "studio-data:/home/studio/data" in a["volumes"]  # the sweeps dir is shared
    assert set(compose["volumes"]) >= {"studio-data", "db-data"}
    assert a["command"][-5:] == ["app", "--host", "0.0.0.0", "--port", "8000"]
    assert a["command"][1:3] == ["-m", "app"]
    assert services["worker"]["deploy"]["replicas"] == 2
    assert services["scheduler"]["command"][1:2] == ["scheduler"]
    assert services["worker"]["command"][1:3] == ["worker", "tcp://scheduler:8786"]
    assert a["environment"]["STUDIO_DASK_SCHEDULER"] == "tcp://scheduler:8786"


def test_every_service_has_a_health_check(compose):
    for name, service in compose["services"].items():
        assert service.get("healthcheck", {}).get("test"), name


def test_the_proxy_sends_to_both_studios_and_keeps_viewer_sessions(compose):
    conf = (ROOT / "deploy" / "nginx.conf").read_text()
    mount = compose["services"]["proxy"]["volumes"][0]
    assert mount.startswith("./deploy/nginx.conf:")
    for name in STUDIOS:
        assert conf.count(f"server {name}:8000;") == 2  # API pool and sticky viewer pool
    viewers = conf[conf.index("upstream viewers") :]
    assert "ip_hash;" in viewers.split("}")[0]
    assert "proxy_set_header Upgrade $http_upgrade;" in conf  # the viewer's websocket
