#!/usr/bin/env bash
# Run pvbatch of Debian's `paraview` package headless, with ParaView's Python
# modules. Debian ships those in python3-paraview, which conflicts with
# python3-vtk9 (needed by libvtk9-dev), so the package is unpacked, not
# installed, into a private folder ($HRAD_PARAVIEW_PYTHON, default
# ~/.cache/hrad/paraview-python) and put on PYTHONPATH for pvbatch alone.
#
#   experiments/paraview/pvbatch.sh experiments/paraview/screenshots.py out/cornell
set -euo pipefail
dir="${HRAD_PARAVIEW_PYTHON:-${XDG_CACHE_HOME:-$HOME/.cache}/hrad/paraview-python}"
site="$dir/usr/lib/python3/dist-packages"
command -v pvbatch >/dev/null || { echo "pvbatch: install Debian's paraview package" >&2; exit 1; }
command -v xvfb-run >/dev/null || { echo "xvfb-run: install Debian's xvfb package" >&2; exit 1; }
if [[ ! -d "$site/paraview" ]]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  # The same version as the installed paraview package.
  version=$(dpkg-query -W -f='${Version}' paraview)
  (cd "$tmp" && apt-get download -q "python3-paraview=$version")
  mkdir -p "$dir"
  dpkg-deb -x "$tmp"/python3-paraview_*.deb "$dir"
fi
export PYTHONPATH="$site${PYTHONPATH:+:$PYTHONPATH}"
# A fresh Xvfb is sometimes not ready when pvbatch opens its window (it then
# aborts in vtkXOpenGLRenderWindow::CreateAWindow): try up to three times.
for attempt in 1 2 3; do
  status=0
  xvfb-run -a -s "-screen 0 1920x1080x24" pvbatch "$@" || status=$?
  if [[ $status -ne 134 ]]; then exit $status; fi
  echo "pvbatch.sh: pvbatch aborted (attempt $attempt of 3)" >&2
  sleep 2
done
exit $status
