#!/usr/bin/env bash
# The emulated firmware tests: builds tests/firmware for the Cortex-M4F
# (thumbv7em-none-eabihf, QEMU mps2-an386) and the Cortex-M0
# (thumbv6m-none-eabi, QEMU microbit), runs its check mode on both boards,
# keeps what they print in tests/firmware/target/output/<board>.txt and
# runs the host test that compares it with host renders
# (`cargo test --test firmware`).
#
#   bash tests/firmware/run.sh            # check (about a minute)
#   bash tests/firmware/run.sh --measure  # also code size and instructions
#                                         # per pixel (a QEMU TCG plugin)
#   bash tests/firmware/run.sh --profile CASE KERNEL [mps2-an386|microbit]
#                                         # instructions per pixel by function
#
# Needs: qemu-system-arm, the two rustup targets, and for --measure gcc and
# binutils-arm-none-eabi (see the README's Firmware section).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
measure=false
profile=()
case "${1:-}" in
"") ;;
--measure) measure=true ;;
--profile)
    [ $# -ge 3 ] || {
        echo "usage: $0 --profile fig1|fig8|fig8-far|shadows scalar|simd [mps2-an386|microbit]" >&2
        exit 2
    }
    profile=("$2" "$3" "${4:-mps2-an386}")
    ;;
*)
    echo "usage: $0 [--measure | --profile CASE KERNEL [BOARD]]" >&2
    exit 2
    ;;
esac

for tool in qemu-system-arm timeout cargo; do
    command -v "$tool" >/dev/null || {
        echo "run.sh: $tool not found (apt-get install -y qemu-system-arm)" >&2
        exit 1
    }
done

host_target_dir=${CARGO_TARGET_DIR:-}
fw_target=${FIRMWARE_TARGET_DIR:-$here/target}
out=$here/target/output
mkdir -p "$out"

# board  rust-target  QEMU machine
boards=(
    "mps2-an386 thumbv7em-none-eabihf mps2-an386"
    "microbit thumbv6m-none-eabi microbit"
)

elf() { echo "$fw_target/$1/release/${2:-spherecast-firmware}"; }

