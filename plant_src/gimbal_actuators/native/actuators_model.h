/*
 * The actuators in C (actuators_model.c), the physics of ActuatorsC.fmu:
 * plain C, no FMI types (docs/NATIVE.md). ActuatorsParams, its defaults,
 * the friction models' values and the inputs' and outputs' indices come
 * from actuators_params.h, generated from gimbal_actuators' tables.
 */
#ifndef ACTUATORS_MODEL_H
#define ACTUATORS_MODEL_H

#include <stddef.h>

#include "actuators_params.h"

/* One axis' constants (params.axis_params without the shared ones). */
typedef struct {
    double R, L, Km, Kb, T_peak, T_fric_motor, sigma0_motor, ripple_pct, ripple_cycles;
    double Tc, Ts, vs, delta, sigma0, sigma1, sigma2;
} ActuatorsAxis;

/* One axis' state, as model.py's [i, xi, V, zb, zm]: current A, current-loop
   integrator V, last voltage V, bearing and motor bristle deflections rad. */
typedef struct {
    double i, xi, V, zb, zm;
} ActuatorsState;

/* Everything a step uses and changes: copied whole as the FMU state. */
typedef struct {
    ActuatorsAxis axis[2];              /* [outer, inner] */
    double V_supply, loop_hz, bw_hz;    /* V, Hz, Hz */
    int friction;                       /* ACTUATORS_FRICTION_MODEL_* */
    ActuatorsState x[2];
    double h;                           /* s, the step the substeps and gains below are for; 0: none yet */
    long long n;                        /* current-loop periods per step */
    double gains[2][3];                 /* per axis: a, kp, ki_h (motor.py current_pi_gains) */
    double y[ACTUATORS_N_OUTPUTS];      /* the last outputs */
} ActuatorsModel;

/* The number of bad parameters, listed in `why` as "name: message; ..." with
   params.validate's names, messages and order. */
int actuators_check(const ActuatorsParams *p, char *why, size_t size);

/* A model at rest (zero states) for valid parameters `p`; its outputs are those
   of zero angles and rates (model.py ActuatorModel()). */
void actuators_init(ActuatorsModel *m, const ActuatorsParams *p);

/* The last outputs (model.py observe: the inputs enter at the next step). */
void actuators_observe(ActuatorsModel *m, double t, const double *u, double *y);

/* Both axes from t over h > 0 (s) with the inputs u held: the outputs at t + h (model.py step). */
void actuators_step(ActuatorsModel *m, double t, double h, const double *u, double *y);

#endif
