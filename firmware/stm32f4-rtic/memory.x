/* STM32F405RG: 1 MiB flash, 128 KiB SRAM1+2 (the 64 KiB CCM is not used). Adjust to your part.
 *
 * Flash sectors 2 and 3 (16 KiB each, 0x08008000 up to 0x08010000) hold the saved settings
 * (src/flash.rs). The vector table stays at the start of sector 0 (the core boots from it);
 * the code and constants start after the settings (`_stext`, cortex-m-rt's placement of
 * .text), so the image can never overlap them; the ASSERT fails the link if the vector table
 * ever grew into them. Sector 1 is left free. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}

_settings_start = 0x08008000;
_settings_end = 0x08010000;
_stext = _settings_end;

ASSERT(ADDR(.vector_table) + SIZEOF(.vector_table) <= _settings_start,
       "the vector table reaches into the settings' flash sectors");
