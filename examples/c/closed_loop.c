/* The adaptive GMS compensator (in double and in single precision) and a PID, called from C through frictionlab.h, each closing the loop
 * around a plant written in C (plant.h) on a triangle, sampled at 10 kHz with a differenced velocity.
 * Prints each one's RMS tracking error over the last 2 s of a 60 s run, and their ratio. The adaptive
 * compensator runs twice: stepped whole, and as a drive that writes its output first would run it
 * (the force from fl_adaptive_gms_step_deferred_checked, the plant, then fl_adaptive_gms_finish);
 * the two must agree to the last bit.
 *
 *   cc -O2 -I crates/frictionlab-ffi/include examples/c/closed_loop.c \
 *      target/release/libfrictionlab_ffi.a -lm -lpthread -ldl -o closed_loop && ./closed_loop
 */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include "frictionlab.h"
#include "plant.h"

#define TS 1e-4
#define T_END 60.0
#define SUBSTEPS 10

/* +-2 mm/s legs reversing every 0.5 s, blended at 0.1 m/s^2 (as fl.Triangle) */
static FlSetpoint triangle(double t) {
    const double speed = 2e-3, half = 0.5, accel = 0.1, blend = speed / accel;
    double period = 2 * half, tau = fmod(t, period);
    /* velocity: +speed on the first half, -speed on the second, ramps of +-accel centred on each reversal */
    double v, a;
    double d0 = tau < half ? tau : tau - half;   /* time since the last reversal */
    double sign = tau < half ? 1.0 : -1.0;
    if (t < 0.5 * blend) { v = accel * t; a = accel; }                       /* start from rest */
    else if (d0 < 0.5 * blend && t > half) { v = sign * accel * d0; a = sign * accel; }   /* after a reversal */
    else if (half - d0 < 0.5 * blend) { v = sign * accel * (half - d0); a = -sign * accel; } /* before the next */
    else { v = sign * speed; a = 0.0; }
    FlSetpoint r = {0.0, v, a};
    return r;
}

typedef double (*StepFn)(void *, const FlMeasurement *, const FlSetpoint *);

/* the force first, the learning after the plant: the deferred pair, or NULL */
typedef struct {
    int (*step)(void *, const FlMeasurement *, const FlSetpoint *, double *);
    int (*finish)(void *);
} Deferred;

static double run(void *mem, StepFn step, const Deferred *deferred, const char *name) {
    Plant p;
    plant_init(&p);
    double x_ref = 0.0, x_prev = 0.0, sum = 0.0;
    long n = (long)(T_END / TS + 0.5), counted = 0;
    for (long k = 0; k <= n; k++) {
        double t = k * TS;
        FlSetpoint r = triangle(t);
        r.x_m = x_ref;
        FlMeasurement m = {t, p.x, k == 0 ? 0.0 : (p.x - x_prev) / TS};
        x_prev = p.x;
        double u;
        int status = deferred ? deferred->step(mem, &m, &r, &u) : (u = step(mem, &m, &r), fl_last_status(mem));
        if (status != FL_STATUS_OK) {
            fprintf(stderr, "%s: step %ld: %s\n", name, k, fl_status_message(status));
            exit(1);
        }
        if (t >= T_END - 2.0) { double e = x_ref - p.x; sum += e * e; counted++; }
        for (int j = 0; j < SUBSTEPS; j++) plant_substep(&p, u, TS / SUBSTEPS);
        if (deferred && (status = deferred->finish(mem)) != FL_STATUS_OK) {
            fprintf(stderr, "%s: finish %ld: %s\n", name, k, fl_status_message(status));
            exit(1);
        }
        /* the reference position: the integral of its velocity (trapezoidal over the sample) */
        x_ref += 0.5 * TS * (r.v_m_per_s + triangle(t + TS).v_m_per_s);
    }
    return sqrt(sum / counted);
}

int main(void) {
    /* caller memory, 16-byte aligned, of the size the library asks for */
    void *adaptive = aligned_alloc(16, (fl_adaptive_gms_size() + 15) / 16 * 16);
    void *pid = aligned_alloc(16, (fl_pid_size() + 15) / 16 * 16);
    int s1 = fl_adaptive_gms_init_paper(adaptive, fl_adaptive_gms_size(), TS);
    int s2 = fl_pid_init(pid, fl_pid_size(), 4e4, 4e5, 200.0, TS);
    if (s1 != FL_STATUS_OK || s2 != FL_STATUS_OK) {
        fprintf(stderr, "init: %s / %s\n", fl_status_message(s1), fl_status_message(s2));
        return 1;
    }
    /* the same compensator in single precision (a drive with an f32 FPU) */
    void *adaptive32 = aligned_alloc(16, (fl_adaptive_gms_f32_size() + 15) / 16 * 16);
    FlAdaptiveGmsDesign design;
    fl_adaptive_gms_design_paper(&design);
    int s3 = fl_adaptive_gms_f32_init(adaptive32, fl_adaptive_gms_f32_size(), &design, TS);
    if (s3 != FL_STATUS_OK) { fprintf(stderr, "init f32: %s\n", fl_status_message(s3)); return 1; }
    double e_adaptive = run(adaptive, fl_adaptive_gms_step, NULL, "adaptive");
    double e_adaptive32 = run(adaptive32, fl_adaptive_gms_f32_step, NULL, "adaptive f32");
    double e_pid = run(pid, fl_pid_step, NULL, "pid");
    /* the same compensator, learning after the plant step */
    void *later = aligned_alloc(16, (fl_adaptive_gms_size() + 15) / 16 * 16);
    if (fl_adaptive_gms_init_paper(later, fl_adaptive_gms_size(), TS) != FL_STATUS_OK) return 1;
    const Deferred pair = {fl_adaptive_gms_step_deferred_checked, fl_adaptive_gms_finish};
    double e_later = run(later, NULL, &pair, "adaptive, deferred");
    FlAdaptiveGmsEstimates est_later;
    fl_adaptive_gms_estimates(later, &est_later);
    FlAdaptiveGmsEstimates est;
    fl_adaptive_gms_estimates(adaptive, &est);
    printf("RMS error over the last 2 s of %g s on the triangle: adaptive %.3e m, PID %.3e m, PID/adaptive %.1f\n",
           T_END, e_adaptive, e_pid, e_pid / e_adaptive);
    printf("adaptive estimates: m %.4f kg, beta_1 %.4f N, k_1 %.0f N/m\n", est.mass_kg, est.beta[0],
           est.stiffness_n_per_m[0]);
    printf("single precision: adaptive %.3e m, f32/f64 %.3f\n", e_adaptive32, e_adaptive32 / e_adaptive);
    if (e_later != e_adaptive || est_later.mass_kg != est.mass_kg || est_later.beta[0] != est.beta[0]
        || est_later.stiffness_n_per_m[0] != est.stiffness_n_per_m[0]) {
        fprintf(stderr, "deferred learning differs: %.17g against %.17g m\n", e_later, e_adaptive);
        return 1;
    }
    printf("learning after the plant step (step_deferred, then finish): the same error and estimates, bit for bit\n");
    free(later);
    free(adaptive32);
    free(adaptive);
    free(pid);
    return 0;
}
