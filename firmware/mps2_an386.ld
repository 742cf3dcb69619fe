/* Linker script for the zerog firmware on QEMU's mps2-an386 (Cortex-M4F): code at 0x0, RAM
 * at 0x20000000. Flash is cut to the goal, 64 KiB, so an image that outgrows it fails to
 * link. RAM is not: the stack reservation below is larger than what the firmware uses, and
 * scripts/firmware-check.sh measures the RAM in use (static data and bss plus the stack's
 * high-water mark) at init and while stepping and checks both against the 8 KiB goal. */

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 64K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 32K
}

/* The stack, reserved at the top of RAM and painted at reset so the firmware can report how
 * much of it init and the steps used. */
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 12K;

ENTRY(Reset_Handler)

SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > FLASH

    .text :
    {
        *(.text .text.*)
        *(.rodata .rodata.*)
        KEEP(*(.init)) KEEP(*(.fini))
        . = ALIGN(4);
    } > FLASH

    /* Unwind index tables, kept if anything references them (nothing unwinds). */
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

    .data : ALIGN(8)
    {
        __data_start__ = .;
        *(.data .data.*)
        . = ALIGN(8);
        __data_end__ = .;
    } > RAM AT > FLASH
    __data_load__ = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(8)
    {
        __bss_start__ = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > RAM
    /* No heap: nothing here allocates (newlib's malloc is not linked). */

    .stack (NOLOAD) : ALIGN(8)
    {
        __stack_limit__ = .;
        . += STACK_SIZE;
        __stack_top__ = .;
    } > RAM

    ASSERT(__stack_top__ <= ORIGIN(RAM) + LENGTH(RAM), "RAM overflow: data + bss + stack")
}