qemu() { # machine elf [semihosting args...] -- [qemu options...]
    local machine=$1 file=$2
    shift 2
    local semi="enable=on,target=native"
    while [ $# -gt 0 ] && [ "$1" != -- ]; do
        semi="$semi,arg=$1"
        shift
    done
    [ $# -gt 0 ] && shift
    timeout 60 qemu-system-arm -M "$machine" -nographic \
        -semihosting-config "$semi" -kernel "$file" "$@"
}

for b in "${boards[@]}"; do
    read -r board target _ <<<"$b"
    echo "== build $target"
    (cd "$here" && CARGO_TARGET_DIR=$fw_target cargo build --release --quiet --target "$target")
done

if [ ${#profile[@]} -gt 0 ]; then
    read -r case kernel board <<<"${profile[*]}"
    target=thumbv7em-none-eabihf
    [ "$board" = microbit ] && target=thumbv6m-none-eabi
    f=$(elf "$target")
    lib=$here/target/plugin/libblocks.so
    mkdir -p "$(dirname "$lib")"
    gcc -shared -fPIC -O2 -Wall -Wextra -o "$lib" "$here/plugin/blocks.c"
    for n in 1 3; do
        qemu "$board" "$f" fw bench "$case" "$kernel" "$n" -- \
            -plugin "$lib,out=$out/blocks-$n.txt" -d plugin >/dev/null
    done
    echo "== $case, $kernel kernel, $board: instructions per pixel by function (3 frames minus 1)"
    # Symbols by address, then each block's count added to the function
    # that holds it, for the two runs; print the difference per pixel.
    arm-none-eabi-nm -n -S -C "$f" | awk '$3 ~ /^[tTwW]$/' >"$out/symbols.txt"
    awk -v pixels=$((2 * 240 * 240)) '
        FILENAME ~ /symbols/ { start[n] = strtonum_hex($1); end[n] = start[n] + strtonum_hex($2)
            name[n] = substr($0, index($0, $4)); n++; next }
        { a = strtonum_hex($1); lo = 0; hi = n - 1
          while (lo < hi) { mid = int((lo + hi + 1) / 2); if (start[mid] <= a) lo = mid; else hi = mid - 1 }
          key = (a >= start[lo] && a < end[lo]) ? name[lo] : "?"
          sign = FILENAME ~ /blocks-3/ ? 1 : -1
          cost[key] += sign * $2 * $3 }
        END { for (k in cost) if (cost[k] != 0) printf "%9.1f  %s\n", cost[k] / pixels, k }
        function strtonum_hex(h,   v, i, c) { v = 0; h = tolower(h)
            for (i = 1; i <= length(h); i++) { c = index("0123456789abcdef", substr(h, i, 1)) - 1; v = v * 16 + c }
            return v }
    ' "$out/symbols.txt" "$out/blocks-1.txt" "$out/blocks-3.txt" | sort -rn | head -12
    echo "== the same by source line (innermost inlined line of each block's start)"
    cat "$out/blocks-1.txt" "$out/blocks-3.txt" | cut -d' ' -f1 | sort -u >"$out/addresses.txt"
    sed 's/^/0x/' "$out/addresses.txt" | arm-none-eabi-addr2line -e "$f" |
        sed 's/ (discriminator.*//; s|.*/\([^/]*/[^/]*\)$|\1|' |
        paste -d' ' "$out/addresses.txt" - >"$out/lines.txt"
    awk -v pixels=$((2 * 240 * 240)) '
        FILENAME ~ /lines/ { line[$1] = $2; next }
        { cost[line[$1]] += (FILENAME ~ /blocks-3/ ? 1 : -1) * $2 * $3 }
        END { for (k in cost) if (cost[k] != 0) printf "%9.1f  %s\n", cost[k] / pixels, k }
    ' "$out/lines.txt" "$out/blocks-1.txt" "$out/blocks-3.txt" | sort -rn | head -16
    exit 0
fi

for b in "${boards[@]}"; do
    read -r board target machine <<<"$b"
    echo "== run on $machine"
    if ! qemu "$machine" "$(elf "$target")" >"$out/$board.txt"; then
        cat "$out/$board.txt"
        echo "run.sh: the firmware failed on $machine" >&2
        exit 1
    fi
    cat "$out/$board.txt"
    # The README's example program: one frame, streamed, then exit 0.
    qemu "$machine" "$(elf "$target" minimal)"
done

echo "== compare with the host"
(
    cd "$root"
    # The caller's target directory (or cargo's default), not the firmware's.
    if [ -n "$host_target_dir" ]; then export CARGO_TARGET_DIR=$host_target_dir; else unset CARGO_TARGET_DIR; fi
    cargo test --quiet -p spherecast-tests --test firmware
)

$measure || exit 0

echo "== code size (.text, opt-level s, LTO)"
for b in "${boards[@]}"; do
    read -r board target _ <<<"$b"
    f=$(elf "$target")
    text=$(arm-none-eabi-size -A "$f" | awk '$1 == ".text" { print $2 }')
    # The render path: everything of spherecast-core, glam, wide and libm
    # that was linked in (after LTO, by symbol name).
    kernel=0
    while read -r _ size kind name; do
        case "$kind:$name" in
        [tT]:*spherecast_core* | [tT]:*glam* | [tT]:*wide* | [tT]:*libm*) kernel=$((kernel + 16#$size)) ;;
        esac
    done < <(arm-none-eabi-nm --size-sort -S -C "$f")
    minimal=$(arm-none-eabi-size -A "$(elf "$target" minimal)" | awk '$1 == ".text" { print $2 }')
    echo "$board: firmware .text $text bytes (spherecast_core/glam/wide/libm symbols: $kernel);" \
        "minimal example (SIMD kernel only) .text $minimal bytes"
done

echo "== square roots on the M4F (expect vsqrt.f32; software f64 sqrt only in the per-frame set-up)"
m4f=$(elf thumbv7em-none-eabihf)
echo "vsqrt.f32 instructions: $(arm-none-eabi-objdump -d "$m4f" | grep -c 'vsqrt\.f32')"
echo "functions that call a software sqrt:"
arm-none-eabi-objdump -d -C "$m4f" |
    awk '/^[0-9a-f]+ <.*>:$/ { f = $2 } /\tbl\t.*sqrt/ { print "  " f, "calls", $NF }' | sort -u

echo "== instructions per pixel (frames 3 minus frames 1, over 2 x 240 x 240)"
plugin=$here/target/plugin/libinsn.so
mkdir -p "$(dirname "$plugin")"
gcc -shared -fPIC -O2 -Wall -Wextra -o "$plugin" "$here/plugin/insn.c"
count() { # machine elf case kernel frames
    qemu "$1" "$2" fw bench "$3" "$4" "$5" -- -plugin "$plugin" -d plugin 2>&1 >/dev/null |
        awk '$1 == "insns" { print $2 }'
}
echo "| scene | kernel | M4F (mps2-an386) | M0 (microbit) |"
echo "|---|---|---:|---:|"
for case in fig1 fig8 fig8-far shadows; do
    for kernel in scalar simd; do
        line="| $case | $kernel |"
        for b in "${boards[@]}"; do
            read -r board target machine <<<"$b"
            one=$(count "$machine" "$(elf "$target")" "$case" "$kernel" 1)
            three=$(count "$machine" "$(elf "$target")" "$case" "$kernel" 3)
            line="$line $(awk -v a="$one" -v b="$three" 'BEGIN { printf "%.1f", (b - a) / 2 / 57600 }') |"
        done
        echo "$line"
    done
done
