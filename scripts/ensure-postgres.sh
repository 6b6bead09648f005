#!/bin/sh
# The PostgreSQL tests start a throwaway cluster with Debian's server binaries (initdb, pg_ctl
# under /usr/lib/postgresql/<version>/bin). Install them when missing, as for Chromium.
set -e
for d in /usr/lib/postgresql/*/bin; do
    if [ -x "$d/initdb" ] && [ -x "$d/pg_ctl" ]; then
        exit 0
    fi
done
echo "Installing Debian's postgresql for the database tests..."
SUDO=""
if [ "$(id -u)" != "0" ]; then
    if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
        echo "error: postgresql is missing and installing it needs root (apt-get install postgresql)" >&2
        exit 1
    fi
fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends postgresql >/dev/null
# Debian's package starts a cluster of its own on port 5432; the tests need only the binaries.
ls /usr/lib/postgresql/*/bin/initdb >/dev/null
