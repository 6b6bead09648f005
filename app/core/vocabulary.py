"""The studio's word lists, built from the core's declarations (``GET /api/vocabulary``).

The pages offer families, presets, drive names, load cases, surfaces, pipe orientations,
servos, export formats and analyses; each list is read here from the one place the core
declares it (a ``Literal``, a catalogue dict, the design variants, the sweep analyses), so a
word added in the core reaches every page without a second copy in JavaScript.

What a family offers says which panels a page shows for it: positioning ``drives`` and
robot ``export_formats`` are the tracked robot's (empty for the rolling quadrupeds).

Words a user picks from a list also have a label here, once (``CONTACT_POLICIES``,
``RUN_KINDS``, ``PROFILE_KINDS``, ``CONTROL_PATHS``, ``CONTROL_LOOPS``): the studio's
dropdowns and the pages show these.
"""

from __future__ import annotations

from functools import lru_cache
from typing import get_args

from pydantic import BaseModel, Field, TypeAdapter

from app.core.control.sqr_setup import PathKind
from app.core.designs import DESIGN_CLASSES, FAMILIES, Family, default_preset, presets_of
from app.core.rolling.design import RunKind
from app.core.scene import SCENE_CONTENTS
from app.core.sweeps.spec import Sampling, SweepSpec
from app.core.tracked import drives, export, pipes, servos
from app.core.tracked.design import DriveSetup, SimulationSetup
from app.core.tracked.drives import Trajectory
from app.core.tracked.mechanism import JOINT_NAMES
from app.core.tracked.profiles import Profile
from app.core.tracked.traction import FrictionCoefficient


class Term(BaseModel):
    """One word of a list: its value and what it means."""

    name: str
    description: str = ""


class Word(Term):
    """A word a user picks from a list, with the label a control shows for it."""

    label: str = Field(description="How a dropdown names the word.")


class FieldTerm(BaseModel):
    """A number field a page edits, as the core declares it (SI): its bounds, default, unit."""

    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = Field(False, description="The minimum itself is refused.")
    exclusive_maximum: bool = Field(False, description="The maximum itself is refused.")
    default: float | None = None
    unit: str = ""
    description: str = ""


class LoopWord(Word):
    """A loop of a family's controller a step response can be put on."""

    family: Family = Field(description="The family whose controller has the loop.")
    unit: str = Field(description="Unit of the loop's set-point and step (SI).")


class ServoTerm(Term):
    rated_torque: float = Field(description="Rated torque at the default rated fraction (N·m).")
    stall_torque: float = Field(description="Stall torque (N·m).")


class AnalysisTerm(Term):
    families: list[Family] = Field(description="Families the analysis runs for.")


class FamilyTerm(Term):
    """A robot family and what the studio offers for it."""

    title: str = Field(description="What the family's robot is (page taglines).")
    robot_field: str = Field(description="The design field holding the family's model.")
    default_preset: str
    presets: list[Term]
    analyses: list[str] = Field(description="Sweep analyses of the family.")
    drives: list[str] = Field(description="Positioning drives (the drives panel); may be empty.")
    export_formats: list[str] = Field(description="Robot file formats; may be empty.")
    scene: str = Field(description="What the design's scene file (GLB) holds.")


class Vocabulary(BaseModel):
    families: list[FamilyTerm]
    drives: list[str] = Field(description="The tracked robot's six positioning drives.")
    load_cases: list[Term] = Field(description="Load cases of a design's drive set-up.")
    surfaces: list[Term] = Field(description="Pipe wall surfaces (traction).")
    orientations: list[str] = Field(description="Pipe axis orientations.")
    servos: list[ServoTerm] = Field(description="Servo catalogue of the positioning drives.")
    export_formats: list[str] = Field(description="Robot file formats of the tracked robot.")
    analyses: list[AnalysisTerm] = Field(description="Sweep analyses.")
    samplings: list[Term] = Field(description="How a sweep draws its points.")
    contact_policies: list[Word] = Field(description="What a wall contact does to a run.")
    run_kinds: list[Word] = Field(description="Runs of the rolling quadrupeds.")
    profile_kinds: list[Word] = Field(description="Motion profiles of the tracked robot.")
    control_paths: list[Word] = Field(description="Target paths of the SQR's path follower.")
    control_loops: list[LoopWord] = Field(
        description="The controllers' loops a step response is run for, per family."
    )
    papers: list[Word] = Field(
        description="The validation report's papers (label: short; description: the title)."
    )
    verdicts: list[Term] = Field(description="The validation report's verdicts.")
    fields: dict[str, FieldTerm] = Field(
        description="Number fields the pages edit (dotted path → bounds, default, unit)."
    )


