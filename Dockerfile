# The same steps as `make run`: a venv, an editable install of the project, `python -m app`.
FROM python:3.11-slim

# Bound to 0.0.0.0: `docker run -e STUDIO_TOKEN=...` is required (the studio refuses to start
# without it and prints the login link). Any Host name is answered: the token guards the port.
ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 \
    STUDIO_DATA_DIR=/home/studio/data \
    STUDIO_TRUSTED_HOSTS='["*"]'

RUN useradd --create-home --uid 1000 studio
WORKDIR /home/studio/app
COPY --chown=studio:studio pyproject.toml README.md ./
COPY --chown=studio:studio app ./app
COPY --chown=studio:studio static ./static
COPY --chown=studio:studio docs/validation ./docs/validation
RUN mkdir -p /home/studio/data && chown studio:studio /home/studio/data
USER studio
RUN python3 -m venv .venv && .venv/bin/python -m pip install --quiet -e .

VOLUME /home/studio/data
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD [".venv/bin/python", "-c", "import urllib.request,sys; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4).status == 200 else 1)"]
CMD [".venv/bin/python", "-m", "app", "--host", "0.0.0.0", "--port", "8000"]
