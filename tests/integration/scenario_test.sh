# scenario_test.sh - sourced by the shell tests of `drillhil test` (not a test itself): bus_test.sh's
# set-up (set -u, the repository's root, BUILD and IFACE, a private $tmp, background processes in
# pids reaped at exit), T the command under test, and fail.
# shellcheck shell=bash disable=SC2034  # T and IFACE are the sourcing test's
. "$(dirname "${BASH_SOURCE[0]}")/bus_test.sh"
T="$BUILD/drillhil test"
fail() { echo "FAIL: $*"; exit 1; }
