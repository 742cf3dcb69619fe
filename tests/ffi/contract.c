/* The C ABI's contract, checked from C: refusals for bad pointers, uninitialised or
 * mistyped storage, bad configuration and unknown enum values; latched faults and reset;
 * the external reference; aliasing of output and input; the dynamics entry points; the
 * controllers' init without a model object (paths.inc). */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "contract.h"
#include "sequence.h"
#include "zerog.h"

static int passed, failed;

#define CHECK(condition)                                                                   \
    do {                                                                                   \
        if (condition) {                                                                   \
            passed++;                                                                      \
        } else {                                                                           \
            failed++;                                                                      \
            fprintf(stderr, "contract: %s:%d: %s\n", __FILE__, __LINE__, #condition);      \
        }                                                                                  \
    } while (0)

#define CHECK_STATUS(call, expected)                                                       \
    do {                                                                                   \
        ZerogStatus got_ = (call);                                                         \
        if (got_ == (expected)) {                                                          \
            passed++;                                                                      \
        } else {                                                                           \
            failed++;                                                                      \
            fprintf(stderr, "contract: %s:%d: %s returned %u (%s), expected %s\n", __FILE__, \
                    __LINE__, #call, (unsigned)got_, zerog_status_message(got_), #expected); \
        }                                                                                  \
    } while (0)

static ZerogModelF64 model;

static void reference_at_rest(ZerogReferenceF64 *r, uint32_t kind) {
    memset(r, 0, sizeof *r);
    r->kind = kind;
    for (int i = 0; i < ZEROG_DOF; i++) r->position[i] = zerog_seq_offset[i];
}

static void default_gains(ZerogVsGainsF64 *g, ZerogSafetyF64 *s) {
    memset(g, 0, sizeof *g);
    for (int i = 0; i < ZEROG_DOF; i++) {
        g->kp[i] = zerog_seq_kp[i];
        g->kd[i] = zerog_seq_kd[i];
        g->upsilon[i] = zerog_seq_upsilon[i];
        g->boundary_layer[i] = zerog_seq_boundary_layer[i];
        s->torque_limit[i] = zerog_seq_torque_limit[i];
        s->torque_rate_limit[i] = INFINITY;
    }
    s->fault_torque = ZEROG_FAULT_TORQUE_HOLD_LAST;
}

static void state(double *q, double *qd, int step) {
    for (int i = 0; i < ZEROG_DOF; i++) {
        q[i] = zerog_seq_q[step][i];
        qd[i] = zerog_seq_qd[step][i];
    }
}

static void check_identity_and_messages(void) {
    CHECK(zerog_dof() == ZEROG_DOF);
    CHECK(strcmp(zerog_status_message(ZEROG_STATUS_OK), "ok") == 0);
    CHECK(strcmp(zerog_status_message(99), "unknown status") == 0);
    for (unsigned s = 0; s < 32; s++) CHECK(zerog_status_message(s) != NULL);
}

static void check_model(void) {
    double parameters[ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF], gravity[3] = {0, 0, -9.81};
    for (int k = 0; k < ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF; k++) parameters[k] = zerog_seq_parameters[k];
    CHECK_STATUS(zerog_model_f64_init(NULL), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_model_f64_init_parameters(&model, NULL, gravity), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_model_f64_init_parameters(&model, parameters, NULL), ZEROG_STATUS_NULL_POINTER);
    parameters[0] = -1; /* a negative mass */
    CHECK_STATUS(zerog_model_f64_init_parameters(&model, parameters, gravity), ZEROG_STATUS_INVALID_MODEL);
    parameters[0] = zerog_seq_parameters[0];
    gravity[2] = NAN;
    CHECK_STATUS(zerog_model_f64_init_parameters(&model, parameters, gravity), ZEROG_STATUS_INVALID_MODEL);
    /* A failed init leaves the model uninitialised. */
    double q[ZEROG_DOF] = {0}, tau[ZEROG_DOF];
    CHECK_STATUS(zerog_model_f64_gravity_torque(&model, q, tau), ZEROG_STATUS_NOT_INITIALISED);

    /* In space (gravity zero) the gravity torque is exactly zero. */
    gravity[2] = 0;
    CHECK_STATUS(zerog_model_f64_init_parameters(&model, parameters, gravity), ZEROG_STATUS_OK);
    double qd[ZEROG_DOF], qdd[ZEROG_DOF] = {0}, id[ZEROG_DOF];
    state(q, qd, 40);
    CHECK_STATUS(zerog_model_f64_gravity_torque(&model, q, tau), ZEROG_STATUS_OK);
    int zero = 1;
    for (int i = 0; i < ZEROG_DOF; i++) zero &= tau[i] == 0.0;
    CHECK(zero);

    /* Ground: equation (1) at rest is the gravity torque. */
    gravity[2] = -9.81;
    CHECK_STATUS(zerog_model_f64_init_parameters(&model, parameters, gravity), ZEROG_STATUS_OK);
    double rest[ZEROG_DOF] = {0};
    CHECK_STATUS(zerog_model_f64_gravity_torque(&model, q, tau), ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_model_f64_inverse_dynamics(&model, q, rest, qdd, id), ZEROG_STATUS_OK);
    int close = 1, nonzero = 0;
    for (int i = 0; i < ZEROG_DOF; i++) {
        close &= fabs(id[i] - tau[i]) <= 1e-9 * (1 + fabs(tau[i]));
        nonzero |= fabs(tau[i]) > 1.0;
    }
    CHECK(close);
    CHECK(nonzero);
    /* Moving, friction and Coriolis make it differ; and the output may alias an input. */
    double alias[ZEROG_DOF];
    memcpy(alias, qd, sizeof alias);
    CHECK_STATUS(zerog_model_f64_inverse_dynamics(&model, q, qd, qdd, id), ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_model_f64_inverse_dynamics(&model, q, alias, qdd, alias), ZEROG_STATUS_OK);
    CHECK(memcmp(alias, id, sizeof id) == 0);
    CHECK(memcmp(id, tau, sizeof id) != 0);

    /* The URDF's own model initialises too. */
    static ZerogModelF64 urdf;
    CHECK_STATUS(zerog_model_f64_init(&urdf), ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_model_f64_gravity_torque(&urdf, q, tau), ZEROG_STATUS_OK);
}

static void check_pointers_and_storage(void) {
    static ZerogVsF64 vs, zeroed;
    static ZerogVsF64 garbage;
    ZerogReferenceF64 reference;
    ZerogVsGainsF64 gains;
    ZerogSafetyF64 safety;
    reference_at_rest(&reference, ZEROG_REFERENCE_KIND_HOLD);
    default_gains(&gains, &safety);
    double q[ZEROG_DOF], qd[ZEROG_DOF], tau[ZEROG_DOF];
    state(q, qd, 50);

    CHECK_STATUS(zerog_vs_f64_init(NULL, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_vs_f64_init(&vs, NULL, 0, &reference, &gains, &safety), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, NULL, &gains, &safety), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, NULL, &safety), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, NULL), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_OK);

    CHECK_STATUS(zerog_vs_f64_step(NULL, 1e-3, q, qd, tau, NULL), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, NULL, qd, tau, NULL), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, NULL, tau, NULL), ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, qd, NULL, NULL), ZEROG_STATUS_NULL_POINTER);

    /* Misaligned arrays and storage. */
    static uint64_t buffer[2 * ZEROG_DOF + 1];
    double *odd = (double *)((char *)buffer + 1);
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, odd, qd, tau, NULL), ZEROG_STATUS_MISALIGNED);
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, qd, odd, NULL), ZEROG_STATUS_MISALIGNED);
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, qd, tau, (ZerogStepReport *)((char *)buffer + 2)),
                 ZEROG_STATUS_MISALIGNED);
    static uint64_t big[ZEROG_VS_F64_WORDS + 1];
    CHECK_STATUS(zerog_vs_f64_step((ZerogVsF64 *)((char *)big + 4), 1e-3, q, qd, tau, NULL),
                 ZEROG_STATUS_MISALIGNED);

    /* A refused step wrote nothing. */
    for (int i = 0; i < ZEROG_DOF; i++) tau[i] = 12345.0;
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, NULL, tau, NULL), ZEROG_STATUS_NULL_POINTER);
    CHECK(tau[0] == 12345.0 && tau[ZEROG_DOF - 1] == 12345.0);

    /* Uninitialised (zeroed, garbage) and mistyped storage are refused. */
    memset(&garbage, 0xab, sizeof garbage);
    CHECK_STATUS(zerog_vs_f64_step(&zeroed, 1e-3, q, qd, tau, NULL), ZEROG_STATUS_NOT_INITIALISED);
    CHECK_STATUS(zerog_vs_f64_step(&garbage, 1e-3, q, qd, tau, NULL), ZEROG_STATUS_NOT_INITIALISED);
    CHECK_STATUS(zerog_vs_f64_reset(&zeroed), ZEROG_STATUS_NOT_INITIALISED);
    CHECK_STATUS(zerog_pd_plus_f64_step((ZerogPdPlusF64 *)&vs, 1e-3, q, qd, tau, NULL),
                 ZEROG_STATUS_NOT_INITIALISED);
    CHECK_STATUS(zerog_vs_f32_step((ZerogVsF32 *)&vs, 1e-3f, (float *)q, (float *)qd, (float *)tau, NULL),
                 ZEROG_STATUS_NOT_INITIALISED);
    CHECK_STATUS(zerog_vs_f64_init(&vs, (ZerogModelF64 *)&zeroed, 0, &reference, &gains, &safety),
                 ZEROG_STATUS_NOT_INITIALISED);

    /* The report pointer may be null; a valid step then works. */
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_OK);
    ZerogStatus s = zerog_vs_f64_step(&vs, 1e-3, q, qd, tau, NULL);
    CHECK(s == ZEROG_STATUS_OK || s == ZEROG_STATUS_LIMITED);
}

