# Locomotion Studio for a team: two studio processes behind a small reverse proxy, one
# PostgreSQL for the designs, one shared volume for the sweeps, one Dask cluster for the
# sweeps' computing. README "Running for a team" explains it; tests/test_compose.py checks
# that every STUDIO_* variable here is a setting the studio reads.
#
#   export STUDIO_TOKEN=$(openssl rand -hex 24) POSTGRES_PASSWORD=$(openssl rand -hex 16)
#   docker compose up --build -d        # then open http://localhost:8000/login?token=$STUDIO_TOKEN

x-studio: &studio
  build: .
  image: locomotion-studio
  # The same command the tests start (`python -m app`), bound to the compose network.
  command: [".venv/bin/python", "-m", "app", "--host", "0.0.0.0", "--port", "8000"]
  environment:
    STUDIO_TOKEN: ${STUDIO_TOKEN:?set STUDIO_TOKEN (e.g. openssl rand -hex 24)}
    STUDIO_TRUSTED_HOSTS: '["*"]'
    STUDIO_DATABASE_URL: postgresql+psycopg://studio:${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}@db:5432/studio
    STUDIO_DASK_SCHEDULER: tcp://scheduler:8786
    STUDIO_DATA_DIR: /home/studio/data
    STUDIO_SWEEPS_DIR: /home/studio/data/sweeps
    STUDIO_MAX_RUNNING_SWEEPS: "2"
    STUDIO_MAX_QUEUED_SWEEPS: "8"
    STUDIO_SWEEP_MAX_AGE_DAYS: "30"
  volumes:
    - studio-data:/home/studio/data   # shared by both studios: the sweeps and their rows
  depends_on:
    db: {condition: service_healthy}
    scheduler: {condition: service_healthy}
  healthcheck:
    test: [CMD, .venv/bin/python, -c, "import urllib.request,sys; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4).status == 200 else 1)"]
    interval: 15s
    timeout: 5s
    start_period: 30s
    retries: 3
  restart: unless-stopped

services:
  proxy:
    image: nginx:1.27-alpine
    ports: ["8000:80"]
    volumes:
      - ./deploy/nginx.conf:/etc/nginx/conf.d/default.conf:ro
    depends_on:
      studio-a: {condition: service_healthy}
      studio-b: {condition: service_healthy}
    healthcheck:
      test: [CMD, wget, -q, -O, /dev/null, http://127.0.0.1/api/health]
      interval: 15s
      timeout: 5s
      retries: 3
    restart: unless-stopped

  studio-a: *studio
  studio-b: *studio

  db:
    image: postgres:15
    environment:
      POSTGRES_USER: studio
      POSTGRES_DB: studio
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}
    volumes:
      - db-data:/var/lib/postgresql/data
    healthcheck:
      test: [CMD, pg_isready, -U, studio, -d, studio]
      interval: 5s
      timeout: 5s
      retries: 10
    restart: unless-stopped

  # The same commands the Dask cluster test starts: `dask scheduler`, `dask worker ADDRESS`.
  scheduler:
    image: locomotion-studio
    build: .
    command: [".venv/bin/dask", "scheduler", "--host", "0.0.0.0", "--port", "8786", "--no-dashboard"]
    healthcheck:
      test: [CMD, .venv/bin/python, -c, "import socket; socket.create_connection(('127.0.0.1', 8786), 3).close()"]
      interval: 10s
      timeout: 5s
      retries: 5
    restart: unless-stopped

  worker:
    image: locomotion-studio
    build: .
    # The workers import the studio's analyses: the same image, one thread per process.
    command: [".venv/bin/dask", "worker", "tcp://scheduler:8786", "--nthreads", "1", "--no-dashboard"]
    deploy:
      replicas: 2
    depends_on:
      scheduler: {condition: service_healthy}
    healthcheck:
      test: [CMD, .venv/bin/python, -c, "import sys, dask.distributed as d; c = d.Client('tcp://scheduler:8786', timeout=5); sys.exit(0 if c.scheduler_info()['workers'] else 1)"]
      interval: 30s
      timeout: 15s
      retries: 3
    restart: unless-stopped

volumes:
  db-data:
  studio-data:
