"""Where the pages live: the repository's ``static/`` (the project runs as an editable install)."""

from pathlib import Path

STATIC_DIR = Path(__file__).resolve().parents[2] / "static"
