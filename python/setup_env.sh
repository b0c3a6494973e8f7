#!/usr/bin/env bash
# Creates (once) the Python environment legible needs and prints its interpreter's path.
#
# - If LEGIBLE_PYTHON names an interpreter, that one is used as it is: nothing is installed.
# - Otherwise a virtual environment is built from python/requirements.txt in
#   $LEGIBLE_CACHE (default ${XDG_CACHE_HOME:-~/.cache}/legible)/env-<hash of requirements>.
#   The marker file .legible-complete is written last, so an interrupted install is never
#   taken for a finished one: without the marker the folder is removed and built again.
#   (Built in place, not renamed: pip's entry-point scripts hard-code the folder's path.) Progress goes to stderr; pip's output to a log file
#   whose path a failed install prints.
# Only the interpreter's path goes to stdout.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
requirements="$here/requirements.txt"

if [[ -n "${LEGIBLE_PYTHON:-}" ]]; then
  if [[ ! -x "$LEGIBLE_PYTHON" ]]; then
    echo "legible: LEGIBLE_PYTHON=$LEGIBLE_PYTHON is not an executable interpreter" >&2
    exit 1
  fi
  echo "$LEGIBLE_PYTHON"
  exit 0
fi

base_python="${LEGIBLE_BASE_PYTHON:-$(command -v python3)}"
hash="$(sha256sum "$requirements" | cut -c1-12)"
cache="${LEGIBLE_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/legible}"
env_dir="$cache/env-$hash"

if [[ -f "$env_dir/.legible-complete" ]]; then
  echo "$env_dir/bin/python"
  exit 0
fi

mkdir -p "$cache"
# One installer at a time: a second caller waits here, then finds the finished environment.
exec 9>"$cache/env-$hash.lock"
flock 9
if [[ -f "$env_dir/.legible-complete" ]]; then
  echo "$env_dir/bin/python"
  exit 0
fi
log="$cache/env-$hash.log"
rm -rf "$env_dir"
echo "legible: creating the Python environment (drake, mujoco, torch; about 6 GB, a few minutes) in $env_dir" >&2
echo "legible: pip's log is $log" >&2
{
  "$base_python" -m venv "$env_dir" &&
  "$env_dir/bin/python" -m pip install --upgrade pip &&
  "$env_dir/bin/python" -m pip install -r "$requirements"
} >"$log" 2>&1 || {
  echo "legible: installing the Python environment failed; see $log" >&2
  rm -rf "$env_dir"
  exit 1
}
touch "$env_dir/.legible-complete"
echo "legible: Python environment ready" >&2
echo "$env_dir/bin/python"
