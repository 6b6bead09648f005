"""Servo catalog for the six positioning drives, margins per drive, and the paper's peaks.

Paper section 2: "The drives selected for the rotating rings are digital servomotors Hitec
HS-7950TH that are compact size, possess high holding torque and an integrated position
controller"; section 5: the multibody simulations gave "torques in the arm drives [that] do
not exceed 3.6 Nm, whereas in the body drives 2 Nm" (:data:`PAPER_PEAKS`).

Figures.  The stall torques, speeds and masses below are the manufacturers' published
datasheet figures **as recalled by the studio's authors, to be checked against the current
datasheets** before a servo is bought; the voltage is part of each entry (a servo's torque
scales roughly with its supply voltage).  Hobby-servo makers publish the *stall* torque only;
the studio's ``rated_torque`` - the torque a drive may hold continuously, which the pass/fail
uses - is **an assumption: 50 % of stall** (the usual duty rule for holding with an RC or
smart servo without overheating; Robotis' manuals recommend designing for ≤ 1/5 of stall for
stable motion, which would be stricter).  Each entry says where its numbers come from.

Margin of a drive: ``1 − peak / rated`` (the fraction of the rated torque left; negative when
exceeded); ``ok = peak ≤ rated``; the limiting drive has the smallest margin.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Annotated

import numpy as np
from pydantic import Field

from app.core.errors import FieldError

from .mechanism import DRIVE_KINDS, JOINT_NAMES

__all__ = [
    "DEFAULT_SERVO",
    "KGF_CM",
    "PAPER_PEAKS",
    "RATED_FRACTION",
    "SERVOS",
    "DriveRating",
    "Servo",
    "paper_comparison",
    "rate_drives",
]

KGF_CM = 0.0980665
"""N·m per kgf·cm (hobby-servo datasheets give kg·cm)."""

RATED_FRACTION = 0.5
"""Studio assumption: continuous (rated) holding torque = this fraction of the stall torque."""

MIN_RATED_FRACTION = 0.01
"""Physical floor of ``rated_fraction``: a servo rated below 1 % of its stall torque is no
rating (and 1 − peak/rated stays finite: a fraction of 5e-324 gave margins of −2.5e306 or −∞)."""
RatedFraction = Annotated[float, Field(ge=MIN_RATED_FRACTION, le=1, allow_inf_nan=False)]
"""A servo's rated torque as a fraction of its stall torque, wherever one is accepted."""


@dataclass(frozen=True)
class Servo:
    key: str
    name: str
    voltage: float  # V
    stall_torque: float  # N·m
    rated_torque: float  # N·m
    speed: float  # rad/s, no load
    mass: float  # kg
    source: str
    rated_source: str

    def to_dict(self) -> dict:
        return asdict(self)


def _hitec(key, name, voltage, kgcm, s60, mass, extra=""):
    stall = kgcm * KGF_CM
    return Servo(
        key,
        name,
        voltage,
        stall,
        RATED_FRACTION * stall,
        (np.pi / 3) / s60,
        mass,
        f"Hitec datasheet as recalled, to be checked: {kgcm:g} kg·cm stall and {s60:g} s/60° "
        f"at {voltage:g} V, {mass * 1e3:.0f} g{extra}",
        f"not published by Hitec; studio assumption {RATED_FRACTION:.0%} of stall",
    )


def _robotis(key, name, voltage, stall, rpm, mass, amps):
    return Servo(
        key,
        name,
        voltage,
        stall,
        RATED_FRACTION * stall,
        rpm * 2 * np.pi / 60,
        mass,
        f"Robotis e-manual as recalled, to be checked: stall {stall:g} N·m at {voltage:g} V, "
        f"{amps:g} A; no-load {rpm:g} rev/min; {mass * 1e3:.0f} g",
        f"no continuous rating published; studio assumption {RATED_FRACTION:.0%} of stall "
        "(Robotis recommends ≤ 1/5 of stall for stable motion)",
    )


