#!/usr/bin/env bash
# The emulated firmware tests: builds tests/firmware for the Cortex-M4F
# (thumbv7em-none-eabihf, QEMU mps2-an386), the Cortex-M33
# (thumbv8m.main-none-eabihf, QEMU mps2-an505) and the Cortex-M0
# (thumbv6m-none-eabi, QEMU microbit), runs its check program and the
# minimal program on the three boards, keeps what they print in
# tests/firmware/target/output/<machine>.txt and <machine>-minimal.txt, and
# runs the host test that compares it with host renders
# (`cargo test --test firmware -- --include-ignored`: the comparisons are
# ignored by a plain `cargo test`, which has no board output).
#
#   bash tests/firmware/run.sh            # check (about a minute)
#   bash tests/firmware/run.sh --measure  # also code size, instructions and
#                                         # estimated cycles per pixel (a
#                                         # QEMU TCG plugin; README.md here)
#   bash tests/firmware/run.sh --profile CASE KERNEL [mps2-an386|mps2-an505|microbit [grey|rgb565]]
#                                         # instructions per pixel by function
#                                         # (PROFILE_LINES=N: N source lines, not 16)
#   bash tests/firmware/run.sh --count CASE KERNEL [m4f|m33|m0 [grey|rgb565]]
#                                         # one line of the --measure summary
#   bash tests/firmware/run.sh --check-plugin
#                                         # the plugin's instruction classes
#                                         # against objdump (needs python3)
#
# Needs: qemu-system-arm, the three rustup targets, and for --measure gcc
# and binutils-arm-none-eabi (.ci/run installs them).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
measure=false
check_plugin=false
profile=()
count=()
case "${1:-}" in
"") ;;
--measure) measure=true ;;
--check-plugin) check_plugin=true ;;
--profile)
    [ $# -ge 3 ] || {
        echo "usage: $0 --profile fig1|fig8|fig8-far|shadows scalar|binned|simd|auto [mps2-an386|mps2-an505|microbit [grey|rgb565]]" >&2
        exit 2
    }
    profile=("$2" "$3" "${4:-mps2-an386}" "${5:-grey}")
    ;;
--count)
    [ $# -ge 3 ] || {
        echo "usage: $0 --count fig1|fig8|fig8-far|shadows scalar|binned|simd|auto [m4f|m33|m0 [grey|rgb565]]" >&2
        exit 2
    }
    count=("$2" "$3" "${4:-m4f}" "${5:-grey}")
    ;;
*)
    echo "usage: $0 [--measure | --check-plugin | --profile CASE KERNEL [BOARD [COLOUR]] | --count CASE KERNEL [BOARD [COLOUR]]]" >&2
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

# short name (in the summary lines)  QEMU machine  rust target
boards=(
    "m4f mps2-an386 thumbv7em-none-eabihf"
    "m33 mps2-an505 thumbv8m.main-none-eabihf"
    "m0 microbit thumbv6m-none-eabi"
)

# The ELF of program $2 (default: the checks) for target $1; the minimal
# program is built with its own size-first profile.
elf() {
    local program=${2:-spherecast-firmware}
    local profile=release
    [ "$program" = minimal ] && profile=minimal
    echo "$fw_target/$1/$profile/$program"
}

