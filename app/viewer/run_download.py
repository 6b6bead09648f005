"""The last run of a studio as files to download: CSV and JSON, named after the design.

The CSV is the API's (``?format=csv`` of the run: the same columns, rows and numbers, the
core's tables) with the units in its header (``s_C [m]``, from :mod:`app.core.run_units`);
the JSON is the API's run report with a ``units`` entry. The buttons are the results
folder's (:class:`~app.viewer.playback_panel.ResultPanel`); the file goes to the browser that
clicked (viser's ``send_file_download``).
"""

from __future__ import annotations

import csv
import io
import json
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from app.core import tables
from app.core.results import columns_csv
from app.core.run_units import ROLLING_RUN_UNITS, TRACKED_RUN_UNITS, with_units
from app.viewer.callbacks import named

FORMATS = ("csv", "json")
_UNSAFE = re.compile(r'[\x00-\x1f\x7f/\\:*?"<>|]+')


def file_name(design_name: str, ext: str) -> str:
    """``<design name> - run.<ext>``, without the characters a file name cannot hold."""
    name = " ".join(_UNSAFE.sub(" ", design_name).split()).strip(". ") or "design"
    return f"{name[:120]} - run.{ext}"


def _with_unit_header(text: str, units: Mapping[str, str]) -> str:
    header, _, rows = text.partition("\n")
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(with_units(next(csv.reader([header])), units))
    return buffer.getvalue() + rows


@dataclass(frozen=True)
class RunFiles:
    """A run's CSV (one row per sample) and JSON (the report with its units)."""

    csv_text: str
    report: Mapping[str, Any]
    units: Mapping[str, str]

    def content(self, fmt: str) -> bytes:
        if fmt == "csv":
            return self.csv_text.encode()
        return json.dumps({**self.report, "units": dict(self.units)}, ensure_ascii=False).encode()


def tracked_run_files(run: Any) -> RunFiles:
    """The files of a tracked run (the core's ``DesignRun``: the API's ``/simulate``)."""
    text = _with_unit_header(columns_csv(run.columns()), TRACKED_RUN_UNITS)
    return RunFiles(text, run.report().model_dump(mode="json"), TRACKED_RUN_UNITS)


def rolling_run_files(trajectory: Any) -> RunFiles:
    """The files of a rolling run (the core's ``Trajectory``: the API's rolling run)."""
    data = trajectory.as_dict()
    text = _with_unit_header(tables.sqr_run_table(data).csv(), ROLLING_RUN_UNITS)
    return RunFiles(text, data, ROLLING_RUN_UNITS)


class RunDownloads:
    """The Download CSV / JSON buttons of one results folder and the files they send.

    :meth:`offer` takes how to make the files of the last result; they are made on the
    first click (not on the Run: a run's plots must not wait for its CSV)."""

    def __init__(self, session: Any, design_name: Callable[[], str]) -> None:
        self.session = session
        self._design_name = design_name
        self._make: Callable[[], RunFiles] | None = None
        self._files: RunFiles | None = None
        self.sent: list[str] = []  # names of the files sent (tests read it)

    def wire(self, buttons: Mapping[str, Any]) -> None:
        """``buttons``: format → button."""
        for fmt, button in buttons.items():
            button.on_click(self.session.guard(named("downloading the run", self._sender(fmt))))

    def offer(self, make: Callable[[], RunFiles] | None) -> None:
        """The files of the result shown now (``None``: no result, nothing to send)."""
        self._make, self._files = make, None

    def files(self) -> RunFiles | None:
        if self._files is None and self._make is not None:
            self._files = self._make()
        return self._files

    def _sender(self, fmt: str) -> Callable[[Any], None]:
        def send(event: Any) -> None:
            files = self.files()
            if files is None:
                return
            name = file_name(self._design_name(), fmt)
            # save at once: the click was the request (not a link in a notification)
            event.client.send_file_download(name, files.content(fmt), save_immediately=True)
            self.sent.append(name)

        return send
