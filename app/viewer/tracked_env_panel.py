"""The tracked studio's Environment folder for one session: apply the fluid and
the robot's physical inputs to the parameters.

*Apply to the parameters* builds an ``Environment`` from the inputs (on top of the stored
one, so fields the folder does not show, e.g. ``g`` or an explicit force from the REST API,
are kept), calls the core's ``apply_environment`` on the design's parameters and saves the
resulting parameters together with the environment in one revision, through the studio's
validated save path; the parameter inputs then show the new forces. A rejected input names
its field and saves nothing. The note under the button says how each force was set (the
core's provenance) and, when the parameters hold another value (edited since), that value.
No physics here: the forces are ``apply_environment``'s.
"""

from __future__ import annotations

from pydantic import ValidationError

from app.core.errors import error_message
from app.core.tracked.environment import Environment, apply_environment
from app.viewer.callbacks import named
from app.viewer.markdown import md_escape
from app.viewer.tracked_env_gui import EnvironmentGui, environment_error, force_lines
from app.viewer.tracked_host import TrackedHost


class EnvironmentPanel:
    """The Environment folder of one session: reload, density note, Apply."""

    def __init__(self, studio: TrackedHost) -> None:
        self.studio = studio
        self.session = studio.session
        self.applied = 0  # successful applies (tests wait on it)

    @property
    def gui(self) -> EnvironmentGui:
        return self.studio.gui.environment

    def wire(self) -> None:
        g, guard = self.gui, self.session.guard
        for handle in (g.fluid, g.inputs["density"]):
            handle.on_update(
                guard(named("showing the density", lambda _e: self.gui.show_density()))
            )
        g.apply.on_click(guard(named("applying the environment", lambda _e: self.apply())))

    def reload(self) -> None:
        """Show the stored environment and how it sets the stored forces."""
        self.gui.set_environment(self.studio.tracked.environment)
        self.gui.set_message("")
        self.show_forces()

    def show_forces(self) -> None:
        """The note: for a stored environment, each force as the core gives it from the
        stored parameters (and the parameters' value where it differs)."""
        d = self.studio.tracked
        if d.environment is None:
            self.gui.show_forces("", [])
            return
        try:
            computed, how = apply_environment(d.params, d.environment)
        except ValueError as exc:
            self.gui.show_forces(
                "Forces from the environment", [f"- ⚠ {md_escape(error_message(exc))}"]
            )
            return
        self.gui.show_forces("Forces from the environment", force_lines(d.params, computed, how))

    def apply(self) -> None:
        g, studio = self.gui, self.studio
        try:
            env = Environment.merged(studio.tracked.environment, g.fields())
        except ValidationError as exc:
            g.set_message(f"⚠ {md_escape(environment_error(exc))} - nothing applied.")
            return
        try:
            params, _how = apply_environment(studio.tracked.params, env)
        except ValueError as exc:  # a force outside the parameters' bounds
            g.set_message(f"⚠ {md_escape(error_message(exc))} - nothing applied.")
            return
        if not studio.save_tracked(params=params.model_dump(), environment=env.model_dump()):
            return  # a conflict reloaded the view; the user is told
        g.set_message("")
        g.set_environment(studio.tracked.environment)
        studio.params_changed()
        self.applied += 1  # last: a test waiting on it sees the widgets updated
