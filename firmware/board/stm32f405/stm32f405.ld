/* STM32F405RG/VG: 1 MiB flash, 128 KiB SRAM (SRAM1+SRAM2), 64 KiB CCM data RAM (RM0090 2.3). */
ENTRY(reset_handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}

/* The main stack: counted in static RAM (it is reserved in .bss-like .stack below). */
_stack_size = 4K;

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text : {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  _data_load = LOADADDR(.data);
  .data : {
    . = ALIGN(4);
    _data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    _data_end = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) : {
    . = ALIGN(4);
    _bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    _bss_end = .;
  } > RAM

  .stack (NOLOAD) : {
    . = ALIGN(8);
    . = . + _stack_size;
    _stack_top = .;
  } > RAM

  /DISCARD/ : { *(.ARM.attributes) *(.comment) }
}
