#!/usr/bin/env bash
# Robust-SLAM benchmark of issue #11 (see examples/benchmark/README.md,
# "Robust benchmark"):
#   examples/benchmark/run_robust_benchmark.sh [--quick|--full] [--out=DIR]
#       [--seeds=0,1,2] [--build=DIR] [--venv=DIR] [--no_venv]
#       [other run_robust_benchmark.py flags]
# Needs the tools built (cmake --build build). Makes a Python venv in
# BUILD/robust_venv (or --venv=DIR) and pip-installs gtsam 4.3 (the GNC peer,
# for comparison only), numpy and matplotlib there, once; --no_venv uses
# /usr/bin/python3 as it is (no network; GTSAM GNC and the figure are skipped
# when their modules are missing, and the output says so).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
BUILD="$REPO/build"
ARGS=()
VENV=1
ENV_DIR=
for a in "$@"; do
  case "$a" in
    --no_venv) VENV=0 ;;
    --venv=*) ENV_DIR=${a#--venv=} ;;
    --build=*) BUILD=${a#--build=}; ARGS+=("$a") ;;
    *) ARGS+=("$a") ;;
  esac
done
PYTHON=/usr/bin/python3
[[ -x "$PYTHON" ]] || PYTHON=python3
if [[ $VENV == 1 ]]; then
  ENV_DIR=${ENV_DIR:-"$BUILD/robust_venv"}
  if [[ ! -x "$ENV_DIR/bin/python" ]]; then
    echo "creating $ENV_DIR" >&2
    "$PYTHON" -m venv "$ENV_DIR" || python3 -m venv "$ENV_DIR"
  fi
  if ! "$ENV_DIR/bin/python" -c 'import gtsam, numpy, matplotlib' 2>/dev/null; then
    echo "pip install gtsam 4.3, numpy, matplotlib into $ENV_DIR" >&2
    "$ENV_DIR/bin/pip" install --quiet "gtsam>=4.3,<4.4" numpy matplotlib ||
      echo "NOTE: pip install failed (offline?): GTSAM GNC and/or the figure" \
           "will be skipped" >&2
  fi
  PYTHON="$ENV_DIR/bin/python"
fi
exec "$PYTHON" "$HERE/run_robust_benchmark.py" "${ARGS[@]}"
