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

static ZerogModelF32 model;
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

static ZerogStatus init(void) {
    float parameters[ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF];
    memcpy(parameters, zerog_seq_parameters, sizeof parameters);
    ZerogStatus status = zerog_model_f32_init_parameters(&model, parameters, zerog_seq_gravity);
    if (status != ZEROG_STATUS_OK) return status;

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
    return zerog_vs_f32_init(&vs, &model, ZEROG_GRAVITY_MODE_GROUND, &reference, &gains, &safety);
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

int main(void) {
    if (zerog_dof() != ZEROG_DOF) return fail("library and header disagree on ZEROG_DOF", 0);
    ZerogStatus status = init();
    if (status != ZEROG_STATUS_OK) return fail("init", status);
    put_text("zerog firmware: VS f32 controller ready; stack used by init");
    put_decimal(stack_used());
    put_text(" bytes\n");
    stack_paint();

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
        status = zerog_vs_f32_step(&vs, zerog_seq_period[k], q, zerog_seq_qd[k], torque, &report);
        zerog_fw_mark();
        print_step(k, status, &report, torque);
    }
    put_text("zerog firmware: stack used by the steps (and printing)");
    put_decimal(stack_used());
    put_text(" bytes\nzerog firmware: done\n");
    return 0;
}
