"""The browser's "no GPU" flag on the viewer's connection path (the relay passes it on)."""

from __future__ import annotations

from app.viewer.client_rendering import configure_client_rendering
from app.viewer.routing import design_id_from_path, software_webgl_from_path, upstream_path


def test_the_software_flag_rides_on_the_upstream_path():
    path = upstream_path("abc123", software_webgl=True)
    assert path == "/design/abc123?webgl=software"
    assert design_id_from_path(path) == "abc123"
    assert software_webgl_from_path(path)
    assert not software_webgl_from_path(upstream_path("abc123"))
    assert not software_webgl_from_path("/design/abc123?webgl=hardware")
    assert not software_webgl_from_path("/design/abc123?webgl=software&webgl=x")
    assert not software_webgl_from_path(None)


class _Scene:
    def __init__(self) -> None:
        self.lights: list[tuple[bool, bool]] = []

    def configure_default_lights(self, enabled: bool = True, cast_shadow: bool = True) -> None:
        self.lights.append((enabled, cast_shadow))


class _Client:
    def __init__(self) -> None:
        self.scene = _Scene()


def test_a_software_client_gets_lights_without_shadows_and_a_gpu_client_viser_s_defaults():
    software, gpu = _Client(), _Client()
    configure_client_rendering(software, software_webgl=True)
    configure_client_rendering(gpu, software_webgl=False)
    assert software.scene.lights == [(True, False)]
    assert gpu.scene.lights == []
