/* The zerog firmware demo: the variable-structure controller, in f32, on the model generated
 * from the URDF with the stored (identified) parameters, tracking the stored Fourier
 * reference, stepped on the stored measured states (sequence.h). It prints one line per step
 * in the host C test's format (the torques' bit patterns), which scripts/firmware-check.sh
 * compares with the host's f32 results, and the stack it used. The QEMU instruction trace is
 * counted between the zerog_fw_mark() calls around each step. */

#include <math.h>
#include <string.h>

#include "firmware.h"
#include "sequence.h"
#include "zerog.h"

/* The controller is the only static object: its init builds the model inside the controller's
 * own storage (zerog_vs_f32_init_parameters), so no ZerogModelF32 is kept (1 936 bytes of RAM
 * that a firmware needs only to make the controller). */
static ZerogVsF32 vs;

__attribute__((noinline, used)) void zerog_fw_mark(void) { __asm volatile("" ::: "memory"); }

static int fail(const char *what, ZerogStatus status) {
    put_text("zerog firmware: ");
    put_text(what);
    put_text(": ");
    put_text(zerog_status_message(status));
    put_text("\n");
    return 1;
}

/* Init: the controller's descriptions (reference, gains, limits), then the controller on the
 * model of the URDF's kinematics with the stored (identified) parameters, read where a
 * firmware keeps them: in flash (the library copies them once). Its own (not inlined)
 * function, so that its locals are on the stack only while it runs. */
__attribute__((noinline)) static ZerogStatus init(void) {
    ZerogReferenceF32 reference;
    memset(&reference, 0, sizeof reference);
    reference.kind = ZEROG_REFERENCE_KIND_FOURIER;
    reference.fundamental = zerog_seq_fundamental;
    memcpy(reference.position, zerog_seq_offset, sizeof reference.position);
    memcpy(reference.a, zerog_seq_fourier_a, sizeof reference.a);
    memcpy(reference.b, zerog_seq_fourier_b, sizeof reference.b);
    ZerogVsGainsF32 gains;
    memcpy(gains.kp, zerog_seq_kp, sizeof gains.kp);
    memcpy(gains.kd, zerog_seq_kd, sizeof gains.kd);
    memcpy(gains.upsilon, zerog_seq_upsilon, sizeof gains.upsilon);
    memcpy(gains.boundary_layer, zerog_seq_boundary_layer, sizeof gains.boundary_layer);
    ZerogSafetyF32 safety;
    memcpy(safety.torque_limit, zerog_seq_torque_limit, sizeof safety.torque_limit);
    memcpy(safety.torque_rate_limit, zerog_seq_torque_rate_limit, sizeof safety.torque_rate_limit);
    safety.fault_torque = ZEROG_FAULT_TORQUE_HOLD_LAST;
    return zerog_vs_f32_init_parameters(&vs, zerog_seq_parameters, zerog_seq_gravity,
                                        ZEROG_GRAVITY_MODE_GROUND, &reference, &gains, &safety);
}

static void put_stack(const char *what, uint32_t bytes) {
    put_text("zerog firmware: stack used by ");
    put_text(what);
    put_decimal(bytes);
    put_text(" bytes\n");
}

static void print_step(int k, ZerogStatus status, const ZerogStepReport *report, const float *torque) {
    put_text("vs f32");
    put_decimal((uint32_t)k);
    put_decimal(status);
    put_hex(report->saturated, 0);
    put_hex(report->rate_limited, 0);
    put_hex(report->fault_joint, 0);
    for (int i = 0; i < ZEROG_DOF; i++) {
        uint32_t bits;
        memcpy(&bits, &torque[i], sizeof bits);
        put_hex(bits, 8);
    }
    put_text("\n");
}

/* The servo loop on the stored sequence; its own function, so that its locals are not on the
 * stack during init (main's frame is). */
__attribute__((noinline)) static void run_steps(void) {
    /* Two markers with nothing between: the counting overhead, subtracted by the script. */
    zerog_fw_mark();
    zerog_fw_mark();

    for (int k = 0; k < ZEROG_SEQ_STEPS; k++) {
        float q[ZEROG_DOF], torque[ZEROG_DOF];
        ZerogStepReport report;
        if (zerog_seq_event[k] == ZEROG_SEQ_EVENT_RESET) zerog_vs_f32_reset(&vs);
        memcpy(q, zerog_seq_q[k], sizeof q);
        if (zerog_seq_event[k] == ZEROG_SEQ_EVENT_NAN_POSITION) q[0] = NAN;
        zerog_fw_mark();
        ZerogStatus status = zerog_vs_f32_step(&vs, zerog_seq_period[k], q, zerog_seq_qd[k], torque, &report);
        zerog_fw_mark();
        print_step(k, status, &report, torque);
    }
}

int main(void) {
    if (zerog_dof() != ZEROG_DOF) return fail("library and header disagree on ZEROG_DOF", 0);
    /* The reset handler painted the whole stack: the high-water mark after init is the
     * deepest point of init (main's frame included). */
    ZerogStatus status = init();
    if (status != ZEROG_STATUS_OK) return fail("init", status);
    uint32_t init_stack = stack_used();
    put_text("zerog firmware: VS f32 controller ready\n");
    put_stack("init", init_stack);
    stack_paint();
    run_steps();
    put_text("zerog firmware: stack used by the steps (and printing)");
    put_decimal(stack_used());
    put_text(" bytes\nzerog firmware: done\n");
    return 0;
}
