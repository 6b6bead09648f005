import threading

import pytest
from pydantic import TypeAdapter, ValidationError

from app.core.designs import (
    FAMILIES,
    ROLLING_FAMILIES,
    AnyDesign,
    CqrStudioDesign,
    Design,
    DesignNotFound,
    InMemoryDesignRepository,
    RevisionConflict,
    SqrStudioDesign,
    StoreFull,
    TrackedStudioDesign,
    new_design,
    robot_field,
)
from app.core.tracked.design import TrackedDesign


def test_create_get_update_delete():
    repo = InMemoryDesignRepository()
    d = repo.create(Design(name="a"))
    assert repo.get(d.id) == d
    d2 = repo.update(d.model_copy(update={"name": "b"}), base_revision=1)
    assert d2.revision == 2 and d2.created == d.created and d2.updated >= d.updated
    with pytest.raises(RevisionConflict):
        repo.update(d.model_copy(update={"name": "c"}), base_revision=1)
    assert repo.get(d.id).name == "b"
    repo.delete(d.id)
    with pytest.raises(DesignNotFound):
        repo.get(d.id)


def test_copies_are_isolated():
    repo = InMemoryDesignRepository()
    d = repo.create(Design())
    got = repo.get(d.id)
    got.name = "mutated outside"
    assert repo.get(d.id).name == "Untitled design"


def test_ids_are_unguessable_and_unique():
    repo = InMemoryDesignRepository()
    ids = {repo.create(Design()).id for _ in range(200)}
    assert len(ids) == 200 and all(len(i) == 32 for i in ids)


def test_capacity_is_bounded():
    repo = InMemoryDesignRepository(max_designs=2)
    repo.create(Design())
    repo.create(Design())
    with pytest.raises(StoreFull):
        repo.create(Design())


def test_concurrent_updates_lose_nothing():
    # Each thread retries on conflict; every increment must land exactly once.
    repo = InMemoryDesignRepository()
    d = repo.create(Design(notes="0"))

    def bump(n: int) -> None:
        for _ in range(n):
            while True:
                cur = repo.get(d.id)
                try:
                    repo.update(
                        cur.model_copy(update={"notes": str(int(cur.notes) + 1)}),
                        base_revision=cur.revision,
                    )
                    break
                except RevisionConflict:
                    continue

    threads = [threading.Thread(target=bump, args=(50,)) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    final = repo.get(d.id)
    assert final.notes == "200" and final.revision == 201


def test_search_and_paging():
    repo = InMemoryDesignRepository()
    for name in ("Sewer 300", "Duct 230", "sewer 210"):
        repo.create(Design(name=name))
    items, total = repo.list(query="SEWER")
    assert total == 2 and {i.name for i in items} == {"Sewer 300", "sewer 210"}
    items, total = repo.list(offset=1, limit=1)
    assert total == 3 and len(items) == 1


# -- one family per design -----------------------------------------------------------------


def test_design_builds_the_variant_its_family_names():
    assert type(Design()) is TrackedStudioDesign  # no family: a tracked design
    sqr = new_design("sqr")
    assert type(sqr) is SqrStudioDesign and sqr.robot is sqr.rolling
    assert not hasattr(sqr, "tracked") and set(sqr.model_dump()) >= {"rolling", "family"}
    doc = new_design("cqr").model_dump(mode="json")
    again = Design.model_validate(doc)
    assert type(again) is CqrStudioDesign and again.model_dump(mode="json") == doc
    assert type(Design.model_validate_json(sqr.model_dump_json())) is SqrStudioDesign
    assert type(Design(family="cqr", rolling=again.rolling)) is CqrStudioDesign
    assert type(sqr.model_copy(update={"name": "n"})) is SqrStudioDesign
    assert "rolling" not in Design().model_dump()


def test_a_design_refuses_another_familys_model_or_an_unknown_family():
    with pytest.raises(ValidationError) as exc:
        Design.model_validate({"family": "hovercraft"})
    assert exc.value.errors()[0]["loc"] == ("family",)
    with pytest.raises(ValidationError, match="does not match the design's family"):
        Design(family="sqr", rolling=new_design("cqr").rolling)
    with pytest.raises(ValidationError):
        Design(family="sqr")  # its model is required
    with pytest.raises(ValidationError, match="Extra inputs"):
        Design(family="sqr", rolling=new_design("sqr").rolling, tracked=TrackedDesign())


def test_families_and_their_model_fields_come_from_the_variants():
    assert FAMILIES == ("tracked", "sqr", "cqr") and ROLLING_FAMILIES == ("sqr", "cqr")
    assert {f: robot_field(f) for f in FAMILIES} == {
        "tracked": "tracked",
        "sqr": "rolling",
        "cqr": "rolling",
    }
    schema = TypeAdapter(AnyDesign).json_schema()
    assert set(schema["discriminator"]["mapping"]) == set(FAMILIES)
