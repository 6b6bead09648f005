"""The studio's 3D viewer: a viser server inside the API process, one session per browser.

* ``server``        - ``StudioViewer``: start/stop viser, create and close sessions.
* ``routing``       - how a browser's websocket names its design (``/design/{id}`` upstream).
* ``session``       - ``StudioSession``: per-client state, error isolation, saving.
* ``tracked_studio``- the tracked robot's studio logic (edits, runs, playback, camera).
* ``tracked_gui``   - its GUI widgets and unit conversion.
* ``tracked_scene`` - its 3D scene (pipe, robot, path of C).
* ``tracked_run``   - the calls into ``app.core.tracked`` (no physics in the viewer).
* ``playback``      - trajectory clock and 20 Hz playback thread.
"""
