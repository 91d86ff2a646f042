/* The bare cost of fmi2DoStep: an FMU's binary loaded with dlopen and stepped from C (no Python), as
 * a C importer would (benchmarks/fmu_cost.py compiles and runs it).
 *   fmu_step UNZIPPED_DIR GUID STEPS STEP_S */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef void (*logger_t)(void *, const char *, int, const char *, const char *, ...);
typedef struct { logger_t logger; void *alloc; void *free; void *step_finished; void *env; } callbacks_t;

static void logger(void *env, const char *name, int status, const char *cat, const char *msg, ...) {
    (void)env; (void)status; (void)cat;
    fprintf(stderr, "%s: %s\n", name, msg);
}

int main(int argc, char **argv) {
    if (argc != 5) { fprintf(stderr, "usage: fmu_step DIR GUID STEPS STEP_S\n"); return 2; }
    char so[4096], res[4096];
    snprintf(so, sizeof so, "%s/binaries/linux64/frictionlab_fmu.so", argv[1]);
    snprintf(res, sizeof res, "file://%s/resources", argv[1]);
    long steps = atol(argv[3]);
    double h = atof(argv[4]);
    void *lib = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 1; }
    void *(*inst)(const char *, int, const char *, const char *, const callbacks_t *, int, int) = dlsym(lib, "fmi2Instantiate");
    int (*setup)(void *, int, double, double, int, double) = dlsym(lib, "fmi2SetupExperiment");
    int (*enter)(void *) = dlsym(lib, "fmi2EnterInitializationMode");
    int (*exit_)(void *) = dlsym(lib, "fmi2ExitInitializationMode");
    int (*set_real)(void *, const unsigned *, size_t, const double *) = dlsym(lib, "fmi2SetReal");
    int (*get_real)(void *, const unsigned *, size_t, double *) = dlsym(lib, "fmi2GetReal");
    int (*do_step)(void *, double, double, int) = dlsym(lib, "fmi2DoStep");
    void (*free_)(void *) = dlsym(lib, "fmi2FreeInstance");
    callbacks_t cb = {logger, NULL, NULL, NULL, NULL};
    void *c = inst("bench", 1, argv[2], res, &cb, 0, 0);
    if (!c) return 1;
    setup(c, 0, 0.0, 0.0, 0, 0.0);
    enter(c);
    if (exit_(c) != 0) return 1;
    const unsigned u_vr = 0, x_vr = 1;
    double best = 1e300, x = 0.0;
    for (int round = 0; round < 5; round++) {
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (long k = 0; k < steps; k++) {
            double u = 1.2 * ((k / 500) % 2 ? -1.0 : 1.0);
            set_real(c, &u_vr, 1, &u);
            if (do_step(c, (round * steps + k) * h, h, 1) != 0) return 1;
            get_real(c, &x_vr, 1, &x);
        }
        clock_gettime(CLOCK_MONOTONIC, &b);
        double s = (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
        if (s < best) best = s;
    }
    printf("%.6e\n", best / steps);
    fprintf(stderr, "x at the end: %g\n", x);
    free_(c);
    return 0;
}
