/* Feeds a recorded measurement stream to the disturbance observer or the friction feed-forward through
 * the C ABI and prints each force in C99's exact hexadecimal notation, for the bit-for-bit test
 * (tests/test_ffi.py).
 *   replay_baseline dob SAMPLE_S KP KD MASS CUTOFF ORDER < stream.csv
 *   replay_baseline feedforward SAMPLE_S KP KD MASS F_C F_S V_S SHAPE VISCOUS BAND < stream.csv
 * stdin: a header line, then rows t,x_measured,v_measured,x_ref,v_ref,a_ref. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "frictionlab.h"

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: replay_baseline dob|feedforward SAMPLE_S GAINS... < stream.csv\n"); return 2; }
    int dob = strcmp(argv[1], "dob") == 0;
    if (!dob && strcmp(argv[1], "feedforward") != 0) { fprintf(stderr, "unknown kind %s\n", argv[1]); return 2; }
    if (argc != (dob ? 8 : 12)) { fprintf(stderr, "wrong number of arguments for %s\n", argv[1]); return 2; }
    double a[10];
    for (int i = 2; i < argc; i++) a[i - 2] = strtod(argv[i], NULL);
    size_t size = dob ? fl_dob_size() : fl_feedforward_size();
    void *mem = aligned_alloc(16, (size + 15) / 16 * 16);
    int s = dob ? fl_dob_init(mem, size, a[1], a[2], a[3], a[4], (int)a[5], a[0])
                : fl_feedforward_init(mem, size, a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[0]);
    if (s != FL_STATUS_OK) { fprintf(stderr, "init: %s\n", fl_status_message(s)); return 1; }
    char line[1024];
    if (!fgets(line, sizeof line, stdin)) return 1;
    FlMeasurement m;
    FlSetpoint r;
    while (scanf("%lf,%lf,%lf,%lf,%lf,%lf", &m.t_s, &m.x_m, &m.v_m_per_s, &r.x_m, &r.v_m_per_s, &r.a_m_per_s2) == 6) {
        double u;
        s = dob ? fl_dob_step_checked(mem, &m, &r, &u) : fl_feedforward_step_checked(mem, &m, &r, &u);
        if (s != FL_STATUS_OK) { fprintf(stderr, "step at t = %g: %s\n", m.t_s, fl_status_message(s)); return 1; }
        printf("%a\n", u);
    }
    free(mem);
    return 0;
}
