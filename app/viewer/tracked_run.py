"""The viewer's calls into the tracked robot's core: check inputs, run a simulation, fit.

No physics and no geometry here: the model, the integration, the profiles, the mechanism,
the pipes, the fit check, auto-fit, the envelope and the elbow passage are
``app.core.tracked``'s. This module only turns a stored :class:`TrackedDesign` (or the
values the widgets hold) into core calls and the core's errors into messages a user can act
on (:class:`RunError`, ``ValueError`` with the core's own "<field>: <why>" text).

Drive margins: :func:`drive_margins` (the core's ``drive_torques_for``: the
paper's load cases at the shown configuration, rated by the servo catalog) and
:func:`driven_links` (which link each positioning drive turns, from the core's kinematic tree).

Fit view: :func:`fit_design` = ``robot_parts`` + ``check_fit`` (what the scene
draws is exactly what the checker tested), :func:`autofit_design`, :func:`design_envelope`,
:func:`elbow_check` + :func:`elbow_animation`, and the meshes the scene shows
(:func:`pipe_geometry`, :func:`elbow_geometry`, :func:`part_geometry`) in the core's world
frame (x along the pipe axis, y left, z up).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from app.core.control.tracked_trace import ControlReport
from app.core.errors import error_loc, error_message
from app.core.tracked.autofit import AutofitResult, autofit
from app.core.tracked.design import (
    DriveSetup,
    ElbowSetup,
    TrackedDesign,
    drive_torques_for,
    track_spacing,
)
from app.core.tracked.drives import DriveTorqueResult
from app.core.tracked.elbow import ElbowResult, elbow_passage, elbow_pose
from app.core.tracked.envelope import Envelope, envelope
from app.core.tracked.fit import EPS, GAP_TOL, FitResult, check_fit, check_fit_batch
from app.core.tracked.geometry import Part, part_mesh
from app.core.tracked.mechanism import (
    JOINT_NAMES,
    Joints,
    Mechanism,
    check_joints,
    driven_links,
    joint_limits,
    robot_parts,
)
from app.core.tracked.pipe_run import PipeRun, gamma_for
from app.core.tracked.pipes import (
    Elbow,
    Pipe,
    elbow_local,
    elbow_mesh,
    pipe_frame,
    pipe_mesh,
)
from app.core.tracked.placement_study import PlacementStudy, placement_study
from app.core.tracked.profiles import profile_duration
from app.core.tracked.simulate import SimulationResult
from app.core.tracked.simulation_run import DesignRun, run_simulation
from app.viewer import expressions
from app.viewer.expressions import ExpressionCheck

__all__ = [
    "ExpressionCheck",
    "RunError",
    "RunOutcome",
    "check_expression",
    "duration_of",
    "run_design",
    "slope_of",
    "DriveSetup",
    "DriveTorqueResult",
    "drive_margins",
    "placement_study_of",
    "track_spacing_of",
    "driven_links",
    "validate_drives",
    "EPS",
    "GAP_TOL",
    "JOINT_NAMES",
    "AutofitResult",
    "ElbowAnimation",
    "ElbowResult",
    "Envelope",
    "FitView",
    "autofit_design",
    "design_envelope",
    "elbow_animation",
    "elbow_check",
    "elbow_geometry",
    "error_message",
    "fit_design",
    "limits_of",
    "part_geometry",
    "pipe_geometry",
    "validate_elbow",
    "validate_joints",
    "validate_pipe",
]


class RunError(Exception):
    """A run the user can fix (bad input, diverged, too long); the message says how."""


@dataclass(frozen=True)
class RunOutcome:
    result: SimulationResult
    elapsed_s: float
    mode: str
    run: PipeRun  # the run in the pipe: γ, wall check, contacts, traction verdict
    control: ControlReport | None = None  # the controller's side of a closed-loop run
    design_run: DesignRun | None = None  # the core's run as the API has it (downloads)


def check_expression(text: str) -> ExpressionCheck:
    """Parse a torque function of ``time``; on a syntax error say where."""
    return expressions.check_expression(text, example="0.2*sin(time)")


def duration_of(design: TrackedDesign) -> float | None:
    """The profile's own duration (s) in profile mode, else ``None``."""
    setup = design.simulation
    if setup.mode == "profile" and setup.profile is not None:
        return profile_duration(setup.profile)
    return None


