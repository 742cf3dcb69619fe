/* What the firmware's files share. */
#ifndef ZEROG_FIRMWARE_H
#define ZEROG_FIRMWARE_H

#include <stdint.h>

#define STACK_PAINT 0x5a5a5a5au

/* Bytes of stack used since the last paint: from the top to the deepest word no longer
 * painted. The reset handler paints the whole stack; stack_paint() repaints below the
 * caller's frame, so a later stack_used() measures what ran after it. */
uint32_t stack_used(void);
void stack_paint(void);

/* Prints `text` through semihosting. */
void put_text(const char *text);
/* Stops QEMU with exit status `status` (semihosting SYS_EXIT_EXTENDED). */
void semihosting_exit(int status) __attribute__((noreturn));
/* Prints ` ` and `value` in hex (no leading zeros), or with `digits` digits if nonzero. */
void put_hex(uint32_t value, int digits);
/* Prints ` ` and `value` in decimal. */
void put_decimal(uint32_t value);

/* The instruction-count marker: the QEMU trace is counted between its consecutive entries. */
void zerog_fw_mark(void);

#endif