static void check_configuration(void) {
    static ZerogVsF64 vs;
    static ZerogCascadeF64 cascade;
    ZerogReferenceF64 reference;
    ZerogVsGainsF64 gains;
    ZerogSafetyF64 safety;
    double q[ZEROG_DOF], qd[ZEROG_DOF], tau[ZEROG_DOF];
    state(q, qd, 50);
    reference_at_rest(&reference, ZEROG_REFERENCE_KIND_HOLD);
    default_gains(&gains, &safety);

    gains.kp[3] = -1;
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_INVALID_CONFIG);
    /* The failed init left the object refused, not holding a half-made controller. */
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, qd, tau, NULL), ZEROG_STATUS_NOT_INITIALISED);
    gains.kp[3] = zerog_seq_kp[3];
    gains.boundary_layer[0] = NAN;
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_INVALID_CONFIG);
    gains.boundary_layer[0] = zerog_seq_boundary_layer[0];
    safety.torque_limit[2] = 0;
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_INVALID_CONFIG);
    safety.torque_limit[2] = zerog_seq_torque_limit[2];
    safety.fault_torque = 9;
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_UNKNOWN_ENUM_VALUE);
    safety.fault_torque = ZEROG_FAULT_TORQUE_ZERO;
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 7, &reference, &gains, &safety), ZEROG_STATUS_UNKNOWN_ENUM_VALUE);
    reference.kind = 42;
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_UNKNOWN_ENUM_VALUE);
    reference.kind = ZEROG_REFERENCE_KIND_QUINTIC; /* duration 0 */
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_INVALID_CONFIG);
    reference.duration = 2.0;
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_OK);
    reference.kind = ZEROG_REFERENCE_KIND_FOURIER; /* fundamental 0 */
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_INVALID_CONFIG);
    reference.kind = ZEROG_REFERENCE_KIND_HOLD;
    reference.position[1] = INFINITY;
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_INVALID_CONFIG);
    reference.position[1] = zerog_seq_offset[1];

    ZerogCascadeGainsF64 cg;
    memset(&cg, 0, sizeof cg);
    cg.velocity_feedforward = 5;
    CHECK_STATUS(zerog_cascade_f64_init(&cascade, &model, 0, &reference, &cg, &safety),
                 ZEROG_STATUS_UNKNOWN_ENUM_VALUE);
    cg.velocity_feedforward = ZEROG_VELOCITY_FEEDFORWARD_OFF;
    cg.derivative_filter_time = -1;
    CHECK_STATUS(zerog_cascade_f64_init(&cascade, &model, 0, &reference, &cg, &safety), ZEROG_STATUS_INVALID_CONFIG);
    cg.derivative_filter_time = 0;
    CHECK_STATUS(zerog_cascade_f64_init(&cascade, &model, 0, &reference, &cg, &safety), ZEROG_STATUS_OK);

    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_vs_f64_set_time(&vs, NAN), ZEROG_STATUS_INVALID_CONFIG);
    CHECK_STATUS(zerog_vs_f64_set_time(&vs, 3.5), ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_vs_f64_set_desired(&vs, q, qd, qd), ZEROG_STATUS_NOT_EXTERNAL_REFERENCE);
}