def run_design(design: TrackedDesign, *, max_samples: int, timeout_s: float | None) -> RunOutcome:
    """Run the design's simulation set-up in its pipe (the core's ``run_simulation``: γ from
    the pipe, the wall check at every sample, the traction verdict); raise
    :class:`RunError` for user errors, in the core's words (a sprocket torque's motion
    function named ``M_n1`` / ``M_n2`` as the panel names it).

    Torque and hold modes run ``t_end`` seconds; profile mode runs for the profile's own
    duration.
    """
    started = time.perf_counter()
    try:
        done = run_simulation(design, max_samples=max_samples, timeout_s=timeout_s)
    except ValueError as exc:
        loc = error_loc(exc) or ()
        where = f"M_n{loc[1] + 1}: " if loc[:1] == ("torques",) and len(loc) > 1 else ""
        raise RunError(where + error_message(exc)) from None
    run = done.pipe_run
    return RunOutcome(
        result=run.result,
        elapsed_s=time.perf_counter() - started,
        mode=design.simulation.mode,
        run=run,
        control=done.control,
        design_run=done,
    )


def slope_of(design: TrackedDesign) -> tuple[float, str]:
    """The slope γ a run of the design uses and where it comes from ("pipe"/"override")."""
    return gamma_for(design.pipe, design.simulation.gamma)


# -- fit view -------------------------------------------------------------------------------


@dataclass(frozen=True)
class FitView:
    """One configuration as the fit view shows it: the parts (``robot_parts``, body frame),
    the verdict (``check_fit``, with ``body_transform`` in the core's world) and how long the
    two core calls took."""

    parts: list[Part]
    fit: FitResult
    elapsed_s: float


def limits_of(mech: Mechanism) -> dict[str, tuple[float, float]]:
    """Box limits (rad) of the six drives (the ring spread is checked by
    :func:`validate_joints`)."""
    return joint_limits(mech)


def validate_joints(mech: Mechanism, values: dict[str, float]) -> Joints:
    """``Joints`` from six drive angles (rad); ``ValueError`` with the core's message (limits,
    ring spread stops, NaN)."""
    joints = Joints(**{name: float(values[name]) for name in JOINT_NAMES})
    check_joints(mech, joints)
    return joints


def validate_pipe(fields: dict) -> Pipe:
    """A ``Pipe`` from its fields; ``ValueError`` (pydantic's included) naming the field."""
    return Pipe.model_validate(fields)


def validate_elbow(pipe: Pipe, bend_radius: float, plane: str) -> ElbowSetup:
    """An ``ElbowSetup`` that is valid for ``pipe`` (the bend radius must exceed half the
    section); ``ValueError`` naming the field."""
    setup = ElbowSetup(bend_radius=bend_radius, plane=plane)
    Elbow(pipe=pipe, bend_radius=setup.bend_radius, plane=setup.plane)
    return setup


def fit_design(mech: Mechanism, joints: Joints, pipe: Pipe) -> FitView:
    """The parts and the fit check of one configuration (``ValueError`` for bad input)."""
    started = time.perf_counter()
    parts = robot_parts(mech, joints)
    fit = check_fit(mech, joints, pipe)
    return FitView(parts=parts, fit=fit, elapsed_s=time.perf_counter() - started)


def validate_drives(fields: dict) -> DriveSetup:
    """A ``DriveSetup`` from its fields; ``ValueError`` (pydantic's included) naming the
    field."""
    return DriveSetup.model_validate(fields)


def drive_margins(mech: Mechanism, joints: Joints, setup: DriveSetup) -> DriveTorqueResult:
    """Holding torques, ratings and the limiting drive of one configuration (~1 ms)."""
    return drive_torques_for(mech, joints, setup)


def placement_study_of(mech: Mechanism, joints: Joints, setup: DriveSetup) -> PlacementStudy:
    """The arm / ring torques of the set-up's load case with its force at every placement on
    the running surface (the core's ``placement_study``, ~2 ms)."""
    return placement_study(mech, joints, setup.load_case, setup.case_payload)


def track_spacing_of(mech: Mechanism, joints: Joints) -> float | None:
    """The mechanism's lateral track distance (m) at ``joints``; ``None`` if they are not a
    valid configuration of it."""
    try:
        return track_spacing(mech, joints)
    except ValueError:
        return None


def autofit_design(mech: Mechanism, pipe: Pipe) -> AutofitResult:
    """Auto-fit: the joints that put both tracks on the wall, or why none exist."""
    return autofit(mech, pipe)


def design_envelope(mech: Mechanism) -> Envelope:
    """The mechanism's envelope (cached per mechanism by the core; ~0.3 s the first time)."""
    return envelope(mech)


