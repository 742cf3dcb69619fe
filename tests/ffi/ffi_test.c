/* The host C test of zerog's C ABI (run by tests/ffi/run.sh): steps every controller kind in
 * f64 and f32 through the stored sequence (firmware/sequence.h), printing one line per step
 * with the torques' bit patterns, which the driver compares with the Rust reference; then
 * checks the ABI's contract (contract.c). Exit status: the number of failures (capped). */

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "contract.h"
#include "sequence.h"
#include "zerog.h"

static void print_bits_f64(double x) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    printf(" %016" PRIx64, bits);
}

static void print_bits_f32(float x) {
    uint32_t bits;
    memcpy(&bits, &x, sizeof bits);
    printf(" %08" PRIx32, bits);
}

#define REAL double
#define NAME "f64"
#define FN(kind, op) zerog_##kind##_f64_##op
#define TY(name) Zerog##name##F64
#define PRINT_BITS(x) print_bits_f64(x)
#include "runs.inc"
#undef REAL
#undef NAME
#undef FN
#undef TY
#undef PRINT_BITS

#define REAL float
#define NAME "f32"
#define FN(kind, op) zerog_##kind##_f32_##op
#define TY(name) Zerog##name##F32
#define PRINT_BITS(x) print_bits_f32(x)
#include "runs.inc"

int main(void) {
    int failures = zerog_all_f64_runs() + zerog_all_f32_runs();
    failures += check_contract();
    return failures > 100 ? 100 : failures;
}
