#!/usr/bin/env bash
# The binaries keep no command's state in .bss (src/cli/commands.h): drillhil run --rt's mlockall
# locks and faults in the whole of it, whatever the command uses (6.1 MB of every subcommand's
# configurations, dictionaries and buffers before; the --rt footprint was 10 MB). Each binary's
# .bss under 256 KiB; a failure names the largest objects. On the host, under 1 s.
. "$(dirname "$0")/host_test.sh"
LIMIT=$((256 * 1024))
for bin in drillhil drive-fw; do
    bss=$(size -A "$BUILD/$bin" | awk '$1 == ".bss" { print $2 }')
    check "$bin: .bss ${bss:-?} bytes < $LIMIT" "[ -n \"$bss\" ] && [ \"$bss\" -lt $LIMIT ]"
    if [ -z "$bss" ] || [ "$bss" -ge $LIMIT ]; then
        nm -S --size-sort -l "$BUILD/$bin" | awk '$3 ~ /^[bB]$/' | tail -n 5 | sed 's/^/    /'
    fi
done
[ "$fails" -eq 0 ] && echo "PASS .bss under $LIMIT bytes" || exit 1
