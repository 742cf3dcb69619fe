/* The two semihosting calls the firmware needs, made directly (bkpt 0xab). newlib's rdimon
 * would do the same through its stdio layer, which mallocs FILE buffers from a heap at the end
 * of .bss: RAM this firmware does not want to spend, and a heap growing into the stack. */

#include <stdint.h>

#include "firmware.h"

#define SYS_WRITE0 0x04
#define SYS_EXIT_EXTENDED 0x20
#define ADP_STOPPED_APPLICATION_EXIT 0x20026

static uintptr_t semihosting_call(uintptr_t operation, const void *argument) {
    register uintptr_t r0 __asm("r0") = operation;
    register const void *r1 __asm("r1") = argument;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void put_text(const char *text) { semihosting_call(SYS_WRITE0, text); }

void semihosting_exit(int status) {
    const uintptr_t block[2] = {ADP_STOPPED_APPLICATION_EXIT, (uintptr_t)status};
    semihosting_call(SYS_EXIT_EXTENDED, block);
    for (;;) {
    }
}
