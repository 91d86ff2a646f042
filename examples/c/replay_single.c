/* Feeds a recorded measurement stream to a single-precision controller of the C ABI (fl_X_sp_*:
 * float in and out, the time a sample counter) and prints each force in C99's hexadecimal notation
 * (tests/test_ffi.py).
 *   replay_single pid SAMPLE_S KP KI KD < stream.csv
 *   replay_single dob SAMPLE_S KP KD MASS CUTOFF ORDER < stream.csv
 *   replay_single feedforward SAMPLE_S KP KD MASS F_C F_S V_S SHAPE VISCOUS BAND < stream.csv
 *   replay_single adaptive SAMPLE_S < stream.csv            (the paper's design)
 * stdin: a header line, then rows t,x_measured,v_measured,x_ref,v_ref,a_ref. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "frictionlab.h"

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: replay_single KIND SAMPLE_S GAINS... < stream.csv\n"); return 2; }
    const char *kind = argv[1];
    float a[12];
    for (int i = 2; i < argc && i < 14; i++) a[i - 2] = strtof(argv[i], NULL);
    size_t size;
    int s;
    void *mem;
    int k = !strcmp(kind, "pid") ? 0 : !strcmp(kind, "dob") ? 1 : !strcmp(kind, "feedforward") ? 2
          : !strcmp(kind, "adaptive") ? 3 : -1;
    const int want[] = {6, 8, 12, 3};
    if (k < 0 || argc != want[k]) { fprintf(stderr, "bad kind or number of arguments\n"); return 2; }
    size = k == 0 ? fl_pid_sp_size() : k == 1 ? fl_dob_sp_size() : k == 2 ? fl_feedforward_sp_size()
         : fl_adaptive_gms_sp_size();
    mem = aligned_alloc(16, (size + 15) / 16 * 16);
    if (k == 0) s = fl_pid_sp_init(mem, size, a[1], a[2], a[3], a[0]);
    else if (k == 1) s = fl_dob_sp_init(mem, size, a[1], a[2], a[3], a[4], (int)a[5], a[0]);
    else if (k == 2) s = fl_feedforward_sp_init(mem, size, a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[0]);
    else s = fl_adaptive_gms_sp_init_paper(mem, size, a[0]);
    if (s != FL_STATUS_OK) { fprintf(stderr, "init: %s\n", fl_status_message(s)); return 1; }
    char line[1024];
    if (!fgets(line, sizeof line, stdin)) return 1;
    double t, x, v, xr, vr, ar;
    uint32_t n = 0;
    while (scanf("%lf,%lf,%lf,%lf,%lf,%lf", &t, &x, &v, &xr, &vr, &ar) == 6) {
        FlMeasurementF32 m = {n++, (float)x, (float)v};
        FlSetpointF32 r = {(float)xr, (float)vr, (float)ar};
        float u;
        s = k == 0 ? fl_pid_sp_step_checked(mem, &m, &r, &u) : k == 1 ? fl_dob_sp_step_checked(mem, &m, &r, &u)
          : k == 2 ? fl_feedforward_sp_step_checked(mem, &m, &r, &u) : fl_adaptive_gms_sp_step_checked(mem, &m, &r, &u);
        if (s != FL_STATUS_OK) { fprintf(stderr, "step at t = %g: %s\n", t, fl_status_message(s)); return 1; }
        printf("%a\n", (double)u);
    }
    /* the statuses: a NaN input holds the last force, a null pointer is named */
    FlMeasurementF32 bad = {n, 0.0f / 0.0f, 0.0f};
    FlSetpointF32 r0 = {0.0f, 0.0f, 0.0f};
    float u;
    s = k == 0 ? fl_pid_sp_step_checked(mem, &bad, &r0, &u) : k == 1 ? fl_dob_sp_step_checked(mem, &bad, &r0, &u)
      : k == 2 ? fl_feedforward_sp_step_checked(mem, &bad, &r0, &u) : fl_adaptive_gms_sp_step_checked(mem, &bad, &r0, &u);
    fprintf(stderr, "nan: %d, last status %d\n", s, fl_last_status(mem));
    s = k == 0 ? fl_pid_sp_step_checked(mem, NULL, &r0, &u) : fl_dob_sp_step_checked(NULL, &bad, &r0, &u);
    fprintf(stderr, "null: %d\n", s);
    free(mem);
    return 0;
}