qemu() { # machine elf [semihosting args...] -- [qemu options...]
    local machine=$1 file=$2
    shift 2
    local semi="enable=on,target=native"
    while [ $# -gt 0 ] && [ "$1" != -- ]; do
        semi="$semi,arg=$1"
        shift
    done
    [ $# -gt 0 ] && shift
    timeout 120 qemu-system-arm -M "$machine" -nographic \
        -semihosting-config "$semi" -kernel "$file" "$@"
}

for b in "${boards[@]}"; do
    read -r _ _ target <<<"$b"
    echo "== build $target"
    (
        cd "$here"
        export CARGO_TARGET_DIR=$fw_target
        cargo build --release --quiet --target "$target" --bin spherecast-firmware --bin bench
        cargo build --profile minimal --quiet --target "$target" --bin minimal
    )
done

pixels=$((240 * 240))
# The cost tables (tests/firmware/README.md says where each number comes
# from): the plugin's counts in, "instr low high" per pixel out.
cost() { # table (m4 or m0) < plugin output
    awk -v table="$1" -v pixels="$pixels" '
        NF == 2 { c[$1] = $2 }
        END {
            if (table == "m4") {
                # Cortex-M4 TRM (3.3.1 and the FPU chapter), no wait states.
                # low: neighbouring single loads/stores pipeline (1 each after
                # the first), refill P = 1, IT folded, divide 2.
                # high: no load/store pipelining, P = 3, IT 1 cycle, divide 12.
                base = 2 * (c["load"] + c["store"] + c["vldr"] + c["vstr"]) \
                    + c["ldm"] + c["ldm_regs"] + c["stm"] + c["stm_regs"] \
                    + c["vldm"] + c["vldm_regs"] + c["vstm"] + c["vstm_regs"] \
                    + c["fp"] + 3 * c["fmac"] + 14 * c["fsqrtdiv"] \
                    + c["mov"] + c["alu"] + c["mul"] + 2 * c["mac"] + c["other"] \
                    + c["br_not_taken"] + c["br_taken"] + 2 * c["tbb"]
                low = base - c["ls_follow"] + 2 * c["div"] \
                    + 1 * (c["br_taken"] + c["tbb"] + c["ldpc_taken"])
                high = base + c["it"] + 12 * c["div"] \
                    + 3 * (c["br_taken"] + c["tbb"] + c["ldpc_taken"])
            } else {
                # Cortex-M0 TRM (ARMv6-M, 3.3): loads and stores 2, no
                # pipelining; LDM/STM/PUSH/POP 1+N; taken branch 3 (BL 4,
                # BX and BLX 3);
                # POP {pc} 4+N; no wait states. low: the single-cycle
                # multiplier; high: the 32-cycle one (a build option).
                base = 2 * (c["load"] + c["store"]) \
                    + c["ldm"] + c["ldm_regs"] + c["stm"] + c["stm_regs"] \
                    + c["mov"] + c["alu"] + c["other"] + c["it"] \
                    + c["fp"] + c["fmac"] + c["fsqrtdiv"] + c["vldr"] + c["vstr"] \
                    + c["vldm"] + c["vstm"] + c["mac"] + c["div"] \
                    + c["br_not_taken"] + 3 * c["br_taken"] + c["calls"] \
                    + 3 * c["ldpc_taken"] + 4 * c["tbb"]
                low = base + c["mul"]
                high = base + 32 * c["mul"]
            }
            printf "%.1f %.0f %.0f", c["insns"] / pixels, low / pixels, high / pixels
            # Per pixel, for the detail table.
            printf " %.1f %.1f %.1f %.1f %.2f %.1f %.1f %.1f\n", \
                (c["load"] + c["store"] + c["vldr"] + c["vstr"]) / pixels, \
                (c["ldm_regs"] + c["stm_regs"] + c["vldm_regs"] + c["vstm_regs"]) / pixels, \
                c["fp"] / pixels, c["fmac"] / pixels, c["fsqrtdiv"] / pixels, \
                c["br_taken"] / pixels, c["br_not_taken"] / pixels, c["it"] / pixels
        }'
}
marker() { # elf symbol: its address, from the symbol table
    arm-none-eabi-nm "$1" | awk -v s="$2" '$3 == s { print "0x" $1 }'
}

if $check_plugin; then
    # Every instruction the measured renders execute, as the plugin
    # classifies it, against objdump's mnemonics.
    plugin=$here/target/plugin/libcycles.so
    mkdir -p "$(dirname "$plugin")" "$out/decoder"
    gcc -shared -fPIC -O2 -Wall -Wextra -o "$plugin" "$here/plugin/cycles.c"
    status=0
    for b in "${boards[@]}"; do
        read -r board machine target <<<"$b"
        f=$(elf "$target" bench)
        dumps=()
        for case in fig8 shadows; do
            for kernel in scalar simd auto; do
                d=$out/decoder/$board-$case-$kernel.txt
                qemu "$machine" "$f" fw bench "$case" "$kernel" grey 1 -- \
                    -plugin "$plugin,dump=$d" -d plugin >/dev/null 2>&1
                dumps+=("$d")
            done
        done
        arm-none-eabi-objdump -d "$f" >"$out/decoder/$board.dis"
        echo "== $board"
        python3 "$here/plugin/check_decoder.py" "$out/decoder/$board.dis" "${dumps[@]}" || status=1
    done
    exit $status
fi

if [ ${#profile[@]} -gt 0 ]; then
    read -r case kernel board colour <<<"${profile[*]}"
    target=
    for b in "${boards[@]}"; do
        read -r _ machine t <<<"$b"
        [ "$machine" = "$board" ] && target=$t
    done
    [ -n "$target" ] || {
        echo "run.sh: no board $board" >&2
        exit 2
    }
    f=$(elf "$target" bench)
    lib=$here/target/plugin/libblocks.so
    mkdir -p "$(dirname "$lib")"
    gcc -shared -fPIC -O2 -Wall -Wextra -o "$lib" "$here/plugin/blocks.c"
    for n in 1 3; do
        qemu "$board" "$f" fw bench "$case" "$kernel" "$colour" "$n" -- \
            -plugin "$lib,out=$out/blocks-$n.txt" -d plugin >/dev/null
    done
    echo "== $case, $kernel kernel, $colour, $board: instructions per pixel by function (3 frames minus 1)"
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
    ' "$out/lines.txt" "$out/blocks-1.txt" "$out/blocks-3.txt" | sort -rn | head -${PROFILE_LINES:-16}
    exit 0
fi

if [ ${#count[@]} -gt 0 ]; then
    # One case of the --measure table, as its summary line: what a change
    # does to one figure, in seconds instead of the whole table's minutes.
    read -r case kernel board colour <<<"${count[*]}"
    plugin=$here/target/plugin/libcycles.so
    mkdir -p "$(dirname "$plugin")"
    gcc -shared -fPIC -O2 -Wall -Wextra -o "$plugin" "$here/plugin/cycles.c"
    for b in "${boards[@]}"; do
        read -r name machine target <<<"$b"
        [ "$name" = "$board" ] || continue
        f=$(elf "$target" bench)
        table=m4
        [ "$board" = m0 ] && table=m0
        qemu "$machine" "$f" fw bench "$case" "$kernel" "$colour" 1 -- \
            -plugin "$plugin,start=$(marker "$f" spherecast_measure_start),stop=$(marker "$f" spherecast_measure_stop)" \
            -d plugin >"$out/bench.txt" 2>"$out/bench-counts.txt"
        grep -q '^result=ok' "$out/bench.txt" || {
            cat "$out/bench.txt"
            exit 1
        }
        read -r instr low high _ < <(cost "$table" <"$out/bench-counts.txt")
        echo "$board $case $colour $kernel: $instr instr/px, $low-$high cycles/px"
        exit 0
    done
    echo "run.sh: no board $board (m4f, m33, m0)" >&2
    exit 2
fi

for b in "${boards[@]}"; do
    read -r _ machine target <<<"$b"
    echo "== run on $machine"
    # No output of an earlier run may survive a failed one.
    rm -f "$out/$machine.txt" "$out/$machine-minimal.txt"
    if ! qemu "$machine" "$(elf "$target")" >"$out/$machine.txt.part"; then
        cat "$out/$machine.txt.part"
        echo "run.sh: the firmware failed on $machine" >&2
        exit 1
    fi
    mv "$out/$machine.txt.part" "$out/$machine.txt"
    grep -v '^diff ' "$out/$machine.txt" || true
    # The minimal program: one frame, streamed, then exit 0.
    if ! qemu "$machine" "$(elf "$target" minimal)" >"$out/$machine-minimal.txt.part"; then
        cat "$out/$machine-minimal.txt.part"
        echo "run.sh: the minimal firmware failed on $machine" >&2
        exit 1
    fi
    mv "$out/$machine-minimal.txt.part" "$out/$machine-minimal.txt"
    cat "$out/$machine-minimal.txt"
done

echo "== compare with the host"
(
    cd "$root"
    # The caller's target directory (or cargo's default), not the firmware's.
    if [ -n "$host_target_dir" ]; then export CARGO_TARGET_DIR=$host_target_dir; else unset CARGO_TARGET_DIR; fi
    # The comparisons are #[ignore]d without board output; here there is.
    cargo test --quiet -p spherecast-tests --test firmware -- --include-ignored
)

$measure || exit 0

# Sizes: the sum of the sizes of the function symbols matching an
# extended regular expression ($2) in ELF $1, by arm-none-eabi-nm.
symbols_size() {
    local total=0 _a size kind name
    while read -r _a size kind name; do
        case "$kind" in
        [tTwW]) [[ "$name" =~ $2 ]] && total=$((total + 16#$size)) ;;
        esac
    done < <(arm-none-eabi-nm --size-sort -S -C "$1")
    echo "$total"
}
text_size() { arm-none-eabi-size -A "$1" | awk '$1 == ".text" { print $2 }'; }
thousands() { echo "$1" | sed -e ':a' -e 's/\B[0-9]\{3\}\>/,&/' -e 'ta'; }

echo "== code size (.text; checks and bench: opt-level 2, LTO; minimal: opt-level z, LTO)"
minimal_lines=()
for b in "${boards[@]}"; do
    read -r board _ target <<<"$b"
    f=$(elf "$target")
    # The render path: everything of spherecast-core, glam, wide and libm
    # that was linked in (after LTO, by symbol name).
    kernel=$(symbols_size "$f" 'spherecast_core|glam|wide|libm')
    m=$(elf "$target" minimal)
    minimal=$(text_size "$m")
    sort=$(symbols_size "$m" 'core::slice::sort')
    echo "$board: checks .text $(text_size "$f") bytes (spherecast_core/glam/wide/libm symbols: $kernel);" \
        "bench .text $(text_size "$(elf "$target" bench)"); minimal .text $minimal," \
        "of which core::slice::sort $sort (the bins' sort_unstable and select_nth_unstable)"
    minimal_lines+=("$board minimal: $(thousands "$minimal") bytes .text")
done
limit=$((32 * 1024))
m4f_minimal=$(text_size "$(elf thumbv7em-none-eabihf minimal)")
if [ "$m4f_minimal" -le "$limit" ]; then
    echo "m4f minimal is within the 32 KiB target"
else
    echo "m4f minimal is $((m4f_minimal - limit)) bytes over the 32 KiB target (core::slice::sort: see tests/firmware/README.md)"
fi

echo "== square roots on the hard-float boards (expect vsqrt.f32; software f64 sqrt only in the per-frame set-up)"
for target in thumbv7em-none-eabihf thumbv8m.main-none-eabihf; do
    for program in spherecast-firmware bench; do
        f=$(elf "$target" "$program")
        n=$(arm-none-eabi-objdump -d "$f" | grep -c 'vsqrt\.f32' || true)
        echo "$target $program: $n vsqrt.f32 instructions; functions that call a software sqrt:"
        arm-none-eabi-objdump -d -C "$f" |
            awk '/^[0-9a-f]+ <.*>:$/ { f = $2 } /\tbl\t.*sqrt/ { print "  " f, "calls", $NF }' | sort -u
        [ "$n" -gt 0 ] || {
            echo "run.sh: no vsqrt.f32 in the $target build of $program: the hardware square root is not in use" >&2
            exit 1
        }
    done
done

echo "== instructions and estimated cycles per pixel (what runs between the bench's markers, 1 frame)"
plugin=$here/target/plugin/libcycles.so
mkdir -p "$(dirname "$plugin")"
gcc -shared -fPIC -O2 -Wall -Wextra -o "$plugin" "$here/plugin/cycles.c"
# Pixel formats measured: 8-bit grey rows and RGB565 display words (of
# the same scenes; src/bin/bench.rs).
colours="grey rgb565"
summary=()
echo "| board | scene | colour | kernel | instr/px | est. cycles/px (low - high) | fps at 168 MHz | single ld/st | LDM/STM words | FP | VMLA | VSQRT/VDIV | br taken | br not | IT |"
echo "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for b in "${boards[@]}"; do
    read -r board machine target <<<"$b"
    f=$(elf "$target" bench)
    table=m4
    [ "$board" = m0 ] && table=m0
    start=$(marker "$f" spherecast_measure_start)
    stop=$(marker "$f" spherecast_measure_stop)
    for case in fig8 shadows; do
        for colour in $colours; do
            for kernel in scalar simd auto; do
                # The plugin reports on stderr (-d plugin), the bench on
                # stdout; a bench that fails or faults fails the run.
                if ! qemu "$machine" "$f" fw bench "$case" "$kernel" "$colour" 1 -- \
                    -plugin "$plugin,start=$start,stop=$stop" -d plugin \
                    >"$out/bench.txt" 2>"$out/bench-counts.txt" ||
                    ! grep -q '^result=ok' "$out/bench.txt"; then
                    cat "$out/bench.txt" "$out/bench-counts.txt"
                    echo "run.sh: bench $case $kernel $colour failed on $machine" >&2
                    exit 1
                fi
                read -r instr low high ls words fp fmac sqrt taken not it < <(cost "$table" <"$out/bench-counts.txt")
                fps=$(awk -v l="$low" -v h="$high" 'BEGIN { printf "%.1f - %.1f", 168e6 / h / 57600, 168e6 / l / 57600 }')
                echo "| $board | $case | $colour | $kernel | $instr | $low - $high | $fps | $ls | $words | $fp | $fmac | $sqrt | $taken | $not | $it |"
                summary+=("$board $case $colour $kernel: $instr instr/px, $low-$high cycles/px")
            done
        done
    done
done

# Frame::new alone, once per frame of a moving camera (the bench's
# "prepare" runs render no rows): instructions and cycles per frame.
for b in "${boards[@]}"; do
    read -r board machine target <<<"$b"
    f=$(elf "$target" bench)
    table=m4
    [ "$board" = m0 ] && table=m0
    start=$(marker "$f" spherecast_measure_start)
    stop=$(marker "$f" spherecast_measure_stop)
    for case in fig8 shadows; do
        if ! qemu "$machine" "$f" fw bench "$case" simd prepare 1 -- \
            -plugin "$plugin,start=$start,stop=$stop" -d plugin \
            >"$out/bench.txt" 2>"$out/bench-counts.txt" ||
            ! grep -q '^result=ok' "$out/bench.txt"; then
            cat "$out/bench.txt" "$out/bench-counts.txt"
            echo "run.sh: bench $case prepare failed on $machine" >&2
            exit 1
        fi
        # Per frame, not per pixel: the cost of one Frame::new.
        read -r instr low high _ < <(pixels=1 && cost "$table" <"$out/bench-counts.txt")
        summary+=("$board $case prepare: ${instr%.*} instr/frame, $low-$high cycles/frame")
    done
done

echo "== summary"
printf '%s\n' "${minimal_lines[@]}" "${summary[@]}"