SERVOS: dict[str, Servo] = {
    s.key: s
    for s in (
        _hitec(
            "hitec_hs7950th",
            "Hitec HS-7950TH (7.4 V)",
            7.4,
            35.0,
            0.14,
            0.068,
            "; the servo the paper selected (section 2)",
        ),
        _hitec("hitec_hs7950th_6v", "Hitec HS-7950TH (6.0 V)", 6.0, 24.0, 0.17, 0.068),
        _robotis(
            "dynamixel_xm430_w350", "Robotis Dynamixel XM430-W350 (12 V)", 12.0, 4.1, 46, 0.082, 2.3
        ),
        _robotis("dynamixel_mx64", "Robotis Dynamixel MX-64 (12 V)", 12.0, 6.0, 63, 0.126, 4.1),
        _robotis(
            "dynamixel_xh540_w270",
            "Robotis Dynamixel XH540-W270 (12 V)",
            12.0,
            10.6,
            46,
            0.165,
            4.4,
        ),
    )
}
DEFAULT_SERVO = "hitec_hs7950th"

PAPER_PEAKS = {
    "arm": 3.6,
    "ring": 2.0,
    "source": "paper section 5: 'the torques in the arm drives do not exceed 3.6 Nm, whereas "
    "in the body drives 2 Nm' (three simulations on one trajectory, Figs 4-6; the paper's "
    "masses, geometry, payload and trajectory are not given)",
}


@dataclass(frozen=True)
class DriveRating:
    name: str
    kind: str
    servo: str
    peak: float
    rated_torque: float
    stall_torque: float
    margin: float
    ok: bool
    stall_ok: bool


def _servo(key: str, field: str = "servo") -> Servo:
    try:
        return SERVOS[key]
    except KeyError:
        raise FieldError(
            (field,), f"{field}: unknown servo {key!r}; known: {', '.join(SERVOS)}"
        ) from None


def rate_drives(
    peaks,
    servo: str = DEFAULT_SERVO,
    servos: dict[str, str] | None = None,
    rated_fraction: float | None = None,
):
    """Ratings of the six drives for peak torques ``peaks`` (6, N·m): ``servo`` for every
    drive unless ``servos`` names another per drive.  ``rated_fraction`` replaces the
    studio's assumption :data:`RATED_FRACTION` (rated = fraction × stall)."""
    peaks = np.abs(np.asarray(peaks, dtype=float).reshape(6))
    default = _servo(servo)
    if rated_fraction is not None and not (
        math.isfinite(rated_fraction) and MIN_RATED_FRACTION <= rated_fraction <= 1
    ):
        raise FieldError(
            ("rated_fraction",),
            f"rated_fraction: {rated_fraction} must be within [{MIN_RATED_FRACTION}, 1]",
        )
    for name in servos or {}:
        if name not in JOINT_NAMES:
            raise FieldError(
                ("servos",), f"servos: {name!r} is not a drive ({', '.join(JOINT_NAMES)})"
            )
    out = []
    for name, peak in zip(JOINT_NAMES, peaks, strict=True):
        sv = _servo(servos[name], "servos") if servos and name in servos else default
        rated = sv.rated_torque if rated_fraction is None else rated_fraction * sv.stall_torque
        out.append(
            DriveRating(
                name,
                DRIVE_KINDS[name],
                sv.key,
                float(peak),
                rated,
                sv.stall_torque,
                float(1.0 - peak / rated),
                bool(peak <= rated),
                bool(peak <= sv.stall_torque),
            )
        )
    return out


def paper_comparison(peaks, load_case: str, payload: float | None = None) -> list[dict]:
    """The paper's reported peaks beside the studio's (max over the arm / ring drives)."""
    peaks = np.abs(np.asarray(peaks, dtype=float).reshape(6))
    rows = []
    for kind, label in (("arm", "arm drives"), ("ring", "body (ring) drives")):
        idx = [k for k, n in enumerate(JOINT_NAMES) if DRIVE_KINDS[n] == kind]
        studio = float(np.max(peaks[idx]))
        rows.append(
            {
                "kind": kind,
                "label": label,
                "paper_peak": PAPER_PEAKS[kind],
                "studio_peak": studio,
                "load_case": load_case,
                "payload": payload,
                "note": PAPER_PEAKS["source"]
                + "; studio: the mechanism model of docs/mechanism.md (5.14 kg, pivot axis "
                "through the track centre), this load case and configuration/trajectory",
            }
        )
    return rows
