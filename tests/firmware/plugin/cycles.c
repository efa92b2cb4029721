/*
 * A QEMU TCG plugin that classifies the guest instructions that execute
 * (Thumb and Thumb-2, ARMv6-M to ARMv8-M Mainline with the FPU) and counts
 * them by class, so that run.sh can cost them with a table of cycle timings
 * (tests/firmware/README.md). Printed at exit, one "name value" per line:
 *
 *   insns          every counted instruction (the sum of the classes)
 *   load store     single loads / stores (LDR*, STR*, LDREX...)
 *   ls_follow      of those (and VLDR/VSTR), how many come right after
 *                  another single load/store in the same block: the pairs
 *                  the Cortex-M4 can pipeline
 *   ldm stm        LDM/POP, STM/PUSH, LDRD/STRD; ldm_regs stm_regs: their
 *                  registers (LDRD/STRD count 2)
 *   vldr vstr      VLDR / VSTR
 *   vldm vstm      VLDM/VPOP, VSTM/VPUSH; vldm_regs vstm_regs: their words
 *   fp             FP add, sub, mul, abs, neg, compare, convert, and
 *                  FPv5's VSEL, VMAXNM, VMINNM, VRINT
 *   fmac           VMLA/VMLS/VNMLA/VNMLS/VFMA/VFMS/VFNMA/VFNMS
 *   fsqrtdiv       VSQRT / VDIV
 *   mov            MOV/MVN/MOVW/MOVT, VMOV of any kind, VMRS/VMSR
 *   alu            the other integer data processing
 *   mul mac div    MUL and long multiplies / MLA, MLS / SDIV, UDIV
 *   it             IT
 *   branch         B, Bcc, CBZ/CBNZ, BL, BLX, BX, MOV/ADD to pc, TBB/TBH
 *   other          hints, barriers, BKPT, SVC, MSR/MRS, CPS, unknown
 *   br_taken br_not_taken   of branch (TBB/TBH excluded), taken or not
 *   calls          of br_taken, the 32-bit BL (which the M0 takes 4 cycles
 *                  for, one more than other taken branches)
 *   tbb            TBB/TBH (always taken)
 *   ldpc_taken     loads into pc (POP {..pc}, LDM, LDR pc) that were taken
 *                  (they are also counted as loads above)
 *
 * "Taken" needs the next executed pc: a branch always ends a translation
 * block, so each block remembers whether its last instruction is a branch
 * and where its fall-through is; per vCPU the plugin keeps that for the
 * block that ran last and, when the next block starts, compares its
 * address with the fall-through.
 *
 * With the arguments start=ADDR,stop=ADDR (the addresses of two marker
 * functions) only what runs between a call of the first and a call of the
 * second is counted (the markers' own blocks excluded); without them,
 * everything is.
 *
 * With dump=FILE it also writes, for every instruction it translates,
 * "ADDRESS CLASS REGS" (hex address), for plugin/check_decoder.py to
 * compare with objdump (run.sh --check-plugin).
 *
 * Uses the plugin API version 1 (QEMU 4.2 to 8.1; Debian 12 ships 7.2);
 * Debian ships qemu-system-arm without qemu-plugin.h, so the declarations
 * used are written out below, following the documented API.
 *
 * Build:  gcc -shared -fPIC -O2 -o libcycles.so cycles.c
 * Use:    qemu-system-arm ... -plugin ./libcycles.so[,start=A,stop=B] -d plugin
 */
#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EXPORT __attribute__((visibility("default")))

typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t; /* only passed through */
struct qemu_plugin_tb;
struct qemu_plugin_insn;

enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS };

void qemu_plugin_register_vcpu_tb_trans_cb(
    qemu_plugin_id_t id,
    void (*cb)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb));
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
uint64_t qemu_plugin_tb_vaddr(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb,
                                                 size_t idx);
