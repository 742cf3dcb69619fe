/* Not run: linked only so that every function of the C ABI is in one ARM image. If any of
 * them could panic, the image would contain Rust's panic machinery (core::panicking::*, the
 * panic handler); scripts/firmware-check.sh looks for it in the symbol table. The table of
 * functions (panic_probe_table.inc) is generated from zerog.h by build.sh, so it is complete. */

#include <stdint.h>

#include "zerog.h"

typedef void (*any_function)(void);

static const any_function functions[] = {
#include "panic_probe_table.inc"
};

int main(void) {
    /* The volatile sink keeps every entry, and so every function, in the image. */
    volatile uintptr_t sink = 0;
    for (unsigned i = 0; i < sizeof functions / sizeof functions[0]; i++) sink += (uintptr_t)functions[i];
    return (int)(sink & 1);
}

