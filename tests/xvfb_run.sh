#!/bin/sh
# Runs a command on a private virtual X display (Xvfb), for the viewer's window tests.
# Exits 77 (CTest SKIP_RETURN_CODE) when xvfb-run is not installed (scripts/setup.sh
# installs it). -noreset keeps the server up between the windows one test program opens.
if ! command -v xvfb-run >/dev/null 2>&1; then
  echo "xvfb-run not found: skipping a test that needs a display (install xvfb)"
  exit 77
fi
exec xvfb-run -a -s "-screen 0 1600x1200x24 -noreset" "$@"
