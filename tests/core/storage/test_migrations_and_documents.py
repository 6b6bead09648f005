"""Migrations build the tables the code uses (SQLite and PostgreSQL, also from several processes
at once); SQLite is set up safely; old documents load."""

from __future__ import annotations

import copy
import json
import multiprocessing
from datetime import UTC, datetime

import pytest
import sqlalchemy as sa
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from pydantic import ValidationError

from app.core.designs import (
    SCHEMA_VERSION,
    CqrStudioDesign,
    Design,
    SqrStudioDesign,
    new_design,
)
from app.core.documents import (
    FILE_FORMAT,
    UPGRADES,
    DocumentError,
    export_file,
    load_design,
    parse_json,
    read_design_file,
    upgrade,
)
from app.core.storage import SqlDesignRepository, make_engine, migrate
from app.core.storage.migrate import current_revision, downgrade, head_revision
from app.core.storage.tables import designs as t_designs
from app.core.storage.tables import metadata
from app.core.tracked.design import TrackedDesign
from tests.core.storage.conftest import sqlite_url


def test_migrations_build_exactly_the_tables(database_url):
    engine = make_engine(database_url)
    migrate(engine)
    assert current_revision(engine) == head_revision()
    with engine.connect() as conn:
        diff = compare_metadata(MigrationContext.configure(conn), metadata)
    assert diff == []
    migrate(engine)  # idempotent: a restart runs it again
    assert current_revision(engine) == head_revision()
    engine.dispose()


def test_migrate_downgrade_and_up_again(database_url):
    url = database_url
    migrate(url)
    downgrade(url, "base")
    engine = make_engine(url)
    assert "designs" not in sa.inspect(engine).get_table_names()
    migrate(engine)
    assert {"designs", "design_revisions"} <= set(sa.inspect(engine).get_table_names())
    engine.dispose()


def test_sqlite_connections_are_set_up_for_concurrency(tmp_path):
    sql_repo = SqlDesignRepository.open(sqlite_url(tmp_path))
    with sql_repo.engine.connect() as conn:
        pragma = lambda name: conn.exec_driver_sql(f"PRAGMA {name}").scalar_one()  # noqa: E731
        assert pragma("journal_mode") == "wal"
        assert pragma("foreign_keys") == 1
        assert pragma("busy_timeout") >= 5000
        assert pragma("synchronous") == 2  # FULL
    assert sql_repo.integrity_check() == ["ok"]
    sql_repo.close()


def test_migrations_from_several_processes_at_once(database_url):
    """Studio processes starting together all migrate the same empty database: one builds
    the schema, the others wait for it and find it up to date (no error, no duplicate)."""
    ctx = multiprocessing.get_context("spawn")
    with ctx.Manager() as manager, ctx.Pool(2) as pool:
        barrier = manager.Barrier(2)
        results = pool.map(_migrate_in_a_process, [(database_url, barrier)] * 2, chunksize=1)
    assert results == [head_revision()] * 2
    engine = make_engine(database_url)
    with engine.connect() as conn:
        assert compare_metadata(MigrationContext.configure(conn), metadata) == []
        assert conn.execute(sa.text("SELECT count(*) FROM alembic_version")).scalar_one() == 1
    engine.dispose()


def _migrate_in_a_process(args) -> str | None:  # type: ignore[no-untyped-def]
    url, barrier = args
    engine = make_engine(url)
    try:
        barrier.wait(60)  # both start migrating at the same moment
        migrate(engine)
        return current_revision(engine)
    finally:
        engine.dispose()


def test_postgresql_sessions_are_read_committed(postgres_url):
    repo = SqlDesignRepository.open(postgres_url)
    with repo.engine.connect() as conn:
        level = conn.exec_driver_sql("SHOW transaction_isolation").scalar_one()
    assert level == "read committed"
    assert repo.integrity_check() == []  # SQLite's check only
    repo.close()


def test_data_dir_is_created(tmp_path):
    repo = SqlDesignRepository.open(f"sqlite:///{tmp_path / 'new' / 'dir' / 'studio.db'}")
    repo.create(Design())
    assert (tmp_path / "new" / "dir" / "studio.db").is_file()
    repo.close()


# -- documents and their upgrades ---------------------------------------------------------


def _v1_document() -> dict:
    doc = Design(name="old one", notes="from version 1").model_dump(mode="json")
    del doc["forked_from"]
    doc["schema_version"] = 1
    return doc


def test_upgrade_registry_covers_every_version():
    assert sorted(UPGRADES) == list(range(SCHEMA_VERSION))


def test_v0_document_loads():
    # unversioned, the tracked design's fields at the top level (a hand-written file)
    doc = {
        "name": "Hand-written",
        "params": {"H": 0.13, "m": 1.2},
        "variant": "published",
        "simulation": {"mode": "torques", "torques": [0.3, 0.3], "t_end": 1.0, "dt": 0.01},
    }
    original = copy.deepcopy(doc)
    design = load_design(doc)
    assert doc == original  # the input is not changed
    assert design.schema_version == SCHEMA_VERSION and design.name == "Hand-written"
    assert design.tracked.params.H == 0.13 and design.tracked.variant == "published"
    assert design.tracked.simulation.torques == (0.3, 0.3)
    assert design.forked_from is None


def test_v1_document_loads():
    design = load_design(_v1_document())
    assert design.schema_version == SCHEMA_VERSION and design.notes == "from version 1"
    assert design.forked_from is None