const void *qemu_plugin_insn_data(const struct qemu_plugin_insn *insn);
size_t qemu_plugin_insn_size(const struct qemu_plugin_insn *insn);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_tb_exec_cb(struct qemu_plugin_tb *tb,
                                          void (*cb)(unsigned int vcpu,
                                                     void *userdata),
                                          enum qemu_plugin_cb_flags flags,
                                          void *userdata);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id,
                                    void (*cb)(qemu_plugin_id_t id,
                                               void *userdata),
                                    void *userdata);
void qemu_plugin_outs(const char *string);

EXPORT int qemu_plugin_version = 1;

/* The counters; each block adds its static counts to them when it runs. */
enum counter {
    C_LOAD, C_STORE, C_LS_FOLLOW, C_LDM, C_LDM_REGS, C_STM, C_STM_REGS,
    C_VLDR, C_VSTR, C_VLDM, C_VLDM_REGS, C_VSTM, C_VSTM_REGS, C_FP, C_FMAC,
    C_FSQRTDIV, C_MOV, C_ALU, C_MUL, C_MAC, C_DIV, C_IT, C_BRANCH, C_OTHER,
    /* Instruction classes end here: the ones above sum to the instructions
     * (except the _REGS and LS_FOLLOW counters, which are not classes). */
    C_INSNS, C_BR_TAKEN, C_BR_NOT_TAKEN, C_CALLS, C_TBB, C_LDPC_TAKEN,
    C_COUNT
};

static const char *const names[C_COUNT] = {
    "load", "store", "ls_follow", "ldm", "ldm_regs", "stm", "stm_regs",
    "vldr", "vstr", "vldm", "vldm_regs", "vstm", "vstm_regs", "fp", "fmac",
    "fsqrtdiv", "mov", "alu", "mul", "mac", "div", "it", "branch", "other",
    "insns", "br_taken", "br_not_taken", "calls", "tbb", "ldpc_taken",
};

/* What may change the pc, for the taken / not-taken bookkeeping; J_CALL
 * is the 32-bit BL, told apart for the M0's cost table. */
enum jump { J_NONE, J_BRANCH, J_CALL, J_TBB, J_LDPC };

/* One decoded instruction. */
struct insn_class {
    enum counter cls;
    unsigned regs;   /* for the multiple loads/stores */
    enum jump jump;
    int single_ls;   /* a single load/store that can pipeline */
};

/* One translated block: its counts and how it ends. */
struct block {
    uint64_t vaddr;
    uint64_t counts[C_COUNT];
    enum jump last_jump; /* the last instruction's, J_NONE if none */
    uint64_t fall_through;
};

#define MAX_VCPUS 64

/* What the vCPU ran last, for deciding whether its branch was taken. */
struct vcpu_state {
    int counting;
    enum jump pending;
    uint64_t fall_through;
};

static uint64_t totals[C_COUNT];
static struct vcpu_state vcpus[MAX_VCPUS];
static uint64_t start_addr = UINT64_MAX, stop_addr = UINT64_MAX;
static int markers;
static FILE *dump;

static unsigned popcount(unsigned v) { return (unsigned)__builtin_popcount(v); }

static struct insn_class cls(enum counter c)
{
    struct insn_class k = {c, 0, J_NONE, 0};
    return k;
}

