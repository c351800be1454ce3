/* QEMU mps2-an500 (Cortex-M7). Memory as QEMU 7.2 maps it (`info mtree`):
 *   0x00000000  4 MiB  ZBT SSRAM1    code and constants (stands in for flash)
 *   0x20000000  4 MiB  ZBT SSRAM2&3  data, bss, stack
 *   0x60000000 16 MiB  PSRAM         unused by default
 * The RAM region is capped at 2 MiB: the budget of a realistic flight board (e.g. STM32H7
 * class), so an image whose data + bss + stack outgrow it fails to link. */
MEMORY
{
  CODE  (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 2M
  PSRAM (rwx) : ORIGIN = 0x60000000, LENGTH = 16M
}

ENTRY(Reset_Handler)
__stack_size = DEFINED(__stack_size) ? __stack_size : 64K;

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > CODE

  .text :
  {
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(4);
  } > CODE

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > CODE

  .init_array :
  {
    . = ALIGN(4);
    __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
    __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
  } > CODE

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > CODE
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.* .gnu.linkonce.b.*) *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit = .;
    . += __stack_size;
    __stack_top = .;
  } > RAM

  .psram (NOLOAD) : ALIGN(8) { *(.psram .psram.*) } > PSRAM

  /* No heap: there is deliberately no heap section, no end/_end symbol, and no _sbrk. */

  /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) }
  .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
}
