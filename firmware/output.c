/* Number formatting for the semihosting output, without printf: newlib's printf would more
 * than double the image and pull in malloc. */

#include "firmware.h"

void put_hex(uint32_t value, int digits) {
    char buffer[10];
    int n = 0;
    for (int shift = 28; shift >= 0; shift -= 4) {
        uint32_t nibble = (value >> shift) & 0xf;
        if (n == 0 && nibble == 0 && shift > 0 && shift >= 4 * digits) continue;
        buffer[n++] = "0123456789abcdef"[nibble];
    }
    buffer[n] = 0;
    put_text(" ");
    put_text(buffer);
}

void put_decimal(uint32_t value) {
    char buffer[12];
    int n = sizeof buffer - 1;
    buffer[n] = 0;
    do {
        buffer[--n] = (char)('0' + value % 10);
        value /= 10;
    } while (value != 0);
    put_text(" ");
    put_text(buffer + n);
}
