/* Memory map of the STM32F405 image [RM0090 2.3, 3.3]. The image takes flash sectors 0-9
   (768 KB); sectors 10 and 11 (128 KB each, at 0x080C0000 and 0x080E0000) hold the two slots of
   the non-volatile calibration (flash_nv.hpp), so a link that grows into them fails here. RAM is
   the 128 KB of SRAM1+SRAM2 only: nothing goes into the 64 KB CCM at 0x10000000, which QEMU's
   netduinoplus2 does not have. RAM holds, from its bottom: the stack (so that an overflow
   leaves RAM instead of running into the App's buffers, see common/stack.hpp), .data, .bss.
   There is no heap. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 768K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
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

  end = .;
}
