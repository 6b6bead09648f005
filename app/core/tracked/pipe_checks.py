"""A tracked design's pipe analyses, one call each: the fit check, auto-fit, the envelope and
the elbow passage of a case's mechanism, joints and pipe (a :class:`~.design.TrackedDesign`,
or a request holding the same fields) and an elbow set-up.

The API's ``/fit``, ``/autofit``, ``/envelope`` and ``/elbow``, the CLI's commands of the same
names and the sweeps' analyses call these, so the fit mode (``auto``: the pipe's default) and
the elbow's configuration (the case's joints, or auto-fit re-run along the bend) are decided
in one place.  Errors are the core's ``ValueError`` / ``FieldError`` naming the field.
"""

from __future__ import annotations

from typing import Protocol

from .autofit import AutofitResult, autofit
from .design import ElbowSetup
from .elbow import ElbowResult, elbow_passage
from .envelope import Envelope, envelope
from .fit import FitMode, FitResult, check_fit
from .mechanism import Joints, Mechanism
from .pipes import Pipe

__all__ = ["PipeCase", "autofit_of", "elbow_of", "envelope_of", "fit_of"]


class PipeCase(Protocol):
    """What the pipe analyses read: a design's (or a request's) mechanism, joints and pipe."""

    mechanism: Mechanism
    joints: Joints | None
    pipe: Pipe


def _mode(mode: FitMode | None) -> str | None:
    return None if mode in (None, "auto") else mode


def fit_of(design: PipeCase, mode: FitMode | None = None) -> FitResult:
    """The fit check of the design's joints in its pipe."""
    return check_fit(design.mechanism, design.joints, design.pipe, mode=_mode(mode))


def autofit_of(design: PipeCase, mode: FitMode | None = None) -> AutofitResult:
    """The joints that put both tracks on the design's pipe wall, or why none exist."""
    return autofit(design.mechanism, design.pipe, mode=_mode(mode))


def envelope_of(design: PipeCase) -> Envelope:
    """The design's mechanism's envelope (smallest pipe and duct, vertical range)."""
    return envelope(design.mechanism)


def elbow_of(
    design: PipeCase, setup: ElbowSetup, *, fixed: bool = False, mode: FitMode | None = None
) -> ElbowResult:
    """The passage of the elbow ``setup`` (bend radius, plane; the section is the design's
    pipe): at the design's joints if ``fixed``, else auto-fit re-run along the bend."""
    joints = design.joints if fixed else None
    return elbow_passage(
        design.mechanism, joints, design.pipe, setup.bend_radius, setup.plane, mode=_mode(mode)
    )