static void check_faults(void) {
    static ZerogVsF64 vs;
    ZerogReferenceF64 reference;
    ZerogVsGainsF64 gains;
    ZerogSafetyF64 safety;
    double q[ZEROG_DOF], qd[ZEROG_DOF], tau[ZEROG_DOF], held[ZEROG_DOF];
    ZerogStepReport report;
    reference_at_rest(&reference, ZEROG_REFERENCE_KIND_HOLD);
    default_gains(&gains, &safety);
    state(q, qd, 60);
    CHECK_STATUS(zerog_vs_f64_init(&vs, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_OK);
    ZerogStatus s = zerog_vs_f64_step(&vs, 1e-3, q, qd, held, &report);
    CHECK(s == ZEROG_STATUS_OK || s == ZEROG_STATUS_LIMITED);
    CHECK(report.fault_joint == ZEROG_NO_JOINT);

    qd[4] = NAN;
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, qd, tau, &report), ZEROG_STATUS_FAULT_NON_FINITE_VELOCITY);
    CHECK(report.fault_joint == 4);
    CHECK(memcmp(tau, held, sizeof tau) == 0); /* HOLD_LAST */
    /* Latched: good measurements do not clear it, and the first fault stays the cause. */
    qd[4] = 0;
    CHECK_STATUS(zerog_vs_f64_step(&vs, 0.0, q, qd, tau, &report), ZEROG_STATUS_FAULT_NON_FINITE_VELOCITY);
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, qd, tau, &report), ZEROG_STATUS_FAULT_NON_FINITE_VELOCITY);
    CHECK_STATUS(zerog_vs_f64_reset(&vs), ZEROG_STATUS_OK);
    s = zerog_vs_f64_step(&vs, 1e-3, q, qd, tau, &report);
    CHECK(s == ZEROG_STATUS_OK || s == ZEROG_STATUS_LIMITED);
    CHECK_STATUS(zerog_vs_f64_step(&vs, NAN, q, qd, tau, &report), ZEROG_STATUS_FAULT_NON_FINITE_PERIOD);
    CHECK(report.fault_joint == ZEROG_NO_JOINT);
    CHECK_STATUS(zerog_vs_f64_reset(&vs), ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_vs_f64_step(&vs, -1e-3, q, qd, tau, &report), ZEROG_STATUS_FAULT_NON_POSITIVE_PERIOD);
    CHECK_STATUS(zerog_vs_f64_reset(&vs), ZEROG_STATUS_OK);
    q[2] = INFINITY;
    CHECK_STATUS(zerog_vs_f64_step(&vs, 1e-3, q, qd, tau, &report), ZEROG_STATUS_FAULT_NON_FINITE_POSITION);
    CHECK(report.fault_joint == 2);

    /* Saturation shows in the status and the mask. */
    static ZerogVsF64 tight;
    for (int i = 0; i < ZEROG_DOF; i++) safety.torque_limit[i] = 1e-3;
    state(q, qd, 60);
    CHECK_STATUS(zerog_vs_f64_init(&tight, &model, 0, &reference, &gains, &safety), ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_vs_f64_step(&tight, 1e-3, q, qd, tau, &report), ZEROG_STATUS_LIMITED);
    CHECK(report.saturated == (1u << ZEROG_DOF) - 1);
    CHECK(fabs(tau[0]) == 1e-3);
}

