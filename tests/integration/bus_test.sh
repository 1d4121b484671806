# bus_test.sh - sourced by the shell bus tests (set -u): from the
# repository's root, BUILD and IFACE set, a private $tmp, and every background process
# whose PID is added to pids killed and reaped at exit (a failing test leaves nothing
# running in the guest for the next one).
set -u
cd "$(dirname "$0")/../.." || exit 1
BUILD=${BUILD:-build}
IFACE=${DRILLHIL_IFACE:-vcan0}
tmp=$(mktemp -d)
pids=()
bus_test_cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
    wait 2>/dev/null
    rm -rf "$tmp"
}
trap bus_test_cleanup EXIT
