/* Startup for the zerog firmware on a Cortex-M4F: the vector table, the reset handler (FPU on,
 * .data copied, .bss zeroed, stack painted, main, exit through semihosting) and the fault
 * handler. */

#include <stdint.h>

#include "firmware.h"

/* Linker-script symbols, as arrays: their addresses are all that matters. */
extern uint32_t __data_load__[], __data_start__[], __data_end__[], __bss_start__[], __bss_end__[];
extern uint32_t __stack_limit__[], __stack_top__[];
extern int main(void);

void Reset_Handler(void);
void Fault_Handler(void);

/* The core's 16 entries; no peripheral interrupt is enabled, so none is listed. */
__attribute__((section(".vectors"), used)) static const void *const vectors[16] = {
    __stack_top__, Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, 0, 0, 0, 0, Fault_Handler, Fault_Handler, 0, Fault_Handler, Fault_Handler,
};

/* Any exception: say so and stop QEMU with a failure status. */
void Fault_Handler(void) {
    put_text("zerog firmware: fault exception\n");
    semihosting_exit(3);
}

void Reset_Handler(void) {
    /* CP10 and CP11 (the FPU) full access, before any floating-point instruction runs. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm volatile("dsb\n\tisb" ::: "memory");
    for (uint32_t *s = __data_load__, *d = __data_start__; d < __data_end__;) *d++ = *s++;
    for (uint32_t *d = __bss_start__; d < __bss_end__;) *d++ = 0;
    stack_paint();
    semihosting_exit(main());
}

/* Paints below this function's own frame: everything its callers hold stays intact. */
void stack_paint(void) {
    uintptr_t sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    for (volatile uint32_t *p = __stack_limit__; (uintptr_t)p < sp - 64;) *p++ = STACK_PAINT;
}

uint32_t stack_used(void) {
    const volatile uint32_t *p = __stack_limit__;
    while (p < __stack_top__ && *p == STACK_PAINT) p++;
    return (uint32_t)((uintptr_t)__stack_top__ - (uintptr_t)p);
}
