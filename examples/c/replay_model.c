/* Feeds a recorded measurement stream to the model-based compensator through the C ABI, over any
 * friction model of the registry, and prints each force in C99's exact hexadecimal notation (for
 * tests/test_ffi.py). stdin: one line `kind,elements,mass_kg,kappa,ki,follow,n,v_1,...,v_n` (the
 * model's values in the core's parameter order, `nan` for an optional one left out), a header line,
 * then rows t,x_measured,v_measured,x_ref,v_ref,a_ref; argv[1]: the sample period; argv[2] `split`:
 * each line also holds the command's split by role (`fl_last_split`).
 * Built with -DMODEL_HEADER='"stage.h"' (a header `frictionlab export --format c-header --name FL_STAGE`
 * wrote), the compensator is the header's `FL_STAGE_MODEL_BASED` instead (with the header's terms,
 * `fl_model_based_init_model_terms`, when it has them) and stdin starts at the header line. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "frictionlab.h"
#ifdef MODEL_HEADER
#include MODEL_HEADER
#endif

int main(int argc, char **argv) {
    if (argc != 2 && argc != 3) { fprintf(stderr, "usage: replay_model SAMPLE_S [split] < model+stream.csv\n"); return 2; }
    int split = argc == 3; /* each line: the force, then fl_last_split's feedback, feedforward, compensation */
    double ts = strtod(argv[1], NULL);
#ifdef MODEL_HEADER
    FlModelBasedModelParams p = FL_STAGE_MODEL_BASED;
#else
    FlModelBasedModelParams p;
    unsigned n;
    if (scanf("%u,%u,%lf,%lf,%lf,%u,%u", &p.model.kind, &p.model.elements, &p.mass_kg, &p.kappa,
              &p.ki_n_per_m_s, &p.follow, &n) != 7 || n > FL_MODEL_VALUES) return 2;
    for (unsigned i = 0; i < FL_MODEL_VALUES; i++) p.model.values[i] = NAN;
    for (unsigned i = 0; i < n; i++)
        if (scanf(",%lf", &p.model.values[i]) != 1) return 2;
    /* the parameter names the C ABI gives, to stderr: what a C user reads the order from */
    FlParameterInfo info;
    for (unsigned i = 0; fl_model_parameter(p.model.kind, i, &info) == FL_STATUS_OK; i++)
        fprintf(stderr, "%s%.*s", i ? "," : "", (int)info.name_len, (const char *)info.name);
    fprintf(stderr, "\n%s\n", fl_model_kind_name(p.model.kind));
#endif
    void *mem = aligned_alloc(16, (fl_model_based_size() + 15) / 16 * 16);
#ifdef FL_STAGE_HAS_TERMS
    /* the header's terms, its map read from the header's static array */
    int s = fl_model_based_init_model_terms(mem, fl_model_based_size(), &p, &FL_STAGE_TERMS, FL_STAGE_MAP_VALUES,
                                            FL_STAGE_MAP_LEN, ts);
#else
    int s = fl_model_based_init_model(mem, fl_model_based_size(), &p, ts);
#endif
    if (s != FL_STATUS_OK) { fprintf(stderr, "init: %s\n", fl_status_message(s)); return 1; }
    char line[1024];
#ifdef MODEL_HEADER
    fprintf(stderr, "%s\n", fl_model_kind_name(p.model.kind));
    if (!fgets(line, sizeof line, stdin)) return 1;
#else
    if (!fgets(line, sizeof line, stdin) || !fgets(line, sizeof line, stdin)) return 1;
#endif
    FlMeasurement m;
    FlSetpoint r;
    while (scanf("%lf,%lf,%lf,%lf,%lf,%lf", &m.t_s, &m.x_m, &m.v_m_per_s, &r.x_m, &r.v_m_per_s, &r.a_m_per_s2) == 6) {
        double u;
        s = fl_model_based_step_checked(mem, &m, &r, &u);
        if (s != FL_STATUS_OK) { fprintf(stderr, "step at t = %g: %s\n", m.t_s, fl_status_message(s)); return 1; }
        if (split) {
            FlCommandSplit c;
            if (fl_last_split(mem, &c) != FL_STATUS_OK) return 1;
            printf("%a %a %a %a\n", u, c.feedback, c.feedforward, c.compensation);
        } else {
            printf("%a\n", u);
        }
    }
    free(mem);
    return 0;
}