def test_newer_or_broken_versions_are_refused():
    with pytest.raises(DocumentError, match="newer"):
        upgrade({"schema_version": SCHEMA_VERSION + 1})
    with pytest.raises(DocumentError, match="whole number"):
        upgrade({"schema_version": "2"})
    with pytest.raises(DocumentError):
        upgrade([])  # type: ignore[arg-type]
    with pytest.raises(ValidationError):
        load_design({"schema_version": 1, "tracked": {"params": {"H": -1}}})


def test_an_older_stored_document_is_upgraded_when_read(sql_repo):
    doc = _v1_document()
    now = datetime.now(UTC)
    with sql_repo.engine.begin() as conn:
        conn.execute(
            sa.insert(t_designs).values(
                id=doc["id"],
                name=doc["name"],
                search_name=doc["name"].casefold(),
                family="tracked",
                revision=1,
                schema_version=1,
                created=now,
                updated=now,
                forked_from=None,
                document=json.dumps(doc),
            )
        )
    got = sql_repo.get(doc["id"])
    assert got.schema_version == SCHEMA_VERSION and got.name == "old one"
    saved = sql_repo.update(got.model_copy(update={"notes": "now v2"}), base_revision=1)
    with sql_repo.engine.connect() as conn:
        stored = conn.execute(sa.select(t_designs.c.schema_version, t_designs.c.document)).one()
    assert stored.schema_version == SCHEMA_VERSION
    assert json.loads(stored.document)["schema_version"] == SCHEMA_VERSION
    assert saved.revision == 2


def test_design_file_round_trip_and_checks():
    design = Design(name="file", notes="n")
    file = export_file(design)
    assert file["format"] == FILE_FORMAT and file["schema_version"] == SCHEMA_VERSION
    assert read_design_file(json.loads(json.dumps(file))) == design
    bare = design.model_dump(mode="json")
    with pytest.raises(DocumentError, match="not a design file"):
        read_design_file(bare)
    assert read_design_file(bare, bare_ok=True) == design
    old = {
        "format": FILE_FORMAT,
        "format_version": 1,
        "schema_version": 1,
        "design": _v1_document(),
    }
    assert read_design_file(old).notes == "from version 1"


def test_a_design_file_with_a_byte_order_mark_loads():
    design = Design(name="saved on Windows")
    text = json.dumps(export_file(design))
    for raw in (b"\xef\xbb\xbf" + text.encode(), "\ufeff" + text):
        assert read_design_file(parse_json(raw, max_bytes=10**6)) == design
    with pytest.raises(DocumentError, match="not UTF-8"):
        parse_json(b"\xff\xfe" + text.encode("utf-16-le"), max_bytes=10**6)


def _v2_rolling_document(family: str) -> dict:
    """A version-2 document of a rolling design as the studio stored it: with the default
    tracked robot every design carried then."""
    doc = new_design(family).model_dump(mode="json")
    doc["schema_version"] = 2
    doc["tracked"] = TrackedDesign().model_dump(mode="json")
    return doc


@pytest.mark.parametrize("family", ["sqr", "cqr"])
def test_v2_rolling_document_loses_its_tracked_section(family):
    doc = _v2_rolling_document(family)
    design = load_design(doc)
    assert design.family == family and design.schema_version == SCHEMA_VERSION
    assert not hasattr(design, "tracked") and "tracked" not in design.model_dump()
    assert design.rolling.model_dump(mode="json") == doc["rolling"]  # the model is kept
    assert doc["tracked"] is not None  # the input is not changed


def test_v2_tracked_document_loses_its_null_rolling_section():
    doc = Design(name="t").model_dump(mode="json")
    doc.update(schema_version=2, rolling=None)
    design = load_design(doc)
    assert design.family == "tracked" and "rolling" not in design.model_dump()
    assert design.tracked.model_dump(mode="json") == doc["tracked"]


def test_v3_documents_hold_one_family_only():
    sqr = new_design("sqr").model_dump(mode="json")
    with pytest.raises(ValidationError) as exc:
        load_design({**sqr, "tracked": TrackedDesign().model_dump(mode="json")})
    assert exc.value.errors()[0]["loc"] == ("tracked",)
    with pytest.raises(ValidationError) as exc:
        load_design({**Design().model_dump(mode="json"), "rolling": sqr["rolling"]})
    assert exc.value.errors()[0]["loc"] == ("rolling",)


def test_old_design_file_of_a_rolling_design_reads_upgraded():
    doc = _v2_rolling_document("cqr")
    file = {"format": FILE_FORMAT, "format_version": 1, "schema_version": 2, "design": doc}
    del doc["schema_version"]  # the file's version applies
    design = read_design_file(file)
    assert isinstance(design, CqrStudioDesign) and design.schema_version == SCHEMA_VERSION
    assert "tracked" not in export_file(design)["design"]


def test_an_older_stored_rolling_design_is_upgraded_when_read(sql_repo):
    doc = _v2_rolling_document("sqr")
    now = datetime.now(UTC)
    with sql_repo.engine.begin() as conn:
        conn.execute(
            sa.insert(t_designs).values(
                id=doc["id"],
                name=doc["name"],
                search_name=doc["name"].casefold(),
                family="sqr",
                revision=1,
                schema_version=2,
                created=now,
                updated=now,
                forked_from=None,
                document=json.dumps(doc),
            )
        )
    got = sql_repo.get(doc["id"])
    assert isinstance(got, SqrStudioDesign) and got.rolling.family == "sqr"
    sql_repo.update(got.model_copy(update={"notes": "now v3"}), base_revision=1)
    with sql_repo.engine.connect() as conn:
        stored = json.loads(conn.execute(sa.select(t_designs.c.document)).scalar_one())
    assert stored["schema_version"] == SCHEMA_VERSION and "tracked" not in stored