def elbow_check(
    mech: Mechanism, joints: Joints | None, pipe: Pipe, setup: ElbowSetup
) -> ElbowResult:
    """Elbow passage (``joints=None``: auto-fit re-run along the way)."""
    return elbow_passage(mech, joints, pipe, setup.bend_radius, setup.plane)


@dataclass(frozen=True)
class ElbowAnimation:
    """Body poses along the elbow for the animation: ``s`` (m, arc position of the body
    centre from the start of the arc) and ``poses`` (N, 4, 4) in the core's world, plus the
    joints they were made with.  The poses are the core's ``elbow_pose`` (the straight-pipe
    cross-sectional pose carried along the centreline, spanning the curve like a vehicle);
    the settling on the tracks that the passage check adds at every sample is shown at the
    worst sample only (``ElbowResult.worst_transform``)."""

    s: np.ndarray
    poses: np.ndarray
    joints: Joints
    arc_length: float


def elbow_animation(
    mech: Mechanism,
    joints: Joints,
    pipe: Pipe,
    setup: ElbowSetup,
    *,
    straight: float,
    samples: int = 121,
) -> ElbowAnimation:
    """Poses of the robot travelling through the elbow, from ``straight`` m before the arc
    to ``straight`` m after it (minus half the body, so it stays inside the drawn runs)."""
    check_joints(mech, joints)
    q = joints.as_array()
    pose = check_fit_batch(mech, q[None], pipe)["body_pose"][0]  # (y, z, roll) of the body
    arc = setup.bend_radius * math.pi / 2
    half_body = mech.body_length / 2
    margin = max(straight - half_body, 0.0)
    s = np.linspace(-margin, arc + margin, int(min(max(samples, 2), 1001)))
    # half a track length: the chord the body spans (elbow.py's _half_span)
    local = elbow_pose(s, pose, setup.bend_radius, setup.plane, mech.track_length / 2)
    poses = pipe_frame(pipe) @ local
    return ElbowAnimation(s=s, poses=poses, joints=joints, arc_length=arc)


def _arrays(mesh) -> tuple[np.ndarray, np.ndarray]:
    return (
        np.asarray(mesh.vertices, dtype=np.float32),
        np.asarray(mesh.faces, dtype=np.uint32),
    )


def _lower_half(vertices: np.ndarray, faces: np.ndarray, up: np.ndarray):
    """Keep the faces whose vertices all lie in the lower half of their cross-section
    (``up`` ≤ 0: the section's own up coordinate of every vertex) - a cut-away view."""
    keep = np.all(up[faces] <= 1e-9, axis=1)
    return vertices, faces[keep]


def _pipe_frame_coords(pipe: Pipe, vertices: np.ndarray) -> np.ndarray:
    """World points in the (incoming) pipe frame, by the core's ``pipe_frame``."""
    P = pipe_frame(pipe)
    return (vertices - P[:3, 3]) @ P[:3, :3]


def pipe_geometry(
    pipe: Pipe, start: float, end: float, *, cut: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of the straight pipe from ``start`` to ``end`` (m along its axis)
    in the core's world (``pipe_mesh`` moved along the axis). ``cut``: only the lower half
    of the wall (below the axis in the pipe frame's up), so the robot is seen from above."""
    length = max(end - start, 1e-3)
    mesh = pipe_mesh(pipe, length)
    mesh.apply_translation(pipe_frame(pipe)[:3, 0] * (0.5 * (start + end)))
    vertices, faces = _arrays(mesh)
    if cut:
        up = _pipe_frame_coords(pipe, vertices.astype(float))[:, 2]
        vertices, faces = _lower_half(vertices, faces, up)
    return vertices, faces


def elbow_geometry(
    pipe: Pipe, setup: ElbowSetup, straight: float, *, cut: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of the elbow (``elbow_mesh``) in the core's world; ``cut``: the
    lower half of every section (the section's up from the core's ``elbow_local``)."""
    mesh = elbow_mesh(pipe, setup.bend_radius, setup.plane, straight=straight)
    vertices, faces = _arrays(mesh)
    if cut:
        local = _pipe_frame_coords(pipe, vertices.astype(float))
        _, up, _ = elbow_local(local, setup.bend_radius, setup.plane)
        vertices, faces = _lower_half(vertices, faces, np.asarray(up))
    return vertices, faces


def part_geometry(part: Part) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a part in its own frame (``part_mesh`` without the pose: the
    scene applies ``part.transform`` to the node, so a joint move is a pose update)."""
    sections = 48 if part.shape == "cylinder" and part.size[0] > 0.04 else 24
    return _arrays(part_mesh(dataclasses.replace(part, transform=np.eye(4)), sections=sections))
