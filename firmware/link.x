/* The MPS2 AN386 (Cortex-M4F) and AN500 (Cortex-M7) memory as QEMU models it: code in the 4 MB
   SSRAM at 0, data in the 4 MB at 0x20000000; the stack at the top of RAM, growing down. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(reset);
SECTIONS
{
  .vector_table ORIGIN(FLASH) : { LONG(ORIGIN(RAM) + LENGTH(RAM)); LONG(reset | 1); KEEP(*(.vector_table.exceptions)); } > FLASH
  .text : { *(.text .text.*); } > FLASH
  .rodata : ALIGN(4) { *(.rodata .rodata.*); . = ALIGN(4); } > FLASH
  .data : ALIGN(4) { __sdata = .; *(.data .data.*); . = ALIGN(4); __edata = .; } > RAM AT > FLASH
  __sidata = LOADADDR(.data);
  .bss (NOLOAD) : ALIGN(4) { __sbss = .; *(.bss .bss.*); *(COMMON); . = ALIGN(4); __ebss = .; } > RAM
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  /DISCARD/ : { *(.ARM.exidx .ARM.exidx.* .ARM.extab.*); }
}
