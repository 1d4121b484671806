#!/usr/bin/env bash
# make install puts the programs, the catalog and the docs under DESTDIR/PREFIX, and an
# installed drillhil finds its catalog there from any working directory (a build-tree binary
# does not, and says which file it missed). With them libdrillhil.so, drillhil.h and drillhil.pc
# (a C program builds with `pkg-config --cflags --libs drillhil` and runs), and the Python package
# where /usr/bin/python3 finds it, with its library, catalog and pytest entry point beside it.
set -u
cd "$(dirname "$0")/../.."
header=$PWD/src/api/drillhil.h # the library's version, which drillhil.pc must carry
BUILD=${BUILD:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
make --no-print-directory install BUILD="$BUILD" PREFIX=/usr DESTDIR="$tmp/root" >"$tmp/install.log" 2>&1 ||
    fail "make install: $(tail -5 "$tmp/install.log")"
for f in usr/bin/drillhil usr/bin/drive-fw usr/bin/drillhil-vcan-run usr/share/drillhil/drillstring.dbc \
         usr/share/doc/drillhil/protocol.md; do
    [ -e "$tmp/root/$f" ] || fail "$f not installed"
done
mkdir "$tmp/elsewhere"
# three E2E-protected TD_CMD (torque 1 kN.m), as hilpeer packs them: accepted commands, so that
# the batch runs steps (an empty run is an error)
PYTHONPATH=tests/integration /usr/bin/python3 -c '
import hilpeer
for k in range(3):
    print("(0.%06d) vcan0 101#%s" % (k * 10000, hilpeer.td_cmd(k, 1, 1000.0).hex().upper()))
' > "$tmp/elsewhere/cmd.log" || fail "could not write the trace"
here=$PWD
cd "$tmp/elsewhere" || exit 1
"$tmp/root/usr/bin/drillhil" batch --preset field-2dof --set drive.source=trace --set drive.trace=cmd.log \
    --duration 0.01 > out.txt 2>&1 || fail "installed drillhil did not find its catalog: $(cat out.txt)"
"$here/$BUILD/drillhil" batch --preset field-2dof --set drive.source=trace --set drive.trace=cmd.log \
    --duration 0.01 > out.txt 2>&1 && fail "a build-tree drillhil found a catalog outside the tree"
grep -q "dbc/drillstring.dbc" out.txt || fail "the missing catalog is not named: $(cat out.txt)"
# the stock scenarios: installed, named by --list from anywhere, their {drive_fw} the installed drive-fw
for f in "$here"/tests/scenarios/*.ini; do
    [ -e "$tmp/root/usr/share/drillhil/scenarios/$(basename "$f")" ] || fail "scenario $(basename "$f") not installed"
done
(cd "$tmp/elsewhere" && "$tmp/root/usr/bin/drillhil" test --list) > "$tmp/list.txt" 2>&1 ||
    fail "installed drillhil test --list: $(cat "$tmp/list.txt")"
[ "$(grep -c "^[a-z-]* $tmp/root/usr/bin/../share/drillhil/scenarios/[a-z-]*\.ini\$" "$tmp/list.txt")" -eq \
    "$(ls "$here"/tests/scenarios/*.ini | wc -l)" ] || fail "--list does not name the installed scenarios: $(cat "$tmp/list.txt")"
[ "$(grep -c "^fault-[a-z-]* $tmp/root/usr/bin/../share/drillhil/scenarios/faults/[a-z-]*\.ini\$" "$tmp/list.txt")" -eq \
    "$(ls "$here"/tests/scenarios/faults/*.ini | wc -l)" ] || fail "--list does not name the installed fault scenarios: $(cat "$tmp/list.txt")"
(cd "$tmp/elsewhere" && "$tmp/root/usr/bin/drillhil" test --print-controller --dbc "$tmp/root/usr/share/drillhil/drillstring.dbc" \
    "$tmp/root/usr/share/drillhil/scenarios/wob-step.ini") > "$tmp/ctl.txt" 2>&1 || fail "--print-controller: $(cat "$tmp/ctl.txt")"
grep -q "^wob-step: $tmp/root/usr/bin/drive-fw --iface vcan0 .* --string well-b --pipe-od 0.1465 " "$tmp/ctl.txt" ||
    fail "the installed scenario's controller: $(cat "$tmp/ctl.txt")"
for f in usr/lib/libdrillhil.so usr/lib/libdrillhil.so.1 usr/include/drillhil.h usr/lib/pkgconfig/drillhil.pc \
         usr/lib/python3/dist-packages/drillhil/__init__.py usr/lib/python3/dist-packages/drillhil/pytest_plugin.py; do
    [ -e "$tmp/root/$f" ] || fail "$f not installed"
done
export PKG_CONFIG_PATH="$tmp/root/usr/lib/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$tmp/root"
libs=$(pkg-config --libs drillhil) || fail "pkg-config --libs drillhil failed"
case "$libs" in *-ldrillhil*) ;; *) fail "pkg-config --libs drillhil: '$libs'" ;; esac
cat > "$tmp/use.c" <<'C'
#include <stdio.h>
#include <drillhil.h>
int main(void)
{
    dh_plant *p;
    dh_diag d;
    if (dh_plant_create("seed-lab", NULL, 0, &p, &d) < 0 || dh_plant_step(p, 1.0, 0.0) < 0) {
        fprintf(stderr, "%s\n", d.message);
        return 1;
    }
    dh_outputs y;
    dh_plant_outputs(p, &y);
    printf("%s %.2f\n", dh_version(), y.t_s);
    dh_plant_free(p);
    return 0;
}
C
# shellcheck disable=SC2046
cc -std=c11 -o "$tmp/use" "$tmp/use.c" $(pkg-config --cflags --libs drillhil) 2>"$tmp/cc.log" ||
    fail "a program of drillhil.h does not build with pkg-config: $(cat "$tmp/cc.log")"
out=$(LD_LIBRARY_PATH="$tmp/root/usr/lib" "$tmp/use") || fail "the pkg-config program failed: $out"
api=$(for part in MAJOR MINOR PATCH; do sed -n "s/^#define DH_VERSION_$part //p" "$header"; done | paste -sd.)
[ "$out" = "$api 0.01" ] || fail "the pkg-config program printed '$out', not '$api 0.01' (the header's version)"
unset PKG_CONFIG_SYSROOT_DIR
(cd "$tmp/elsewhere" && PYTHONPATH="$tmp/root/usr/lib/python3/dist-packages" /usr/bin/python3 - "$tmp/root/usr" <<'PY'
import importlib.metadata, os, sys
import drillhil
from drillhil._lib import lib
prefix = os.path.realpath(sys.argv[1])
assert os.path.realpath(lib().path).startswith(prefix + "/lib/"), lib().path
assert os.path.realpath(drillhil.Catalog().path) == prefix + "/share/drillhil/drillstring.dbc"
assert lib().program("drillhil") == prefix + "/bin/drillhil", lib().program("drillhil")
eps = [e for e in importlib.metadata.entry_points(group="pytest11") if e.name == "drillhil"]
assert eps and eps[0].value == "drillhil.pytest_plugin", eps
print(drillhil.version(), drillhil.Plant("seed-lab").step()["t_s"])
PY
) >"$tmp/py.log" 2>&1 || fail "the installed Python package: $(cat "$tmp/py.log")"
echo "PASS install: programs, catalog, docs, libdrillhil.so with drillhil.h and drillhil.pc (pkg-config builds"
echo "     a program), the Python package with its library, catalog and pytest11 entry point, the stock"
echo "     scenarios (test --list names them, their {drive_fw} the installed drive-fw); catalog found"
