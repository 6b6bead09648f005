"""The rolling studio's leg-torque view for one session (the *Rolling* tab's last folder).

The hip motors' torque of the four legs for the design pose and a rolling state (ω_s, α_s
of the shell, ω_1, α_1 of the motors, heading β), side by side: the paper's eq. 15 and
eq. 18 as printed, and the complete derivation (eq. 14 with the exact velocities, with and
without the leg's own inertia). Every number is the core's (:func:`app.core.rolling.cqr.leg_parameters`
and :func:`~app.core.rolling.cqr.leg_torques`, what the API's leg-torque route calls); the inputs are the core's
``LegTorqueSetup`` fields. The paper derives it for the CQR; for the SQR rolling straight
the same planar derivation holds (legs in x–z planes, rolling about y), so both families
show it. Where the two differ is explained in ``docs/derivations.md`` (C1–C6).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from app.core.rolling.cqr import LegTorqueSetup, leg_parameters, leg_torques
from app.core.rolling.design import RollingDesign
from app.viewer.callbacks import named
from app.viewer.field_controls import Control, number_from_field
from app.viewer.markdown import md_escape
from app.viewer.rolling_host import RollingHost
from app.viewer.units import DEG

#: The state inputs: LegTorqueSetup field → the viewer's words, shown unit and step.
STATE_CONTROLS = {
    "omega_s": Control("ω_s shell", None, 0.1),
    "alpha_s": Control("α_s shell", None, 0.1),
    "omega_1": Control("ω_1 motor", None, 0.1),
    "alpha_1": Control("α_1 motor", None, 0.1),
    "beta": Control("β heading (eq. 15)", "°", 1.0),
    "phi_roll": Control("φ rolled by", "°", 1.0),
}
AT_REST = dict(alpha_s=0.0, alpha_1=0.0, omega_s=0.0, omega_1=0.0, beta=0.0)
#: The columns of the table: the core's key and its heading.
COLUMNS = (
    ("eq15", "eq. 15"),
    ("eq18", "eq. 18"),
    ("complete", "complete"),
    ("complete_point_mass", "complete, J = 0"),
)
FORMS = (
    "Paper: eqs 15 and 18 as printed (section 2.1, ϑ = θ_1 + φ). Complete: eq. 14 with the "
    "exact velocities, T_1 = m l [l (α_1 + α_s) − R1 α_s sin ϑ + R α_s cos θ_1 + "
    "R ω_s² sin θ_1 − g cos ϑ] + J (α_1 + α_s). They differ in the sign of gravity (C5), "
    "the α_s bracket and the ω_s ω_1 terms (C4; the complete torque has none, but a "
    "centripetal R ω_s² sin θ_1); eq. 15 at β = 0 is not eq. 18 (C1) and depends on β (C2)."
)


class TorquePanel:
    """The leg-torque folder: state inputs, "from the set-up", the table and the notes."""

    def __init__(self, host: RollingHost) -> None:
        self.host = host
        self.inputs: dict[str, Any] = {}
        self.rows: list[dict[str, float]] = []  # per leg, the core's torques (tests read them)

    def build(self, tab: Any) -> None:
        gui = self.host.gui.gui
        with tab, gui.add_folder("Leg torque (eqs 15, 18)", expand_by_default=True):
            self.intro = gui.add_markdown("")
            for name, control in STATE_CONTROLS.items():
                self.inputs[name] = number_from_field(gui, LegTorqueSetup, name, control)
            self.from_setup = gui.add_button(
                "From the set-up (legs held)",
                hint="ω_s: the set-up's shell speed; α_s: the rigorous model's φ̈ for the "
                "set-up; the motors hold the legs' world angle: ω_1 = −ω_s, α_1 = −α_s.",
            )
            self.table = gui.add_markdown("")
            self.notes = gui.add_markdown("")

    def wire(self, guard: Callable[[Any], Any]) -> None:
        for handle in self.inputs.values():
            handle.on_update(guard(named("updating the leg torque", lambda _e: self.show())))
        self.from_setup.on_click(
            guard(named("taking the leg-torque state from the set-up", self._on_from_setup))
        )

    def state(self) -> dict[str, float]:
        """The inputs in SI (rad, rad/s, rad/s²)."""
        out = {}
        for name, handle in self.inputs.items():
            factor = DEG if STATE_CONTROLS[name].shown == "°" else 1.0
            out[name] = float(handle.value) / factor
        return out

    def _on_from_setup(self, _event: Any) -> None:
        analysis = self.host.analysis
        omega = self.host.rolling.setup.analysis.omega
        alpha = analysis.rigorous["phi_ddot"] if analysis and analysis.rigorous else 0.0
        for name, value in (
            ("omega_s", omega),
            ("alpha_s", alpha),
            ("omega_1", -omega),
            ("alpha_1", -alpha),
        ):
            self.inputs[name].value = round(float(value), 9)
        self.show()

    def show(self, design: RollingDesign | None = None) -> None:
        """The four legs' torques for the design shown (or ``design``) and the inputs."""
        design = self.host.rolling if design is None else design
        which = (
            "The paper's CQR (section 2.1)"
            if design.family == "cqr"
            else "SQR: the paper derives these for the CQR; rolling straight, the SQR's legs "
            "obey the same planar derivation"
        )
        self.intro.content = (
            "<small>Hip-motor torque of each leg for the design pose, the paper's equations "
            "beside the complete derivation (mN·m, > 0 turns the leg from the forward "
            f"horizontal downwards). {md_escape(which)}; {design.state}.</small>"
        )
        if design.legs is None:
            self.rows = []
            self.table.content = "⚠ The leg torque needs legs given by joint angles."
            self.notes.content = ""
            return
        st = self.state()
        phi_roll = st.pop("phi_roll")
        rows, static = [], []
        for i in range(len(design.legs)):
            p = leg_parameters(design, i, phi_roll)  # what leg_torque_of uses, no overrides
            rows.append(leg_torques(p, **st) | {"phi": p["phi"], "theta1": p["theta1"]})
            static.append(leg_torques(p, **AT_REST))
        self.rows = rows
        head = "| leg | φ [°] | θ_1 [°] | " + " | ".join(h for _, h in COLUMNS) + " |"
        lines = [head, "|---|---:|---:|" + "---:|" * len(COLUMNS)]
        for leg, row in zip(design.legs, rows, strict=True):
            cells = " | ".join(f"{row[key] * 1e3:.4g}" for key, _ in COLUMNS)
            lines.append(
                f"| {md_escape(leg.name)} | {row['phi'] * DEG:.1f} | {row['theta1'] * DEG:.1f} "
                f"| {cells} |"
            )
        self.table.content = "\n".join(lines)
        s = static[0]
        self.notes.content = (
            "<small>"
            + md_escape(
                f"At rest ({design.legs[0].name}, all rates 0): eq. 18 gives "
                f"{s['eq18'] * 1e3:.4g} mN·m, the complete derivation {s['complete'] * 1e3:.4g} "
                "mN·m: the static holding torque has the opposite sign. "
            )
            + md_escape(FORMS)
            + "</small>"
        )
