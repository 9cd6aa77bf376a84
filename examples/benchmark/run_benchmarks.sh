#!/usr/bin/env bash
# One command for all benchmarks (see examples/benchmark/README.md):
#   examples/benchmark/run_benchmarks.sh [--quick] [--datasets=a,b] [--methods=...]
#       [--repetitions=N] [--monte_carlo=N] [--sim=default|full|none] [--out=DIR]
#       [--build=DIR] [--no_stock_ceres] [--install_deps]
# Needs the tools built (cmake --build build), /usr/bin/python3, and for the
# figures matplotlib (Debian: apt-get install python3-numpy python3-matplotlib;
# --install_deps runs that apt-get when they are missing). Building the stock
# Ceres examples needs network access to deb.debian.org and dpkg-dev.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PYTHON=${PYTHON:-/usr/bin/python3}
[[ -x "$PYTHON" ]] || PYTHON=python3

ARGS=()
INSTALL=0
for a in "$@"; do
  if [[ "$a" == "--install_deps" ]]; then INSTALL=1; else ARGS+=("$a"); fi
done
if ! "$PYTHON" -c 'import matplotlib' 2>/dev/null; then
  if [[ $INSTALL == 1 ]]; then
    apt-get install -y python3-numpy python3-matplotlib
    PYTHON=/usr/bin/python3
  else
    echo "NOTE: matplotlib missing for $PYTHON: figures are skipped." \
         "Install with: apt-get install python3-numpy python3-matplotlib" \
         "(or pass --install_deps)" >&2
  fi
fi
exec "$PYTHON" "$HERE/run_benchmarks.py" "${ARGS[@]}"
