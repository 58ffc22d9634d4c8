/* Memory map of the image on QEMU's mps2-an386 (see regs.hpp). The board has 4 MB of each RAM;
   the regions below are the firmware's budget on an STM32F411-class part: 256 KB of
   flash and 96 KB of RAM, so a link that outgrows the budget fails here, with ld naming the
   region. RAM holds, from its bottom: the stack (so that an overflow leaves RAM instead of
   running into the App's buffers, see stack.hpp), .data, .bss. There is no heap. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 96K
}

STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 8K;

ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector :
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .init_array :
  {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_start__ = .;
    . += STACK_SIZE;
    . = ALIGN(8);
    __stack_end__ = .;
  } > RAM

  .data :
  {
    . = ALIGN(4);
    __data_start__ = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start__ = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  /* No heap: nothing may call malloc (main.cpp's _sbrk fails, and the map file shows none). */
  end = .;
}
