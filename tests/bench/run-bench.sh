#!/usr/bin/env bash
# make bench: the HIL figures, each against a peer or the machine's floor measured in the same run
# (docs/performance.md). BUILD selects the build dir. The raw outputs stay in $BUILD/bench/last/.
# The bus half runs in one vcan0 guest (tests/bench/bench_guest.sh) started first, in the
# background: its first minute (the footprint run) overlaps the plant benches here, which use
# CPU time; its timing and response runs wait until those are done. Targets are reported, not
# enforced: the exit status is 0 unless a measurement could not be made at all.
set -u
cd "$(dirname "$0")/../.."
BUILD=$(cd "${BUILD:-build}" && pwd)
export BUILD
out=$BUILD/bench/last
rm -rf "$out" && mkdir -p "$out"
bin=$BUILD/bench/bench_plant
t0=$SECONDS

# The packages only some figures need: a missing one makes its keys n/a, said here and before the
# final line (report.py prints OUTDIR/missing.txt on stderr), never a failed bench.
need() { # COMMAND PACKAGE TARGET KEYS
    command -v "$1" > /dev/null ||
        echo "bench: $1 not found (Debian package $2: make $3): $4 n/a" | tee -a "$out/missing.txt" >&2
}
need cyclictest rt-tests bench-deps "loop_p99_ratio, loop1ms_p99_ratio"
need octave-cli octave bench-deps "octave_ratio"
need strace strace deps "calls_per_cmd, calls_per_period"
echo "# $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) CPUs," \
    "load average $(cut -d' ' -f1-3 /proc/loadavg), $(uname -r)"
tests/harness/vcan-run --timeout 900 tests/bench/bench_guest.sh "$out" > "$out/guest.log" 2>&1 &
guest=$!

taskset -c 0 true 2>/dev/null && pin="taskset -c 0" || pin=""
echo "# physics throughput, one core; each line the median of 5 runs (bench_plant.c):"
{
    $pin "$bin" seed-lab 50000                        # 5e6 RK4 steps at h = 0.01 s
    $pin "$bin" field-2dof 5000                       # 5e6 RK4 steps at 1 ms, bit slipping at 47 rad/s (Stribeck exp())
    $pin "$bin" field-2dof 5000 drive.source=torque drive.torque=13000  # bit slipping at 11 rad/s
    $pin "$bin" field-2dof 5000 drive.source=torque drive.torque=1000   # 1 kN.m < T_s: bit stuck
    $pin "$bin" field-lumped 60                       # 100 segments, RK4, 1 ms
    $pin "$bin" field-wave 150 sim.dt=0.0009 plant.n_cells=1000   # about 1000 cells, one internal step per dt
    $pin "$bin" field-wave 150                        # the preset: 1 ms, 896 cells
} | tee "$out/plant.txt"
# a 10 km string (9770 m pipe + 230 m BHA) at about 1 m cells, 1 ms: the model fits 10761 cells, 3 steps
$pin "$bin" field-wave 10 plant.pipe_length=9770 plant.n_cells=10000 | tee "$out/wave10k.txt"
echo "# the seed2dof scheme in NumPy (seed2dof_np.py):"
$pin /usr/bin/python3 tests/bench/seed2dof_np.py 20000 | tee "$out/numpy.txt"
echo "# lumped converges to wave (docs/model.md):"
"$BUILD/bench/lumped_convergence"
echo "# batch end to end (CSV to /dev/null), 120 s of field-wave:"
/usr/bin/time -f "%e s wall" "$BUILD/drillhil" batch --preset field-wave --csv /dev/null
echo "# bus load of the default catalog (bus_load.py, canmatrix):"
/usr/bin/python3 tests/bench/bus_load.py dbc/drillstring.dbc 500000 2>/dev/null | tee "$out/busload.txt"
echo "# one system call on the host (syscall_cost.c; the guest's is in guest.txt):"
"$BUILD/bench/syscall_cost" | tee "$out/syscall_host.txt"
touch "$out/host-done"

echo "# waiting for the vcan0 guest (loop timing, response, footprint)..."
wait "$guest"
grc=$?
[ $grc -eq 0 ] || { echo "bench: the guest failed (exit $grc):"; tail -n 20 "$out/guest.log"; }
# after the guest, as decode: beside the guest's footprint runs drillhil's batch took 0.33 s of CPU
# against 0.24 s alone, Octave 7680 steps/s against 7885 (octave_ratio 947 against 1268)
echo "# seed-lab whole process against the seed's scheme in GNU Octave (octave_bench.sh):"
tests/bench/octave_bench.sh | tee "$out/octave.txt"
if [ -x tests/bench/decode_bench.sh ]; then
    echo "# trace decoding (decode_bench.sh):"
    tests/bench/decode_bench.sh | tee "$out/decode.txt"
fi
echo "# make bench took $((SECONDS - t0)) s after the build"
/usr/bin/python3 tests/bench/report.py "$out"
