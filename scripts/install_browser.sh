#!/bin/sh
# Install Debian's chromium for the browser tests (report, lineage view) when it is missing.
# The tests drive /usr/bin/chromium with playwright's executable_path; no browser is downloaded
# by playwright (never run `playwright install`). Needs root (apt-get); the Makefile's test
# set-up calls it. Set ONROAD_CHROMIUM to check another chromium binary instead.
set -eu
BROWSER="${ONROAD_CHROMIUM:-/usr/bin/chromium}"
if [ -x "$BROWSER" ]; then
    echo "chromium present: $BROWSER"
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "error: $BROWSER is missing and apt-get is not available; install chromium with your" >&2
    echo "system's package manager or set ONROAD_CHROMIUM=/path/to/chromium" >&2
    exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y chromium
/usr/bin/chromium --version
