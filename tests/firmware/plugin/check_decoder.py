#!/usr/bin/env python3
"""Checks cycles.c's instruction classes against arm-none-eabi-objdump.

    check_decoder.py DISASSEMBLY DUMP...

DISASSEMBLY is `arm-none-eabi-objdump -d` of the ELF; each DUMP is what
cycles.c wrote with dump=FILE ("ADDRESS CLASS REGS" per translated
instruction). Classifies each dumped instruction again from objdump's
mnemonic, independently of the plugin's bit decoding, and lists the
disagreements; exits 1 if there are any. run.sh --check-plugin runs it.
"""

import re
import sys
from collections import Counter

COND = r"(eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)?"


def expected(mnemonic, operands):
    """The plugin's class for an instruction, from objdump's text."""
    m = re.sub(r"\.(w|n)$", "", mnemonic)
    # Types (.f32, .f64, .s32...) are not needed to classify.
    fp = re.sub(r"\..*$", "", m)
    first = operands.split(",")[0].strip()
    if m.startswith("v"):
        if fp.startswith("vldr"):
            return "vldr"
        if fp.startswith("vstr"):
            return "vstr"
        if re.match(r"vldm|vpop", fp):
            return "vldm"
        if re.match(r"vstm|vpush", fp):
            return "vstm"
        if re.match(r"v(n?ml[as]|f?n?m[as])" + COND + "$", fp):
            return "fmac"
        if re.match(r"v(sqrt|div)", fp):
            return "fsqrtdiv"
        if re.match(r"v(mov|mrs|msr)", fp):
            return "mov"
        return "fp"
    if re.match(r"(b|bl|blx|bx|cbz|cbnz|tbb|tbh)" + COND + "$", m):
        return "branch"
    if re.match(r"it[te]{0,3}$", m):
        return "it"
    if re.match(r"(pop|ldm|ldrd)", m):
        return "ldm"
    if re.match(r"(push|stm|strd)", m):
        return "stm"
    if m.startswith("ldr"):
        return "load"
    if m.startswith("str"):
        return "store"
    if re.match(r"(movs?|mvns?|movw|movt)" + COND + "$", m):
        if first == "pc":
            return "branch"
        # objdump writes an immediate shift as a MOV with a shifted operand.
        if re.search(r"(lsl|lsr|asr|ror|rrx)", operands):
            return "alu"
        return "mov"
    if re.match(r"(muls?|umull|smull|umlal|smlal)" + COND + "$", m):
        return "mul"
    if re.match(r"(mla|mls)" + COND + "$", m):
        return "mac"
    if re.match(r"(sdiv|udiv)", m):
        return "div"
    if re.match(r"(nop|bkpt|svc|msr|mrs|dmb|dsb|isb|cps|udf|wf[ie]|sev|yield|pl[di])", m):
        return "other"
    if m.startswith("add") and first == "pc":
        return "branch"
    return "alu"


def registers(operands):
    """The number of registers in a {list}, as objdump writes it."""
    found = re.search(r"\{([^}]*)\}", operands)
    if not found:
        return None
    count = 0
    for part in found.group(1).split(","):
        part = part.strip()
        if "-" in part:
            lo, hi = part.split("-")
            count += int(hi.strip()[1:]) - int(lo.strip()[1:]) + 1
        else:
            count += 1
    return count


def main():
    disassembly = {}
    line_re = re.compile(r"\s*([0-9a-f]+):\s+([0-9a-f]{4}(?: [0-9a-f]{4})?)\s+(\S+)\s*([^;@]*)")
    with open(sys.argv[1]) as f:
        for line in f:
            m = line_re.match(line)
            if m:
                mnemonic = m.group(3)
                # ARMv6-M's NOP idiom is `mov r8, r8` (0x46c0), which objdump
                # names nop: the plugin decodes the move it is.
                if mnemonic == "nop" and m.group(2) == "46c0":
                    mnemonic = "mov"
                disassembly[int(m.group(1), 16)] = (mnemonic, m.group(4).strip())
    seen = {}
    for path in sys.argv[2:]:
        with open(path) as f:
            for line in f:
                address, cls, regs = line.split()
                seen[int(address, 16)] = (cls, int(regs))
    wrong = Counter()
    for address, (cls, regs) in sorted(seen.items()):
        if address not in disassembly:
            wrong[("not in the disassembly", cls)] += 1
            continue
        mnemonic, operands = disassembly[address]
        want = expected(mnemonic, operands)
        words = registers(operands) if want in ("ldm", "stm") and "{" in operands else None
        if want in ("vldm", "vstm"):
            # Words: one per S register, two per D register.
            n = registers(operands)
            words = n * 2 if n is not None and re.search(r"\{d", operands) else n
        if want != cls or (words is not None and words != regs):
            if not wrong[(mnemonic, cls, want)]:
                print(f"{address:#x} {mnemonic} {operands}: plugin {cls} ({regs}), expected {want} ({words})")
            wrong[(mnemonic, cls, want)] += 1
    print(f"{len(seen)} distinct instructions checked, {sum(wrong.values())} disagree")
    sys.exit(1 if wrong else 0)


if __name__ == "__main__":
    main()
