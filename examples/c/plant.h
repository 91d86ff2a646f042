/* A simple plant in plain C: a 1 kg mass under the paper's four-block GMS friction
 * (k = 1e4, 7e3, 5e3, 3e3 N/m, alpha = 0.25 each, C = 24 N/s, s(v) = 0.2 + 0.85 exp(-(|v|/9.8e-4)^0.78) N),
 * integrated by semi-implicit Euler in fixed sub-steps. Not frictionlab's event-locating integrator:
 * a plant such as a drive engineer would write to try a controller. */
#ifndef FL_EXAMPLE_PLANT_H
#define FL_EXAMPLE_PLANT_H
#include <math.h>

#define PLANT_BLOCKS 4

typedef struct {
    double x, v;
    double f[PLANT_BLOCKS];
    int stick[PLANT_BLOCKS];
} Plant;

static const double PLANT_K[PLANT_BLOCKS] = {1e4, 7e3, 5e3, 3e3};
static const double PLANT_ALPHA = 0.25, PLANT_C = 24.0, PLANT_MASS = 1.0;

static double plant_stribeck(double v) {
    return 0.2 + 0.85 * exp(-pow(fabs(v) / 9.8e-4, 0.78));
}

static void plant_init(Plant *p) {
    p->x = p->v = 0.0;
    for (int i = 0; i < PLANT_BLOCKS; i++) { p->f[i] = 0.0; p->stick[i] = 1; }
}

/* One sub-step of h seconds under the force u. */
static void plant_substep(Plant *p, double u, double h) {
    double friction = 0.0;
    for (int i = 0; i < PLANT_BLOCKS; i++) friction += p->f[i];
    double v_old = p->v;
    p->v += h * (u - friction) / PLANT_MASS;
    p->x += h * p->v;
    double s = plant_stribeck(p->v);
    for (int i = 0; i < PLANT_BLOCKS; i++) {
        double threshold = PLANT_ALPHA * s;
        if (p->stick[i]) {
            p->f[i] += PLANT_K[i] * p->v * h;
            if (fabs(p->f[i]) > threshold) { p->stick[i] = 0; p->f[i] = copysign(threshold, p->f[i]); }
        } else {
            if (v_old * p->v <= 0.0) { p->stick[i] = 1; continue; }
            double dir = p->v > 0 ? 1.0 : -1.0;
            p->f[i] += h * dir * PLANT_C * (PLANT_ALPHA - p->f[i] * dir / s);
        }
    }
}
#endif
