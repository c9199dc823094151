# Shared by the install tests: BUILD and SRC from the arguments, a temporary folder TMP (removed on
# exit), and expect TEXT FILE.
set -euo pipefail
BUILD=$(realpath "$1")
SRC=$(realpath "$2")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
expect() {
  grep -qF -- "$1" "$2" || { echo "FAIL: '$1' is not in $2:"; cat "$2"; exit 1; }
}
# the installed files alone: none of the variables that point a t4t at the source tree
unset T4T_SOURCE_DIR T4T_SHARED_DIR T4T_DATA_DIR T4T_BUILD_DIR
