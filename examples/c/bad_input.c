/* Every misuse of the C ABI gets a status code (tests/test_ffi.py runs this; exit 0 = all as expected). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "frictionlab.h"

static int failures = 0;
#define EXPECT(call, want) do { int got_ = (call); if (got_ != (want)) { \
    fprintf(stderr, "%s:%d: %s gave %d (%s), expected %d\n", __FILE__, __LINE__, #call, got_, \
            fl_status_message(got_), (want)); failures++; } } while (0)

int main(void) {
    size_t n = fl_adaptive_gms_size();
    unsigned char *raw = aligned_alloc(16, n + 32);
    void *mem = raw;
    FlMeasurement m = {0.0, 0.0, 0.0};
    FlSetpoint r = {1e-6, 0.0, 0.0};
    double u = 123.0;

    /* init: null, too small, misaligned, bad sample period, bad gains */
    EXPECT(fl_adaptive_gms_init_paper(NULL, n, 1e-4), FL_STATUS_NULL_POINTER);
    EXPECT(fl_adaptive_gms_init_paper(mem, n - 1, 1e-4), FL_STATUS_MEMORY_TOO_SMALL);
    EXPECT(fl_adaptive_gms_init_paper(raw + 8, n, 1e-4), FL_STATUS_MISALIGNED);
    EXPECT(fl_adaptive_gms_init_paper(mem, n, 0.0), FL_STATUS_INVALID_PARAMETER);
    EXPECT(fl_adaptive_gms_init_paper(mem, n, -1e-4), FL_STATUS_INVALID_PARAMETER);
    EXPECT(fl_adaptive_gms_init_paper(mem, n, NAN), FL_STATUS_INVALID_PARAMETER);
    FlAdaptiveGmsDesign d;
    EXPECT(fl_adaptive_gms_design_paper(&d), FL_STATUS_OK);
    d.kappa = NAN;
    EXPECT(fl_adaptive_gms_init(mem, n, &d, 1e-4), FL_STATUS_INVALID_PARAMETER);
    EXPECT(fl_adaptive_gms_design_paper(&d), FL_STATUS_OK);
    d.gamma_slip_shape = 7;
    EXPECT(fl_adaptive_gms_init(mem, n, &d, 1e-4), FL_STATUS_INVALID_PARAMETER);
    EXPECT(fl_adaptive_gms_init(mem, n, NULL, 1e-4), FL_STATUS_NULL_POINTER);
    EXPECT(fl_pid_init(mem, fl_pid_size(), -1.0, 0.0, 0.0, 1e-4), FL_STATUS_INVALID_PARAMETER);
    EXPECT(fl_pid_init(mem, fl_pid_size(), 1.0, INFINITY, 0.0, 1e-4), FL_STATUS_INVALID_PARAMETER);

    /* a step on memory that holds no instance, or another kind */
    memset(raw, 0, n);
    EXPECT(fl_adaptive_gms_step_checked(mem, &m, &r, &u), FL_STATUS_NOT_INITIALISED);
    EXPECT(fl_last_status(mem), FL_STATUS_NOT_INITIALISED);
    EXPECT(fl_pid_init(mem, fl_pid_size(), 4e4, 0.0, 200.0, 1e-4), FL_STATUS_OK);
    EXPECT(fl_adaptive_gms_step_checked(mem, &m, &r, &u), FL_STATUS_NOT_INITIALISED);

    /* a good instance: null arguments, a non-finite measurement (held, state unchanged) */
    EXPECT(fl_adaptive_gms_init_paper(mem, n, 1e-4), FL_STATUS_OK);
    EXPECT(fl_adaptive_gms_step_checked(NULL, &m, &r, &u), FL_STATUS_NULL_POINTER);
    EXPECT(fl_adaptive_gms_step_checked(mem, NULL, &r, &u), FL_STATUS_NULL_POINTER);
    EXPECT(fl_adaptive_gms_step_checked(mem, &m, NULL, &u), FL_STATUS_NULL_POINTER);
    EXPECT(fl_adaptive_gms_step_checked(mem, &m, &r, &u), FL_STATUS_OK);
    double held = u;
    FlMeasurement bad = {1e-4, NAN, 0.0};
    EXPECT(fl_adaptive_gms_step_checked(mem, &bad, &r, &u), FL_STATUS_NON_FINITE_INPUT);
    if (u != held) { fprintf(stderr, "a non-finite measurement must hold the last force\n"); failures++; }
    EXPECT(fl_last_status(mem), FL_STATUS_NON_FINITE_INPUT);
    FlSetpoint bad_r = {INFINITY, 0.0, 0.0};
    EXPECT(fl_adaptive_gms_step_checked(mem, &m, &bad_r, &u), FL_STATUS_NON_FINITE_INPUT);
    EXPECT(fl_adaptive_gms_step_checked(mem, &m, &r, &u), FL_STATUS_OK);
    EXPECT(fl_last_status(mem), FL_STATUS_OK);
    FlAdaptiveGmsEstimates e;
    EXPECT(fl_adaptive_gms_estimates(mem, NULL), FL_STATUS_NULL_POINTER);
    EXPECT(fl_adaptive_gms_estimates(mem, &e), FL_STATUS_OK);
    if (e.blocks != 4 || e.order != 4 || e.mass_kg <= 0.0) { fprintf(stderr, "estimates\n"); failures++; }

    /* a measurement so large that the output overflows: faulted, the last finite force held */
    held = u;
    FlMeasurement huge = {2e-4, -1e300, 0.0};
    EXPECT(fl_adaptive_gms_step_checked(mem, &huge, &r, &u), FL_STATUS_FAULTED);
    if (u != held) { fprintf(stderr, "a fault must hold the last finite force\n"); failures++; }
    EXPECT(fl_adaptive_gms_step_checked(mem, &m, &r, &u), FL_STATUS_FAULTED);
    EXPECT(fl_adaptive_gms_init_paper(mem, n, 1e-4), FL_STATUS_OK);
    EXPECT(fl_adaptive_gms_step_checked(mem, &m, &r, &u), FL_STATUS_OK);

    /* the deferred pair: the same checks; finish on nothing pending is fine. The overflow above is
       in the learning, so the deferred step returns the law's (finite) force and finish finds the
       fault; the instance is then faulted as before */
    EXPECT(fl_adaptive_gms_finish(NULL), FL_STATUS_NULL_POINTER);
    EXPECT(fl_adaptive_gms_step_deferred_checked(mem, NULL, &r, &u), FL_STATUS_NULL_POINTER);
    EXPECT(fl_adaptive_gms_step_deferred_checked(mem, &bad, &r, &u), FL_STATUS_NON_FINITE_INPUT);
    EXPECT(fl_adaptive_gms_step_deferred_checked(mem, &m, &r, &u), FL_STATUS_OK);
    EXPECT(fl_adaptive_gms_finish(mem), FL_STATUS_OK);
    EXPECT(fl_adaptive_gms_finish(mem), FL_STATUS_OK);
    EXPECT(fl_adaptive_gms_step_deferred_checked(mem, &huge, &r, &u), FL_STATUS_OK);
    EXPECT(fl_adaptive_gms_finish(mem), FL_STATUS_FAULTED);
    held = u;
    EXPECT(fl_adaptive_gms_step_deferred_checked(mem, &m, &r, &u), FL_STATUS_FAULTED);
    if (u != held) { fprintf(stderr, "a faulted instance must hold the last finite force\n"); failures++; }
    EXPECT(fl_adaptive_gms_finish(mem), FL_STATUS_FAULTED);
    EXPECT(fl_adaptive_gms_f32_finish(mem), FL_STATUS_NOT_INITIALISED);
    memset(raw, 0, n);
    EXPECT(fl_adaptive_gms_finish(mem), FL_STATUS_NOT_INITIALISED);
    EXPECT(fl_adaptive_gms_init_paper(mem, n, 1e-4), FL_STATUS_OK);

    /* the model-based compensator: bad parameters */
    FlModelBasedParams p = {1.0, 200.0, 0.0, 0, 1, {1e4}, {1.0}, 24.0, 0.0, 0.2, 1.05, 9.8e-4, 0.78};
    void *mb = aligned_alloc(16, (fl_model_based_size() + 15) / 16 * 16);
    EXPECT(fl_model_based_init(mb, fl_model_based_size(), &p, 1e-4), FL_STATUS_OK);
    EXPECT(fl_model_based_step_checked(mb, &m, &r, &u), FL_STATUS_OK);
    p.alpha[0] = 0.5; /* sum of alpha != 1 */
    EXPECT(fl_model_based_init(mb, fl_model_based_size(), &p, 1e-4), FL_STATUS_INVALID_PARAMETER);
    p.alpha[0] = 1.0;
    p.blocks = 9;
    EXPECT(fl_model_based_init(mb, fl_model_based_size(), &p, 1e-4), FL_STATUS_INVALID_PARAMETER);
    p.blocks = 1;
    p.drive = 3;
    EXPECT(fl_model_based_init(mb, fl_model_based_size(), &p, 1e-4), FL_STATUS_INVALID_PARAMETER);

    if (fl_status_message(-99) == NULL || fl_status_message(FL_STATUS_OK) == NULL) failures++;
    free(raw);
    free(mb);
    if (failures) { fprintf(stderr, "%d failures\n", failures); return 1; }
    printf("every misuse gave its status\n");
    return 0;
}