SAMPLINGS = {  # what each of the sweep spec's samplings does (the words: ``Sampling``)
    "grid": "Every combination of the parameters' grids or values.",
    "random": "n points drawn uniformly in the parameters' ranges (seed: reproducible).",
    "lhs": "n points of a Latin hypercube over the ranges (seed: reproducible).",
}


#: Label and meaning of each value of ``SimulationSetup.contacts``.
CONTACT_POLICIES = {
    "stop": ("Stop the run", "Stop the run at the first wall contact."),
    "continue": ("Continue and report", "Keep going and report every wall contact."),
}
#: Label and meaning of each rolling run kind (``RunKind``).
RUN_KINDS = {
    "constant": ("Constant motor speed", "The leg motors at one speed (planar, Fig. 13)."),
    "square": ("Square path (paper)", "The paper's four motor functions (3-D model)."),
    "circle": ("Circular path (tilt λ)", "A circle at a lateral tilt λ (Fig. 15a)."),
    "functions": ("Motor functions", "Four motor functions of `time` (3-D model)."),
}
#: Label and meaning of each target path of the SQR's path follower (``PathKind``).
CONTROL_PATHS = {
    "schedule": (
        "Square (the paper's schedule)",
        "Heading and rolling rate as motion functions of `time` (default: the paper's square).",
    ),
    "circle": ("Circle", "A circle of a given radius at a constant rolling rate."),
}
#: Label and meaning of each loop of the controllers (``step_response.LOOPS``), per family.
CONTROL_LOOPS = {
    "tracked": {
        "speed": ("Speed", "Speed control: both sprockets' common torque on the speed V_C."),
        "heading": ("Heading β", "Heading hold: the differential torque on the heading β."),
        "lateral": ("Lateral offset", "Steering C back to the pipe axis (through β)."),
    },
    "sqr": {
        "position_13": ("Position, motors 1/3", "Motor pair 1/3's position loop (along e₁)."),
        "position_24": ("Position, motors 2/4", "Motor pair 2/4's position loop (along e₂)."),
        "speed": ("Rolling speed", "A speed set-point along e₁: feed-forward and position loop."),
    },
}
#: Label and meaning of each motion profile of the tracked robot (``Profile``'s kinds).
PROFILE_KINDS = {
    "straight": ("Straight run", "Run along the heading."),
    "turn": ("Turn in place", "Turn about the body centre."),
    "arc": ("Arc", "Drive along an arc."),
}

#: Short label of each paper of the validation report (its title: ``validation.html``'s).
PAPER_LABELS = {"tracked": "tracked in-pipe robot", "rolling": "rolling quadrupeds"}
#: What each verdict of the validation report means (``validation.rows``).
VERDICT_MEANINGS = {
    "agrees": "Studio, independent check and paper match.",
    "differs": "Studio and check match, the paper does not (for the reason given).",
    "fails": "The studio disagrees with its independent check.",
    "not run": "The check's engine is not installed.",
}


def literal_values(annotation: object) -> tuple[str, ...]:
    """The words of a ``Literal`` (or of a discriminated union's ``kind`` fields)."""
    args = get_args(annotation)
    if args and isinstance(args[0], str):
        return args
    union = get_args(args[0]) if args else ()
    return tuple(v for m in union for v in get_args(m.model_fields["kind"].annotation))


def labelled(values: tuple[str, ...], table: dict[str, tuple[str, str]]) -> list[Word]:
    """``values`` (the core's words, in their order) with their labels from ``table``; a word
    without a label is an error here, not a blank on a page."""
    missing = [v for v in values if v not in table]
    if missing:
        raise KeyError(f"no label for {', '.join(missing)}")
    return [Word(name=v, label=table[v][0], description=table[v][1]) for v in values]


def contact_policies() -> list[Word]:
    return labelled(
        literal_values(SimulationSetup.model_fields["contacts"].annotation), CONTACT_POLICIES
    )


def run_kinds() -> list[Word]:
    return labelled(get_args(RunKind), RUN_KINDS)


def control_paths() -> list[Word]:
    return labelled(get_args(PathKind), CONTROL_PATHS)


def control_loops() -> list[LoopWord]:
    from app.core.control.step_response import LOOP_UNITS, LOOPS

    return [
        LoopWord(family=f, unit=LOOP_UNITS[f][w.name], **w.model_dump())
        for f, loops in LOOPS.items()
        for w in labelled(loops, CONTROL_LOOPS[f])
    ]


def profile_kinds() -> list[Word]:
    return labelled(literal_values(Profile), PROFILE_KINDS)


