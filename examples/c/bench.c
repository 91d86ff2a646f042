/* The cost per call of each controller's step from C, on the host (docs/embedded.md, "Cost").
 * A 0.5 Hz sine stream with reversals, replayed 20 times; the best of 5 repetitions. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "frictionlab.h"

#define N 100000

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

typedef double (*StepFn)(void *, const FlMeasurement *, const FlSetpoint *);

static double per_call(void *mem, StepFn step, const FlMeasurement *m, const FlSetpoint *r) {
    double best = 1e30, sink = 0.0;
    for (int rep = 0; rep < 5; rep++) {
        double t0 = now();
        for (int k = 0; k < N; k++) sink += step(mem, &m[k], &r[k]);
        double dt = (now() - t0) / N;
        if (dt < best) best = dt;
    }
    if (!isfinite(sink)) printf("(non-finite)\n");
    return best * 1e9;
}

int main(void) {
    FlMeasurement *m = malloc(N * sizeof *m);
    FlSetpoint *r = malloc(N * sizeof *r);
    for (int k = 0; k < N; k++) {
        double t = k * 1e-4, w = 2 * M_PI * 0.5;
        r[k] = (FlSetpoint){1e-3 * sin(w * t), 1e-3 * w * cos(w * t), -1e-3 * w * w * sin(w * t)};
        m[k] = (FlMeasurement){t, r[k].x_m - 2e-7 * sin(3 * w * t), r[k].v_m_per_s - 2e-7 * 3 * w * cos(3 * w * t)};
    }
    void *ad = aligned_alloc(16, (fl_adaptive_gms_size() + 15) / 16 * 16);
    void *pid = aligned_alloc(16, (fl_pid_size() + 15) / 16 * 16);
    void *mb = aligned_alloc(16, (fl_model_based_size() + 15) / 16 * 16);
    void *ad32 = aligned_alloc(16, (fl_adaptive_gms_f32_size() + 15) / 16 * 16);
    FlAdaptiveGmsDesign design;
    fl_adaptive_gms_design_paper(&design);
    FlModelBasedParams p = {1.0, 200.0, 0.0, 0, 4, {1e4, 7e3, 5e3, 3e3}, {0.25, 0.25, 0.25, 0.25}, 24.0, 0.0,
                            0.2, 1.05, 9.8e-4, 0.78};
    if (fl_adaptive_gms_init_paper(ad, fl_adaptive_gms_size(), 1e-4) || fl_pid_init(pid, fl_pid_size(), 4e4, 4e5, 200, 1e-4)
        || fl_model_based_init(mb, fl_model_based_size(), &p, 1e-4)
        || fl_adaptive_gms_f32_init(ad32, fl_adaptive_gms_f32_size(), &design, 1e-4)) {
        fprintf(stderr, "init failed\n");
        return 1;
    }
    printf("ns per call: adaptive %.1f, adaptive f32 %.1f, model-based %.1f, PID %.1f (state: %zu, %zu, %zu, %zu bytes)\n",
           per_call(ad, fl_adaptive_gms_step, m, r), per_call(ad32, fl_adaptive_gms_f32_step, m, r),
           per_call(mb, fl_model_based_step, m, r), per_call(pid, fl_pid_step, m, r), fl_adaptive_gms_size(),
           fl_adaptive_gms_f32_size(), fl_model_based_size(), fl_pid_size());
    return 0;
}