/* A 16-bit Thumb instruction. */
static struct insn_class decode16(unsigned h)
{
    struct insn_class k;
    if ((h >> 11) == 0x04) { /* MOVS imm8 */
        return cls(C_MOV);
    }
    if ((h >> 6) == 0) { /* LSLS #0: MOVS between low registers */
        return cls(C_MOV);
    }
    if ((h >> 14) == 0) { /* shift, add, subtract, compare immediate */
        return cls(C_ALU);
    }
    if ((h >> 10) == 0x10) { /* data processing on registers */
        unsigned op = (h >> 6) & 0xf;
        return cls(op == 0xd ? C_MUL : op == 0xf ? C_MOV : C_ALU);
    }
    if ((h >> 10) == 0x11) { /* high registers, BX, BLX */
        unsigned op = (h >> 8) & 3;
        unsigned rd = (h & 7) | ((h >> 4) & 8);
        if (op == 3) {
            /* BX and BLX: 3 cycles on the M0 like B, so not a J_CALL. */
            k = cls(C_BRANCH);
            k.jump = J_BRANCH;
            return k;
        }
        if (rd == 15 && op != 1) { /* ADD pc / MOV pc */
            k = cls(C_BRANCH);
            k.jump = J_BRANCH;
            return k;
        }
        return cls(op == 2 ? C_MOV : C_ALU);
    }
    if ((h >> 11) == 0x09) { /* LDR literal */
        k = cls(C_LOAD);
        k.single_ls = 1;
        return k;
    }
    if ((h >> 12) == 0x5) { /* load/store register offset */
        k = cls(((h >> 9) & 7) < 3 ? C_STORE : C_LOAD);
        k.single_ls = 1;
        return k;
    }
    if ((h >> 13) == 0x3 || (h >> 12) == 0x8 || (h >> 12) == 0x9) {
        /* load/store immediate offset, halfword, SP-relative: L is bit 11 */
        k = cls((h & 0x800) ? C_LOAD : C_STORE);
        k.single_ls = 1;
        return k;
    }
    if ((h >> 12) == 0xa) { /* ADR, ADD rd, sp, #imm */
        return cls(C_ALU);
    }
    if ((h >> 12) == 0xb) { /* miscellaneous */
        if ((h & 0xf500) == 0xb100) { /* CBZ, CBNZ */
            k = cls(C_BRANCH);
            k.jump = J_BRANCH;
            return k;
        }
        if ((h & 0xfe00) == 0xb400) { /* PUSH */
            k = cls(C_STM);
            k.regs = popcount(h & 0x1ff);
            return k;
        }
        if ((h & 0xfe00) == 0xbc00) { /* POP, perhaps into pc */
            k = cls(C_LDM);
            k.regs = popcount(h & 0x1ff);
            k.jump = (h & 0x100) ? J_LDPC : J_NONE;
            return k;
        }
        if ((h & 0xff00) == 0xbf00) { /* IT, or a hint when the mask is 0 */
            return cls((h & 0xf) ? C_IT : C_OTHER);
        }
        if ((h & 0xff00) == 0xbe00 || (h & 0xff00) == 0xb600) {
            return cls(C_OTHER); /* BKPT, CPS */
        }
        return cls(C_ALU); /* ADD/SUB sp, SXT/UXT, REV */
    }
    if ((h >> 12) == 0xc) { /* STM / LDM */
        k = cls((h & 0x800) ? C_LDM : C_STM);
        k.regs = popcount(h & 0xff);
        return k;
    }
    if ((h >> 12) == 0xd) { /* B<cond>, UDF, SVC */
        unsigned cond = (h >> 8) & 0xf;
        if (cond >= 0xe) {
            return cls(C_OTHER);
        }
        k = cls(C_BRANCH);
        k.jump = J_BRANCH;
        return k;
    }
    if ((h >> 11) == 0x1c) { /* B */
        k = cls(C_BRANCH);
        k.jump = J_BRANCH;
        return k;
    }
    return cls(C_OTHER);
}

