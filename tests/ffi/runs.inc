/* The runs of the host C test for one scalar, through the C ABI only. Included by ffi_test.c
 * once per scalar with REAL (double or float), NAME ("f64" or "f32"), FN(kind, op) naming a
 * function (zerog_vs_f64_init, ...), TY(Name) naming a type (ZerogVsF64, ...) and
 * PRINT_BITS(x) printing a value's bit pattern. Keep the runs in step with RUNS in
 * crates/ffi/src/bin/reference/runs.rs: a run missing on one side shows as a diff. */

static void FN(fill, reference)(TY(Reference) *r) {
    memset(r, 0, sizeof *r);
    r->kind = ZEROG_REFERENCE_KIND_FOURIER;
    r->fundamental = (REAL)zerog_seq_fundamental;
    for (int i = 0; i < ZEROG_DOF; i++) {
        r->position[i] = (REAL)zerog_seq_offset[i];
        for (int l = 0; l < ZEROG_FOURIER_HARMONICS; l++) {
            r->a[i][l] = (REAL)zerog_seq_fourier_a[i][l];
            r->b[i][l] = (REAL)zerog_seq_fourier_b[i][l];
        }
    }
}

static void FN(fill, safety)(TY(Safety) *s) {
    for (int i = 0; i < ZEROG_DOF; i++) {
        s->torque_limit[i] = (REAL)zerog_seq_torque_limit[i];
        s->torque_rate_limit[i] = (REAL)zerog_seq_torque_rate_limit[i];
    }
    s->fault_torque = ZEROG_FAULT_TORQUE_HOLD_LAST;
}

static int FN(init, model)(TY(Model) *model) {
    REAL parameters[ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF], gravity[3];
    for (int k = 0; k < ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF; k++) parameters[k] = (REAL)zerog_seq_parameters[k];
    for (int k = 0; k < 3; k++) gravity[k] = (REAL)zerog_seq_gravity[k];
    return (int)FN(model, init_parameters)(model, parameters, gravity);
}

static void FN(print, line)(const char *run, int step, ZerogStatus status, const ZerogStepReport *report,
                            const REAL *torque) {
    printf("%s %s %d %u %x %x %x", run, NAME, step, (unsigned)status, (unsigned)report->saturated,
           (unsigned)report->rate_limited, (unsigned)report->fault_joint);
    for (int i = 0; i < ZEROG_DOF; i++) PRINT_BITS(torque[i]);
    printf("\n");
}

/* Steps one initialised controller through the stored sequence: the events, the measured
 * state, and one output line per step. */
#define RUN_SEQUENCE(KIND, CONTROLLER, RUN)                                                    \
    for (int k = 0; k < ZEROG_SEQ_STEPS; k++) {                                                \
        REAL q[ZEROG_DOF], qd[ZEROG_DOF], torque[ZEROG_DOF];                                   \
        ZerogStepReport report;                                                                \
        if (zerog_seq_event[k] == ZEROG_SEQ_EVENT_RESET) FN(KIND, reset)(CONTROLLER);          \
        for (int i = 0; i < ZEROG_DOF; i++) {                                                  \
            q[i] = (REAL)zerog_seq_q[k][i];                                                    \
            qd[i] = (REAL)zerog_seq_qd[k][i];                                                  \
        }                                                                                      \
        if (zerog_seq_event[k] == ZEROG_SEQ_EVENT_NAN_POSITION) q[0] = (REAL)NAN;              \
        ZerogStatus status = FN(KIND, step)(CONTROLLER, (REAL)zerog_seq_period[k], q, qd,      \
                                            torque, &report);                                  \
        FN(print, line)(RUN, k, status, &report, torque);                                      \
    }

/* Every run in RUNS order; 0 if every init succeeded. */
static int FN(all, runs)(void) {
    static TY(Model) model;
    static TY(PdPlus) pd_plus;
    static TY(Vs) vs;
    static TY(Cascade) cascade;
    static TY(ComputedTorque) computed_torque;
    TY(Reference) reference;
    TY(Safety) safety;
    int failures = 0;
    FN(fill, reference)(&reference);
    FN(fill, safety)(&safety);
    if (FN(init, model)(&model) != ZEROG_STATUS_OK) {
        fprintf(stderr, "%s: model init failed\n", NAME);
        return 1;
    }

    TY(PdPlusGains) pd = {0};
    TY(VsGains) vs_gains = {0};
    for (int i = 0; i < ZEROG_DOF; i++) {
        pd.kp[i] = vs_gains.kp[i] = (REAL)zerog_seq_kp[i];
        pd.kd[i] = vs_gains.kd[i] = (REAL)zerog_seq_kd[i];
        vs_gains.upsilon[i] = (REAL)zerog_seq_upsilon[i];
        vs_gains.boundary_layer[i] = (REAL)zerog_seq_boundary_layer[i];
    }
    TY(VsGains) vs_sign_gains = vs_gains;
    for (int i = 0; i < ZEROG_DOF; i++) vs_sign_gains.boundary_layer[i] = 0;
    TY(CascadeGains) cascade_gains = {0};
    for (int i = 0; i < ZEROG_DOF; i++) {
        cascade_gains.position_kp[i] = (REAL)zerog_seq_position_kp[i];
        cascade_gains.position_kd[i] = (REAL)zerog_seq_position_kd[i];
        cascade_gains.velocity_kp[i] = (REAL)zerog_seq_velocity_kp[i];
        cascade_gains.velocity_kd[i] = (REAL)zerog_seq_velocity_kd[i];
    }
    cascade_gains.derivative_filter_time = (REAL)zerog_seq_derivative_filter_time;
    cascade_gains.velocity_feedforward = ZEROG_VELOCITY_FEEDFORWARD_DESIRED;
    TY(ComputedTorqueGains) ct = {0};
    for (int i = 0; i < ZEROG_DOF; i++) {
        ct.kp[i] = (REAL)zerog_seq_ct_kp[i];
        ct.kd[i] = (REAL)zerog_seq_ct_kd[i];
    }

#define INIT(KIND, CONTROLLER, MODE, GAINS)                                                    \
    if (FN(KIND, init)(CONTROLLER, &model, MODE, &reference, GAINS, &safety) != ZEROG_STATUS_OK) { \
        fprintf(stderr, "%s: %s init failed\n", NAME, #CONTROLLER);                            \
        failures++;                                                                            \
    }
    INIT(pd_plus, &pd_plus, ZEROG_GRAVITY_MODE_GROUND, &pd)
    RUN_SEQUENCE(pd_plus, &pd_plus, "pd_plus")
    INIT(vs, &vs, ZEROG_GRAVITY_MODE_GROUND, &vs_gains)
    RUN_SEQUENCE(vs, &vs, "vs")
    INIT(vs, &vs, ZEROG_GRAVITY_MODE_GROUND, &vs_sign_gains)
    RUN_SEQUENCE(vs, &vs, "vs_sign")
    INIT(vs, &vs, ZEROG_GRAVITY_MODE_SPACE, &vs_gains)
    RUN_SEQUENCE(vs, &vs, "vs_space")
    INIT(cascade, &cascade, ZEROG_GRAVITY_MODE_GROUND, &cascade_gains)
    RUN_SEQUENCE(cascade, &cascade, "cascade")
    INIT(computed_torque, &computed_torque, ZEROG_GRAVITY_MODE_GROUND, &ct)
    RUN_SEQUENCE(computed_torque, &computed_torque, "computed_torque")
#undef INIT
    return failures;
}

#undef RUN_SEQUENCE