/* An external reference fed with the hold position gives the hold controller's torques, bit
 * for bit; the torque output may alias the position input. */
static void check_external_reference_and_aliasing(void) {
    static ZerogPdPlusF64 hold, external, aliased;
    ZerogReferenceF64 hold_reference, external_reference;
    ZerogPdPlusGainsF64 gains;
    ZerogSafetyF64 safety;
    ZerogVsGainsF64 vs_gains;
    default_gains(&vs_gains, &safety);
    memcpy(gains.kp, vs_gains.kp, sizeof gains.kp);
    memcpy(gains.kd, vs_gains.kd, sizeof gains.kd);
    reference_at_rest(&hold_reference, ZEROG_REFERENCE_KIND_HOLD);
    reference_at_rest(&external_reference, ZEROG_REFERENCE_KIND_EXTERNAL);
    for (int i = 0; i < ZEROG_DOF; i++) external_reference.position[i] = 0; /* overwritten below */
    CHECK_STATUS(zerog_pd_plus_f64_init(&hold, &model, 0, &hold_reference, &gains, &safety), ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_pd_plus_f64_init(&external, &model, 0, &external_reference, &gains, &safety),
                 ZEROG_STATUS_OK);
    CHECK_STATUS(zerog_pd_plus_f64_init(&aliased, &model, 0, &hold_reference, &gains, &safety), ZEROG_STATUS_OK);
    double position[ZEROG_DOF], zero[ZEROG_DOF] = {0}, bad[ZEROG_DOF] = {0};
    for (int i = 0; i < ZEROG_DOF; i++) position[i] = zerog_seq_offset[i];
    bad[3] = NAN;
    CHECK_STATUS(zerog_pd_plus_f64_set_desired(&external, position, zero, bad), ZEROG_STATUS_INVALID_CONFIG);
    CHECK_STATUS(zerog_pd_plus_f64_set_desired(&external, position, zero, zero), ZEROG_STATUS_OK);
    int same = 1, aliased_same = 1;
    for (int k = 0; k < 20; k++) {
        double q[ZEROG_DOF], qd[ZEROG_DOF], a[ZEROG_DOF], b[ZEROG_DOF];
        state(q, qd, k);
        zerog_pd_plus_f64_step(&hold, 1e-3, q, qd, a, NULL);
        zerog_pd_plus_f64_step(&external, 1e-3, q, qd, b, NULL);
        same &= memcmp(a, b, sizeof a) == 0;
        zerog_pd_plus_f64_step(&aliased, 1e-3, q, qd, q, NULL);
        aliased_same &= memcmp(a, q, sizeof a) == 0;
    }
    CHECK(same);
    CHECK(aliased_same);
}

#define REAL double
#define FN(kind, op) zerog_##kind##_f64_##op
#define TY(name) Zerog##name##F64
#include "paths.inc"
#undef REAL
#undef FN
#undef TY

#define REAL float
#define FN(kind, op) zerog_##kind##_f32_##op
#define TY(name) Zerog##name##F32
#include "paths.inc"
#undef REAL
#undef FN
#undef TY

int check_contract(void) {
    check_identity_and_messages();
    check_model();
    check_pointers_and_storage();
    check_configuration();
    check_faults();
    check_external_reference_and_aliasing();
    zerog_check_f64_init_parameters();
    zerog_check_f32_init_parameters();
    fprintf(stderr, "ffi contract: %d passed, %d failed\n", passed, failed);
    return failed;
}
