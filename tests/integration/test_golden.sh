#!/usr/bin/env bash
# Golden answers: "same bits" checked by the suite, not by hand. The sha256 of each preset's
# 10 s batch CSV and of the lockstep demo trace (candump -L, 120 s, emulator vs drive-fw) of each
# law must equal the committed ones in tests/data/golden/*.sha256.
#
# A change that is meant to change the numbers regenerates them on purpose:
#     GOLDEN_UPDATE=1 tests/harness/vcan-run tests/integration/test_golden.sh
# and says why in its commit message.
set -u
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
golden=tests/data/golden
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for p in seed-lab field-2dof field-lumped field-wave; do
    "$BUILD/drillhil" batch --preset "$p" --duration 10 --csv "$tmp/batch-$p-10s.csv" 2>/dev/null ||
        { echo "FAIL: batch --preset $p"; exit 1; }
done
OUT=$tmp BUILD=$BUILD DEMO_CLOCK=lockstep DEMO_DURATION=120 DEMO_LAWS="pi softtorque ztorque" \
    firmware-sim/demo/demo-laws.sh || { echo "FAIL: demo runs failed"; exit 1; }
for l in pi softtorque ztorque; do
    mv "$tmp/trace-$l.log" "$tmp/demo-$l-120s.log"
done

if [ "${GOLDEN_UPDATE:-0}" = 1 ]; then
    (cd "$tmp" && sha256sum batch-*-10s.csv) >"$golden/batch.sha256"
    (cd "$tmp" && sha256sum demo-*-120s.log) >"$golden/demo.sha256"
    echo "golden: updated $golden/batch.sha256 and $golden/demo.sha256"
    exit 0
fi
status=0
for f in "$golden"/batch.sha256 "$golden"/demo.sha256; do
    (cd "$tmp" && sha256sum --quiet -c "$OLDPWD/$f") || { echo "FAIL: output differs from $f"; status=1; }
done
[ $status -eq 0 ] && echo "PASS golden: 4 batch CSVs and 3 demo traces bit-identical to $golden"
exit $status
