/* zerog_*_init_parameters against zerog_model_*_init_parameters + zerog_*_init, for one scalar:
 * the same controller, so every step of the stored sequence gives the same torques (bit for
 * bit), status and report, for every controller kind; and the refusals of the new entry
 * point. Included by contract.c once per scalar with REAL (double or float), FN(kind, op)
 * naming a function and TY(Name) naming a type. */

/* Steps `a` and `b` (two controllers of kind KIND) through the stored sequence; `same` stays
 * 1 while every step agrees. */
#define SAME_STEPS(KIND, a, b, same)                                                           \
    for (int k = 0; k < ZEROG_SEQ_STEPS; k++) {                                                \
        REAL q[ZEROG_DOF], qd[ZEROG_DOF], ta[ZEROG_DOF], tb[ZEROG_DOF];                        \
        ZerogStepReport ra, rb;                                                                \
        if (zerog_seq_event[k] == ZEROG_SEQ_EVENT_RESET) {                                     \
            FN(KIND, reset)(a);                                                                \
            FN(KIND, reset)(b);                                                                \
        }                                                                                      \
        for (int i = 0; i < ZEROG_DOF; i++) {                                                  \
            q[i] = (REAL)zerog_seq_q[k][i];                                                    \
            qd[i] = (REAL)zerog_seq_qd[k][i];                                                  \
        }                                                                                      \
        if (zerog_seq_event[k] == ZEROG_SEQ_EVENT_NAN_POSITION) q[0] = (REAL)NAN;              \
        ZerogStatus sa = FN(KIND, step)(a, (REAL)zerog_seq_period[k], q, qd, ta, &ra);         \
        ZerogStatus sb = FN(KIND, step)(b, (REAL)zerog_seq_period[k], q, qd, tb, &rb);         \
        same &= sa == sb && memcmp(ta, tb, sizeof ta) == 0 && ra.saturated == rb.saturated &&  \
                ra.rate_limited == rb.rate_limited && ra.fault_joint == rb.fault_joint;        \
    }

/* Both paths for kind KIND with gains GAINS, in ground and space mode. */
#define SAME_CONTROLLER(KIND, Kind, GAINS)                                                     \
    do {                                                                                       \
        static TY(Kind) a, b;                                                                  \
        for (uint32_t mode = 0; mode < 2; mode++) {                                            \
            CHECK_STATUS(FN(KIND, init)(&a, &m, mode, &reference, GAINS, &safety),             \
                         ZEROG_STATUS_OK);                                                     \
            CHECK_STATUS(FN(KIND, init_parameters)(&b, parameters, gravity, mode, &reference,  \
                                                   GAINS, &safety),                            \
                         ZEROG_STATUS_OK);                                                     \
            int same = 1;                                                                      \
            SAME_STEPS(KIND, &a, &b, same)                                                     \
            CHECK(same);                                                                       \
        }                                                                                      \
    } while (0)

