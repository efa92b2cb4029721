/* QEMU mps2-an505 (Cortex-M33, secure state after reset): code in the
   secure alias of SSRAM1 at 0x1000_0000 (QEMU sets the initial vector
   table address there), data in the secure alias of SSRAM2 at
   0x3800_0000. (QEMU's mps2-tz.c: ssram-0 4 MiB at 0x0000_0000 with its
   secure alias at 0x1000_0000; ssram-1 2 MiB at 0x2800_0000, secure at
   0x3800_0000, followed by ssram-2.) Only the first 2 MiB of data memory
   are used, which is more than the firmware needs. */
MEMORY
{
  FLASH : ORIGIN = 0x10000000, LENGTH = 4M
  RAM   : ORIGIN = 0x38000000, LENGTH = 2M
}
