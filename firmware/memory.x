/* QEMU's mps2-an386 (ARM's AN386 FPGA image for the MPS2 board, a Cortex-M4F): 4 MiB of ZBT
   SSRAM at 0 holds the code (the board's "flash"), 4 MiB at 0x2000_0000 the data. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