static void FN(check, init_parameters)(void) {
    static TY(Model) m;
    REAL parameters[ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF], gravity[3];
    for (int k = 0; k < ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF; k++) parameters[k] = (REAL)zerog_seq_parameters[k];
    for (int k = 0; k < 3; k++) gravity[k] = (REAL)zerog_seq_gravity[k];
    CHECK_STATUS(FN(model, init_parameters)(&m, parameters, gravity), ZEROG_STATUS_OK);

    TY(Reference) reference;
    memset(&reference, 0, sizeof reference);
    reference.kind = ZEROG_REFERENCE_KIND_FOURIER;
    reference.fundamental = (REAL)zerog_seq_fundamental;
    TY(Safety) safety;
    TY(PdPlusGains) pd;
    TY(VsGains) vs_gains;
    TY(CascadeGains) cascade_gains;
    TY(ComputedTorqueGains) ct;
    memset(&cascade_gains, 0, sizeof cascade_gains);
    for (int i = 0; i < ZEROG_DOF; i++) {
        reference.position[i] = (REAL)zerog_seq_offset[i];
        for (int l = 0; l < ZEROG_FOURIER_HARMONICS; l++) {
            reference.a[i][l] = (REAL)zerog_seq_fourier_a[i][l];
            reference.b[i][l] = (REAL)zerog_seq_fourier_b[i][l];
        }
        safety.torque_limit[i] = (REAL)zerog_seq_torque_limit[i];
        safety.torque_rate_limit[i] = (REAL)zerog_seq_torque_rate_limit[i];
        pd.kp[i] = vs_gains.kp[i] = (REAL)zerog_seq_kp[i];
        pd.kd[i] = vs_gains.kd[i] = (REAL)zerog_seq_kd[i];
        vs_gains.upsilon[i] = (REAL)zerog_seq_upsilon[i];
        vs_gains.boundary_layer[i] = (REAL)zerog_seq_boundary_layer[i];
        cascade_gains.position_kp[i] = (REAL)zerog_seq_position_kp[i];
        cascade_gains.position_kd[i] = (REAL)zerog_seq_position_kd[i];
        cascade_gains.velocity_kp[i] = (REAL)zerog_seq_velocity_kp[i];
        cascade_gains.velocity_kd[i] = (REAL)zerog_seq_velocity_kd[i];
        ct.kp[i] = (REAL)zerog_seq_ct_kp[i];
        ct.kd[i] = (REAL)zerog_seq_ct_kd[i];
    }
    safety.fault_torque = ZEROG_FAULT_TORQUE_HOLD_LAST;
    cascade_gains.derivative_filter_time = (REAL)zerog_seq_derivative_filter_time;
    cascade_gains.velocity_feedforward = ZEROG_VELOCITY_FEEDFORWARD_DESIRED;

    SAME_CONTROLLER(pd_plus, PdPlus, &pd);
    SAME_CONTROLLER(vs, Vs, &vs_gains);
    SAME_CONTROLLER(cascade, Cascade, &cascade_gains);
    SAME_CONTROLLER(computed_torque, ComputedTorque, &ct);

    /* The refusals: pointers first, then the model (reported as the model's init reports
     * it), then the descriptions; a failed init leaves the storage refused. */
    static TY(Vs) vs;
    REAL q[ZEROG_DOF] = {0}, tau[ZEROG_DOF];
    CHECK_STATUS(FN(vs, init_parameters)(NULL, parameters, gravity, 0, &reference, &vs_gains, &safety),
                 ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(FN(vs, init_parameters)((TY(Vs) *)((char *)&vs + 4), parameters, gravity, 0, &reference,
                                         &vs_gains, &safety),
                 ZEROG_STATUS_MISALIGNED);
    CHECK_STATUS(FN(vs, init_parameters)(&vs, parameters, gravity, 0, &reference, &vs_gains, &safety),
                 ZEROG_STATUS_OK);
    CHECK_STATUS(FN(vs, init_parameters)(&vs, NULL, gravity, 0, &reference, &vs_gains, &safety),
                 ZEROG_STATUS_NULL_POINTER);
    CHECK_STATUS(FN(vs, step)(&vs, (REAL)1e-3, q, q, tau, NULL), ZEROG_STATUS_NOT_INITIALISED);
    CHECK_STATUS(FN(vs, init_parameters)(&vs, parameters, NULL, 0, &reference, &vs_gains, &safety),
                 ZEROG_STATUS_NULL_POINTER);
    parameters[13] = -1; /* the second link's mass */
    CHECK_STATUS(FN(vs, init_parameters)(&vs, parameters, gravity, 0, &reference, &vs_gains, &safety),
                 ZEROG_STATUS_INVALID_MODEL);
    CHECK_STATUS(FN(vs, step)(&vs, (REAL)1e-3, q, q, tau, NULL), ZEROG_STATUS_NOT_INITIALISED);
    parameters[13] = (REAL)zerog_seq_parameters[13];
    gravity[2] = (REAL)NAN;
    CHECK_STATUS(FN(vs, init_parameters)(&vs, parameters, gravity, 0, &reference, &vs_gains, &safety),
                 ZEROG_STATUS_INVALID_MODEL);
    gravity[2] = (REAL)zerog_seq_gravity[2];
    CHECK_STATUS(FN(vs, init_parameters)(&vs, parameters, gravity, 7, &reference, &vs_gains, &safety),
                 ZEROG_STATUS_UNKNOWN_ENUM_VALUE);
    vs_gains.kp[0] = -1;
    CHECK_STATUS(FN(vs, init_parameters)(&vs, parameters, gravity, 0, &reference, &vs_gains, &safety),
                 ZEROG_STATUS_INVALID_CONFIG);
    CHECK_STATUS(FN(vs, step)(&vs, (REAL)1e-3, q, q, tau, NULL), ZEROG_STATUS_NOT_INITIALISED);
    vs_gains.kp[0] = (REAL)zerog_seq_kp[0];
    CHECK_STATUS(FN(vs, init_parameters)(&vs, parameters, gravity, 0, NULL, &vs_gains, &safety),
                 ZEROG_STATUS_NULL_POINTER);
}

#undef SAME_CONTROLLER
#undef SAME_STEPS
