"""A save takes the design this process wrote last instead of parsing its stored document
again - only while the stored text is the text written here."""

from __future__ import annotations

import pytest
from pydantic_core import from_json

import app.core.storage.repository as repository_module
from app.core.designs import FAMILIES, Design, new_design, presets_of
from app.core.documents import dump_design, load_design
from app.core.storage import SqlDesignRepository
from app.core.storage.recent import RecentDesigns
from tests.core.storage.conftest import sqlite_url

ALL_PRESETS = [(f, p) for f in FAMILIES for p in presets_of(f)]


@pytest.mark.parametrize(("family", "preset"), ALL_PRESETS)
def test_a_written_document_reads_back_as_the_design_written(family, preset):
    """What the held designs stand for: a design's stored text gives that design again."""
    design = new_design(family, preset, notes="n")
    assert load_design(from_json(dump_design(design))) == design


@pytest.fixture
def loads(monkeypatch):
    """The stored documents a store parses (each one a ``_load``)."""
    parsed: list[str] = []
    real = repository_module._load

    def counting(document: str) -> Design:
        parsed.append(document)
        return real(document)

    monkeypatch.setattr(repository_module, "_load", counting)
    return parsed


def _rename(suffix: str):
    return lambda current: current.model_copy(update={"name": current.name + suffix})


def test_saves_of_designs_written_here_parse_nothing(tmp_path, loads):
    repo = SqlDesignRepository.open(sqlite_url(tmp_path))
    try:
        d = repo.create(new_design("tracked", name="a"))
        d2 = repo.update_with(d.id, _rename("+b"), base_revision=1)
        d3 = repo.submit_update(d.id, _rename("+c"), base_revision=2).result(timeout=30)
        assert loads == []
        assert (d2.name, d2.revision, d3.name, d3.revision) == ("a+b", 2, "a+b+c", 3)
        assert repo.get(d.id) == d3  # what is stored is what the saves made
    finally:
        repo.close()


def test_a_save_by_another_process_is_read_from_the_database(database_url, loads):
    """Two stores on one database (SQLite file, PostgreSQL) as two studio processes."""
    here, there = SqlDesignRepository.open(database_url), SqlDesignRepository.open(database_url)
    try:
        d = here.create(new_design("tracked", name="a"))
        there.update_with(d.id, lambda c: c.model_copy(update={"notes": "there"}), base_revision=1)
        loads.clear()
        d3 = here.update_with(d.id, _rename("+here"), base_revision=2)
        assert len(loads) == 1  # the text is not the one written here: parsed
        assert (d3.notes, d3.name, d3.revision) == ("there", "a+here", 3)
    finally:
        here.close()
        there.close()


def test_changing_what_a_save_returned_does_not_change_the_next_save(tmp_path):
    repo = SqlDesignRepository.open(sqlite_url(tmp_path))
    try:
        d = repo.create(new_design("sqr", name="a"))
        d.name = "changed by the caller"
        d2 = repo.update_with(d.id, _rename("+b"), base_revision=1)
        d2.notes = "changed by the caller"
        d3 = repo.update_with(d.id, _rename("+c"), base_revision=2)
        assert (d3.name, d3.notes) == ("a+b+c", "")
    finally:
        repo.close()


def test_the_designs_held_are_bounded_oldest_written_first_out():
    recent = RecentDesigns(size=2)
    designs = [new_design("tracked", name=str(i)) for i in range(3)]
    for d in designs:
        recent.put(d, dump_design(d))
    assert recent.get(designs[0].id, dump_design(designs[0])) is None
    held = recent.get(designs[2].id, dump_design(designs[2]))
    assert held == designs[2] and held is not designs[2]
    assert recent.get(designs[2].id, dump_design(designs[1])) is None  # another text


def test_a_write_answers_with_the_text_it_wrote_while_it_is_the_last(tmp_path):
    """``written_json`` is the design's JSON as the store wrote it, for the design a create
    or save returned; for an earlier revision, or a design the store did not write, none."""
    repo = SqlDesignRepository.open(sqlite_url(tmp_path))
    try:
        made = repo.create(new_design("sqr", notes="first"))
        assert repo.written_json(made) == made.model_dump_json()
        saved = repo.update_with(
            made.id,
            lambda d: d.model_copy(update={"notes": "second"}),
            base_revision=made.revision,
        )
        assert repo.written_json(saved) == saved.model_dump_json()
        assert '"notes":"second"' in repo.written_json(saved)
        assert repo.written_json(made) is None  # revision 1 is no longer the last written
        assert repo.written_json(new_design("sqr")) is None  # never written here
        read = repo.get(made.id)
        assert repo.written_json(read) == read.model_dump_json()  # the same revision
    finally:
        repo.close()