/* A VFP instruction (coprocessor 10 or 11). */
static struct insn_class decode_vfp(unsigned h1, unsigned h2)
{
    struct insn_class k;
    if ((h1 & 0x0e00) == 0x0c00) { /* extension register load/store */
        if ((h1 & 0x01e0) == 0x0040) { /* 64-bit transfer to core registers */
            return cls(C_MOV);
        }
        if ((h1 & 0x0120) == 0x0100) { /* P=1, W=0: VLDR / VSTR */
            k = cls((h1 & 0x10) ? C_VLDR : C_VSTR);
            k.single_ls = 1;
            return k;
        }
        k = cls((h1 & 0x10) ? C_VLDM : C_VSTM);
        k.regs = h2 & 0xff; /* words: one per S register, two per D */
        return k;
    }
    if ((h1 & 0x0f00) == 0x0e00) {
        if (h2 & 0x10) { /* VMOV core <-> S, VMRS, VMSR */
            return cls(C_MOV);
        }
        unsigned opc1 = (((h1 >> 7) & 1) << 2) | ((h1 >> 4) & 3);
        switch (opc1) {
        case 0: /* VMLA, VMLS */
        case 1: /* VNMLA, VNMLS */
        case 5: /* VFNMA, VFNMS */
        case 6: /* VFMA, VFMS */
            return cls(C_FMAC);
        case 2: /* VMUL, VNMUL */
        case 3: /* VADD, VSUB */
            return cls(C_FP);
        case 4: /* VDIV */
            return cls(C_FSQRTDIV);
        default: {
            unsigned opc2 = h1 & 0xf, opc3 = (h2 >> 6) & 3;
            if ((opc3 & 1) == 0) { /* VMOV immediate */
                return cls(C_MOV);
            }
            if (opc2 == 0 && opc3 == 1) { /* VMOV register */
                return cls(C_MOV);
            }
            if (opc2 == 1 && opc3 == 3) {
                return cls(C_FSQRTDIV); /* VSQRT */
            }
            return cls(C_FP); /* VABS, VNEG, VCMP, VCVT */
        }
        }
    }
    return cls(C_OTHER);
}

