from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest

from app.core.config import Settings
from app.core.designs import Design, InMemoryDesignRepository
from app.core.tracked.design import TrackedDesign
from app.core.tracked.params import PRESETS
from app.viewer.routing import upstream_path
from app.viewer.server import StudioViewer
from app.viewer.session import StudioSession
from tests.viewer.fake_browser import FakeBrowser, open_session


@pytest.fixture
def repo() -> InMemoryDesignRepository:
    return InMemoryDesignRepository()


@pytest.fixture
def viewer(repo: InMemoryDesignRepository) -> Iterator[StudioViewer]:
    v = StudioViewer(settings=Settings(viser_port=0), designs=repo)
    v.start()
    try:
        yield v
    finally:
        v.stop()


@pytest.fixture
def make_design(repo: InMemoryDesignRepository) -> Callable[..., Design]:
    def make(name: str = "Test design", preset: str = "paper-section-8", **params: float) -> Design:
        base = PRESETS[preset]
        tracked = TrackedDesign(preset=preset, params=base.model_copy(update=params))
        return repo.create(Design(name=name, tracked=tracked))

    return make


@pytest.fixture
def open_browser(
    viewer: StudioViewer,
) -> Iterator[Callable[..., tuple[FakeBrowser, StudioSession]]]:
    browsers: list[FakeBrowser] = []

    def open_(design_id: str | None, path: str | None = None) -> tuple[FakeBrowser, StudioSession]:
        if path is None:
            path = upstream_path(design_id) if design_id is not None else "/"
        browser, session = open_session(viewer, path)
        browsers.append(browser)
        return browser, session

    yield open_
    for b in browsers:
        b.close()