def papers() -> list[Word]:
    # imported here: the validation package registers its cases (sympy, MuJoCo) on import
    from app.core.validation.html import FAMILY_TITLES
    from app.core.validation.rows import Family

    table = {k: (label, FAMILY_TITLES[k]) for k, label in PAPER_LABELS.items()}
    return labelled(get_args(Family), table)


def verdicts() -> list[Term]:
    from app.core.validation.rows import Verdict

    table = {v: (v, VERDICT_MEANINGS[v]) for v in VERDICT_MEANINGS}
    return [
        Term(name=w.name, description=w.description) for w in labelled(get_args(Verdict), table)
    ]


def _term(schema: dict) -> FieldTerm:
    """A number's JSON schema (an optional number: its number arm) as a :class:`FieldTerm`."""
    arm = next((o for o in schema.get("anyOf", []) if o.get("type") in ("number", "integer")), {})
    both = {**arm, **schema}
    lo, hi = both.get("minimum"), both.get("maximum")
    return FieldTerm(
        minimum=lo if lo is not None else both.get("exclusiveMinimum"),
        maximum=hi if hi is not None else both.get("exclusiveMaximum"),
        exclusive_minimum=lo is None and "exclusiveMinimum" in both,
        exclusive_maximum=hi is None and "exclusiveMaximum" in both,
        default=both.get("default"),
        unit=str(both.get("unit", "")),
        description=both.get("description", ""),
    )


def field_term(model: type[BaseModel], name: str) -> FieldTerm:
    """``model.name`` as the model's JSON schema declares it."""
    return _term(model.model_json_schema()["properties"][name])


def page_fields() -> dict[str, FieldTerm]:
    """The number fields of the drives panel (drive set-up, trajectory, traction) and of the
    sweeps page."""
    return {
        "drives.payload": field_term(DriveSetup, "payload"),
        "drives.rated_fraction": field_term(DriveSetup, "rated_fraction"),
        "drives.safety_factor": field_term(DriveSetup, "safety_factor"),
        "trajectory.t_end": field_term(Trajectory, "t_end"),
        "trajectory.dt": field_term(Trajectory, "dt"),
        "traction.mu": _term(
            TypeAdapter(FrictionCoefficient).json_schema()
            | {"description": "Friction coefficient (instead of the surface's)."}
        ),
        "pipe.inclination": field_term(pipes.Pipe, "inclination"),
        "sweep.n": field_term(SweepSpec, "n"),
        "sweep.seed": field_term(SweepSpec, "seed"),
    }


def _analyses() -> list[AnalysisTerm]:
    from app.core.sweeps.analyses import ANALYSES

    return [
        AnalysisTerm(name=a.name, description=a.description, families=list(a.families))
        for a in ANALYSES.values()
    ]


def _family(family: Family, analyses: list[AnalysisTerm]) -> FamilyTerm:
    cls = DESIGN_CLASSES[family]
    tracked = family == "tracked"
    return FamilyTerm(
        name=family,
        title=cls.TITLE,
        description=(cls.__doc__ or "").strip().splitlines()[0],
        robot_field=cls.ROBOT_FIELD,
        default_preset=default_preset(family),
        presets=[Term(name=n, description=d) for n, d in presets_of(family).items()],
        analyses=[a.name for a in analyses if family in a.families],
        drives=list(JOINT_NAMES) if tracked else [],
        export_formats=list(export.FORMATS) if tracked else [],
        scene=SCENE_CONTENTS[family],
    )


@lru_cache(maxsize=1)
def vocabulary() -> Vocabulary:
    """Every word list of the pages (built once: the declarations do not change at run time)."""
    analyses = _analyses()
    load_cases = get_args(DriveSetup.model_fields["load_case"].annotation)
    return Vocabulary(
        families=[_family(f, analyses) for f in FAMILIES],
        drives=list(JOINT_NAMES),
        load_cases=[Term(name=c, description=drives.LOAD_CASES[c]) for c in load_cases],
        surfaces=[Term(name=n, description=d) for n, d in pipes.SURFACES.items()],
        orientations=list(get_args(pipes.Orientation)),
        servos=[
            ServoTerm(
                name=s.key,
                description=s.name,
                rated_torque=s.rated_torque,
                stall_torque=s.stall_torque,
            )
            for s in servos.SERVOS.values()
        ],
        export_formats=list(export.FORMATS),
        analyses=analyses,
        samplings=[Term(name=n, description=SAMPLINGS.get(n, "")) for n in get_args(Sampling)],
        contact_policies=contact_policies(),
        run_kinds=run_kinds(),
        profile_kinds=profile_kinds(),
        control_paths=control_paths(),
        control_loops=control_loops(),
        papers=papers(),
        verdicts=verdicts(),
        fields=page_fields(),
    )