/* A 32-bit Thumb-2 instruction, first and second halfword. */
static struct insn_class decode32(unsigned h1, unsigned h2)
{
    struct insn_class k;
    if ((h1 & 0xfe40) == 0xe800) { /* load/store multiple (not SRS/RFE) */
        unsigned op = (h1 >> 7) & 3;
        if (op == 0 || op == 3) {
            return cls(C_OTHER);
        }
        k = cls((h1 & 0x10) ? C_LDM : C_STM);
        k.regs = popcount(h2);
        if ((h1 & 0x10) && (h2 & 0x8000)) {
            k.jump = J_LDPC;
        }
        return k;
    }
    if ((h1 & 0xfe40) == 0xe840) { /* dual, exclusive, table branch */
        if ((h1 & 0xfff0) == 0xe8d0 && (h2 & 0xffe0) == 0xf000) {
            k = cls(C_BRANCH); /* TBB, TBH */
            k.jump = J_TBB;
            return k;
        }
        if ((h1 & 0xffe0) == 0xe840 || (h1 & 0xffe0) == 0xe8c0) {
            /* LDREX/STREX, and their byte/halfword forms */
            k = cls((h1 & 0x10) ? C_LOAD : C_STORE);
            k.single_ls = 1;
            return k;
        }
        k = cls((h1 & 0x10) ? C_LDM : C_STM); /* LDRD / STRD: 1 + 2 */
        k.regs = 2;
        return k;
    }
    if ((h1 & 0xfe00) == 0xea00) { /* data processing, shifted register */
        unsigned op = (h1 >> 5) & 0xf, rn = h1 & 0xf;
        unsigned shift = ((h2 >> 10) & 0x1c) | ((h2 >> 6) & 3);
        unsigned type = (h2 >> 4) & 3;
        if ((op == 2 || op == 3) && rn == 15 && shift == 0 && type == 0) {
            return cls(C_MOV); /* MOV.W / MVN.W register */
        }
        return cls(C_ALU);
    }
    if ((h1 & 0xec00) == 0xec00) { /* coprocessor */
        if (((h2 >> 9) & 7) == 5) { /* coprocessor 10 or 11: the FPU */
            if ((h1 & 0x1000) == 0) {
                return decode_vfp(h1, h2);
            }
            if ((h1 & 0xff00) == 0xfe00 && (h2 & 0x10) == 0) {
                /* FPv5 (M33): VSEL, VMAXNM, VMINNM, VRINT, VCVTA... */
                return cls(C_FP);
            }
        }
        return cls(C_OTHER);
    }
    if ((h1 & 0xf800) == 0xf000 && (h2 & 0x8000)) { /* branches, control */
        if ((h2 & 0x5000) == 0x4000 || (h2 & 0x5000) == 0x5000) {
            k = cls(C_BRANCH); /* BL, BLX immediate */
            k.jump = J_CALL;
            return k;
        }
        if ((h2 & 0x5000) == 0x1000) { /* B.W */
            k = cls(C_BRANCH);
            k.jump = J_BRANCH;
            return k;
        }
        if (((h1 >> 7) & 7) != 7) { /* B<cond>.W */
            k = cls(C_BRANCH);
            k.jump = J_BRANCH;
            return k;
        }
        return cls(C_OTHER); /* MSR, MRS, hints, barriers */
    }
    if ((h1 & 0xf800) == 0xf000) { /* data processing, immediate */
        if ((h1 & 0x0200) == 0) { /* modified immediate */
            unsigned op = (h1 >> 5) & 0xf, rn = h1 & 0xf;
            return cls((op == 2 || op == 3) && rn == 15 ? C_MOV : C_ALU);
        }
        if ((h1 & 0xfbf0) == 0xf240 || (h1 & 0xfbf0) == 0xf2c0) {
            return cls(C_MOV); /* MOVW, MOVT */
        }
        return cls(C_ALU); /* ADDW, SUBW, BFI, UBFX, SSAT... */
    }
    if ((h1 & 0xfe00) == 0xf800) { /* load/store single */
        unsigned rt = h2 >> 12;
        int load = (h1 & 0x10) != 0;
        if (load && rt == 15) {
            if (((h1 >> 5) & 3) == 2) { /* LDR pc */
                k = cls(C_LOAD);
                k.single_ls = 1;
                k.jump = J_LDPC;
                return k;
            }
            return cls(C_OTHER); /* PLD, PLI */
        }
        k = cls(load ? C_LOAD : C_STORE);
        k.single_ls = 1;
        return k;
    }
    if ((h1 & 0xff00) == 0xfa00) { /* data processing, register */
        return cls(C_ALU);
    }
    if ((h1 & 0xff80) == 0xfb00) { /* multiply, multiply-accumulate */
        unsigned op1 = (h1 >> 4) & 7, op2 = (h2 >> 4) & 3, ra = h2 >> 12;
        if (op1 == 0 && op2 == 0 && ra == 15) {
            return cls(C_MUL);
        }
        return cls(op1 == 0 ? C_MAC : C_MUL); /* MLA, MLS; DSP multiplies */
    }
    if ((h1 & 0xff80) == 0xfb80) { /* long multiply, divide */
        unsigned op1 = (h1 >> 4) & 7;
        return cls(op1 == 1 || op1 == 3 ? C_DIV : C_MUL);
    }
    return cls(C_OTHER);
}

/* Whether a Thumb instruction whose first halfword is h1 is 32-bit. */
static int is_32bit(unsigned h1) { return (h1 >> 11) >= 0x1d; }

static struct insn_class decode(const uint8_t *bytes, size_t size)
{
    unsigned h1 = bytes[0] | (unsigned)bytes[1] << 8;
    /* By the encoding, not by the size QEMU reports: for a 16-bit
     * instruction in the last word of a (1 KiB) page, QEMU 7.2 reports 4. */
    if (size >= 4 && is_32bit(h1)) {
        unsigned h2 = bytes[2] | (unsigned)bytes[3] << 8;
        return decode32(h1, h2);
    }
    return decode16(h1);
}

