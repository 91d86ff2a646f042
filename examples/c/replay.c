/* Feeds a recorded measurement stream to the adaptive compensator through the C ABI and prints each
 * force in C99's exact hexadecimal notation, for the bit-for-bit test (tests/test_ffi.py).
 * stdin: a header line, then rows t,x_measured,v_measured,x_ref,v_ref,a_ref; argv[1]: the sample period. */
#include <stdio.h>
#include <stdlib.h>
#include "frictionlab.h"

int main(int argc, char **argv) {
    if (argc != 2) { fprintf(stderr, "usage: replay SAMPLE_S < stream.csv\n"); return 2; }
    double ts = strtod(argv[1], NULL);
    void *mem = aligned_alloc(16, (fl_adaptive_gms_size() + 15) / 16 * 16);
    int s = fl_adaptive_gms_init_paper(mem, fl_adaptive_gms_size(), ts);
    if (s != FL_STATUS_OK) { fprintf(stderr, "init: %s\n", fl_status_message(s)); return 1; }
    char line[1024];
    if (!fgets(line, sizeof line, stdin)) return 1;
    FlMeasurement m;
    FlSetpoint r;
    while (scanf("%lf,%lf,%lf,%lf,%lf,%lf", &m.t_s, &m.x_m, &m.v_m_per_s, &r.x_m, &r.v_m_per_s, &r.a_m_per_s2) == 6) {
        double u;
        s = fl_adaptive_gms_step_checked(mem, &m, &r, &u);
        if (s != FL_STATUS_OK) { fprintf(stderr, "step at t = %g: %s\n", m.t_s, fl_status_message(s)); return 1; }
        printf("%a\n", u);
    }
    free(mem);
    return 0;
}
