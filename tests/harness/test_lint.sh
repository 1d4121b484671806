#!/usr/bin/env bash
# `make lint` is a gate: a clang-tidy finding, a cppcheck finding and a file that
# .clang-format would change each make it fail, `make format` fixes the last, and the
# tree itself lints clean (exit 0, no diagnostic in the output).
# Runs on the host (no vcan0 needed); the whole-tree run takes about 35 s on 2 cores.
set -u
cd "$(dirname "$0")/../.."
# the inner makes below are this test's own: a parent `make -jN test` must not hand them its
# jobserver (make then warns "jobserver unavailable", which the clean-tree check takes as a finding)
unset MAKEFLAGS MFLAGS MAKELEVEL
BUILD=${BUILD:-build}
fails=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fails=$((fails + 1)); fi; }
finding='(warning|error):'

# probes live under the tree so that clang-tidy finds .clang-tidy
probe=$BUILD/lint-probe
rm -rf "$probe"
mkdir -p "$probe/tidy" "$probe/cppcheck" "$probe/clean" "$probe/format"
trap 'rm -rf "$probe"' EXIT
# each probe is formatted as .clang-format wants, but for the format probe
printf 'int lint_probe(int count);\nint lint_probe(int n)\n{\n    return n;\n}\n' > "$probe/tidy/p.c"
printf 'int lint_probe(int n);\nint lint_probe(int n)\n{\n    int a[4] = {0};\n    return a[4] + n;\n}\n' \
    > "$probe/cppcheck/p.c"
printf 'int lint_probe(int n);\nint lint_probe(int n)\n{\n    return n + 1;\n}\n' > "$probe/clean/p.c"
printf 'int lint_probe(int n);\nint lint_probe(int n) {\n  return n+1;\n}\n' > "$probe/format/p.c"

# 1. a clang-tidy finding (declaration/definition parameter names differ) fails lint
out=$(make --no-print-directory lint BUILD="$BUILD" LINT_TEST_SRC= LINT_SRC="$probe/tidy/p.c" LINT_DIRS="$probe/clean" \
    FORMAT_SRC="$probe/tidy/p.c" 2>&1)
rc=$?
check "clang-tidy finding fails lint (exit $rc)" '[ $rc -ne 0 ]'
check "clang-tidy finding is shown" 'grep -q "readability-inconsistent-declaration-parameter-name" <<<"$out"'

# 2. a cppcheck finding (out-of-bounds index) fails lint
out=$(make --no-print-directory lint BUILD="$BUILD" LINT_TEST_SRC= LINT_SRC="$probe/clean/p.c" LINT_DIRS="$probe/cppcheck" \
    FORMAT_SRC="$probe/cppcheck/p.c" 2>&1)
rc=$?
check "cppcheck finding fails lint (exit $rc)" '[ $rc -ne 0 ]'
check "cppcheck finding is shown" 'grep -q "arrayIndexOutOfBounds" <<<"$out"'

# 3. a file that is not formatted as .clang-format says fails lint, and `make format` fixes it
fmt_lint() {
    make --no-print-directory lint BUILD="$BUILD" LINT_TEST_SRC= LINT_SRC="$probe/clean/p.c" LINT_DIRS="$probe/clean" \
        FORMAT_SRC="$probe/format/p.c" 2>&1
}
out=$(fmt_lint)
rc=$?
check "unformatted file fails lint (exit $rc)" '[ $rc -ne 0 ]'
check "format finding is shown" 'grep -q "clang-format-violations" <<<"$out"'
make --no-print-directory format FORMAT_SRC="$probe/format/p.c" >/dev/null 2>&1
check "make format writes the style" 'cmp -s "$probe/format/p.c" "$probe/clean/p.c"'
out=$(fmt_lint)
rc=$?
check "formatted file passes lint (exit $rc)" '[ $rc -eq 0 ]'

# 4. a clean file passes: the probes above fail for their finding, not for the set-up
out=$(make --no-print-directory lint BUILD="$BUILD" LINT_TEST_SRC= LINT_SRC="$probe/clean/p.c" LINT_DIRS="$probe/clean" \
    FORMAT_SRC="$probe/clean/p.c" 2>&1)
rc=$?
check "clean probe passes lint (exit $rc)" '[ $rc -eq 0 ]'

# 5. the tree: exit 0 and not one diagnostic
start=$SECONDS
out=$(make --no-print-directory lint BUILD="$BUILD" 2>&1)
rc=$?
echo "$out" | grep -E "$finding" | sed 's/^/    /'
check "make lint over the tree exits 0 (exit $rc, $((SECONDS - start))s)" '[ $rc -eq 0 ]'
check "make lint over the tree reports nothing" '! grep -Eq "$finding" <<<"$out"'

[ $fails -eq 0 ]