static void on_exec(unsigned int vcpu, void *userdata)
{
    const struct block *b = userdata;
    struct vcpu_state *s = &vcpus[vcpu % MAX_VCPUS];
    /* First settle the branch that ended the block before this one. */
    if (s->pending != J_NONE) {
        int taken = b->vaddr != s->fall_through;
        switch (s->pending) {
        case J_LDPC:
            totals[C_LDPC_TAKEN] += taken;
            break;
        case J_TBB:
            totals[C_TBB]++;
            break;
        default:
            totals[taken ? C_BR_TAKEN : C_BR_NOT_TAKEN]++;
            totals[C_CALLS] += taken && s->pending == J_CALL;
            break;
        }
        s->pending = J_NONE;
    }
    if (markers) {
        if (b->vaddr == start_addr) {
            s->counting = 1;
            return;
        }
        if (b->vaddr == stop_addr) {
            s->counting = 0;
            return;
        }
    } else {
        s->counting = 1;
    }
    if (!s->counting) {
        return;
    }
    for (int c = 0; c < C_COUNT; c++) {
        totals[c] += b->counts[c];
    }
    s->pending = b->last_jump;
    s->fall_through = b->fall_through;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    struct block *b = calloc(1, sizeof *b);
    size_t n = qemu_plugin_tb_n_insns(tb);
    int previous_ls = 0;
    (void)id;
    if (b == NULL) {
        return;
    }
    b->vaddr = qemu_plugin_tb_vaddr(tb);
    for (size_t i = 0; i < n; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        const uint8_t *bytes = qemu_plugin_insn_data(insn);
        size_t size = qemu_plugin_insn_size(insn);
        struct insn_class k = decode(bytes, size);
        if (size >= 2) {
            size = is_32bit(bytes[0] | (unsigned)bytes[1] << 8) ? 4 : 2;
        }
        if (dump != NULL) {
            fprintf(dump, "%" PRIx64 " %s %u\n", qemu_plugin_insn_vaddr(insn),
                    names[k.cls], k.regs);
        }
        b->counts[k.cls]++;
        b->counts[C_INSNS]++;
        if (k.cls == C_LDM) {
            b->counts[C_LDM_REGS] += k.regs;
        } else if (k.cls == C_STM) {
            b->counts[C_STM_REGS] += k.regs;
        } else if (k.cls == C_VLDM) {
            b->counts[C_VLDM_REGS] += k.regs;
        } else if (k.cls == C_VSTM) {
            b->counts[C_VSTM_REGS] += k.regs;
        }
        b->counts[C_LS_FOLLOW] += k.single_ls && previous_ls;
        previous_ls = k.single_ls;
        if (i + 1 == n) {
            b->last_jump = k.jump;
            b->fall_through = qemu_plugin_insn_vaddr(insn) + size;
        } else if (k.jump == J_BRANCH || k.jump == J_CALL) {
            /* A branch inside a block was not taken (TCG ends a block at
             * every branch, so this should not happen; count it anyway). */
            b->counts[C_BR_NOT_TAKEN]++;
        }
    }
    qemu_plugin_register_vcpu_tb_exec_cb(tb, on_exec, QEMU_PLUGIN_CB_NO_REGS, b);
}

static void report(qemu_plugin_id_t id, void *userdata)
{
    char line[64];
    (void)id;
    (void)userdata;
    if (dump != NULL) {
        fclose(dump);
    }
    for (int c = 0; c < C_COUNT; c++) {
        snprintf(line, sizeof line, "%s %" PRIu64 "\n", names[c], totals[c]);
        qemu_plugin_outs(line);
    }
}

EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                               int argc, char **argv)
{
    (void)info;
    for (int i = 0; i < argc; i++) {
        if (strncmp(argv[i], "start=", 6) == 0) {
            start_addr = strtoull(argv[i] + 6, NULL, 0) & ~1ull;
            markers = 1;
        } else if (strncmp(argv[i], "stop=", 5) == 0) {
            stop_addr = strtoull(argv[i] + 5, NULL, 0) & ~1ull;
            markers = 1;
        } else if (strncmp(argv[i], "dump=", 5) == 0) {
            dump = fopen(argv[i] + 5, "w");
            if (dump == NULL) {
                qemu_plugin_outs("cycles: cannot write the dump file\n");
                return -1;
            }
        }
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
    qemu_plugin_register_atexit_cb(id, report, NULL);
    return 0;
}
