/* STM32F405RG: 1 MiB flash, 128 KiB SRAM1+2 (the 64 KiB CCM is not used). Adjust to your part. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
