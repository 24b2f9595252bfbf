/* QEMU mps2-an386 (Arm MPS2 FPGA image AN386, Cortex-M4): 4 MiB of code SSRAM at 0x00000000,
 * 4 MiB of data SSRAM at 0x20000000. The firmware's budgets (32 KiB flash, 4 KiB static RAM)
 * are measured from the ELF by scripts/firmware, not enforced here.
 * This is the only memory.x: build.rs copies it to OUT_DIR (see there why not another). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
