/* Memory of an STM32F4-class companion MCU, as the budget the firmware claims.
 * The QEMU board (mps2-an386) has 4 MiB of each, but the linker must fail if the firmware
 * outgrows 1 MiB of flash or 192 KiB of RAM, so the budget is written here and not the board's. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 192K
}

/* The mission blob, linked in from the file named by SORTIE_BLOB at build time (build.rs). */
SECTIONS
{
  .mission_blob : ALIGN(4)
  {
    __smission_blob = .;
    KEEP(*(.mission_blob .mission_blob.*));
    . = ALIGN(4);
    __emission_blob = .;
  } > FLASH
} INSERT AFTER .rodata;
