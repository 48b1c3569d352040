/*
 * Native doStep timing through the FMI 2.0 C ABI (docs/performance.md, "Through the C ABI").
 *
 * usage: dostep_timing LIBRARY GUID ENVIRONMENT [RUNS] [WARMUP] [STEPS]
 *
 * ENVIRONMENT is the aerobot's `environment` parameter: 1 builtin, 2 inputs. Each run
 * instantiates the FMU (resource location $FMU_RESOURCES, a file: URI of the extracted
 * FMU's resources folder, needed for the Venus FMU's preset; unset: NULL, the Nevada
 * defaults and the library's baked shape table), flies
 * WARMUP (3600) untimed steps of 1 s (the ascent, into cruise), saves the FMU state there
 * and then times STEPS (3600) steps of 1 s for each case, restoring the cruise state before
 * each case:
 *
 *   held       doStep only, inputs held
 *   held+get   doStep, then one fmi2GetReal of 10 outputs
 *   change     one input changed before every doStep: E_ir_down alternately times 1.001
 *              and its value (environment = inputs), or vent_cmd alternately 0.001 and 0
 *              (environment = builtin, where the sun and flux inputs are not read)
 *   change+get the same, then the fmi2GetReal of 10 outputs
 *
 * With NOUT=n (1..10) in the environment the +get cases read the first n of those outputs (NOUT=1:
 * z alone, what a master recording one state output reads).
 *
 * Prints the mean per step of each run and the median over RUNS (5) runs, in microseconds
 * (CLOCK_MONOTONIC). Build: cc -O2 -o dostep_timing benches/dostep_timing.c -ldl
 *
 * With PER_STEP=1 in the environment each doStep is timed alone and a run's number is the median
 * over its STEPS doSteps (less the clock's own cost), not the mean; the +get cases are then the
 * same as the cases without.
 *
 * Instruction counts of the timed loops only (repeatable on a loaded machine):
 *   valgrind --tool=callgrind --toggle-collect='timed_case*' ./dostep_timing LIB GUID ENV 1
 * once with each case selected by CASE=0..3 in the environment (all four otherwise).
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "../tests/c/fmu_loader.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

enum { NCASES = 4, MAXRUNS = 64 };
static const char *CASES[NCASES] = {"held", "held+get", "change", "change+get"};

/* z, v_z, T_ZP, T_SP, m_ZP, m_SP, P_atm, T_atm, free_lift, F_drag_z: outputs a master reads. */
static const fmi2ValueReference outs[10] = {200, 201, 214, 215, 220, 221, 230, 231, 240, 242};

/* The timed loop of one case (not inlined: callgrind's --toggle-collect counts it alone). It
 * takes the three functions, not the library, so that no load of a pointer is counted. */
__attribute__((noinline)) static void timed_case(fmi2Component c, fmi2DoStepTYPE *do_step, fmi2GetRealTYPE *get_real,
                                                 fmi2SetRealTYPE *set_real, int get, int change, int environment,
                                                 fmi2ValueReference changed_vr, double base, double t,
                                                 long steps, size_t nout) {
    double v[10];
    for (long i = 0; i < steps; i++, t += 1.0) {
        if (change) {
            double u = environment == 2 ? (i % 2 ? base : base * 1.001) : (i % 2 ? 0.0 : 0.001);
            CHECK(set_real(c, &changed_vr, 1, &u));
        }
        CHECK(do_step(c, t, 1.0, 1));
        if (get) CHECK(get_real(c, outs, nout, v));
    }
}

/* PER_STEP: each doStep timed alone (the input set before it untimed); returns the median of
 * the STEPS durations less the median of an empty timed interval (the clock's own cost). */
static double per_step_median(fmi2Component c, fmi2DoStepTYPE *do_step, fmi2SetRealTYPE *set_real, int change,
                              int environment, fmi2ValueReference changed_vr, double base, double t, long steps) {
    double *d = malloc(sizeof(double) * (size_t)steps), *e = malloc(sizeof(double) * (size_t)steps);
    for (long i = 0; i < steps; i++, t += 1.0) {
        if (change) {
            double u = environment == 2 ? (i % 2 ? base : base * 1.001) : (i % 2 ? 0.0 : 0.001);
            CHECK(set_real(c, &changed_vr, 1, &u));
        }
        double t0 = now();
        CHECK(do_step(c, t, 1.0, 1));
        double t1 = now();
        d[i] = t1 - t0;
        e[i] = now() - t1;
    }
    qsort(d, (size_t)steps, sizeof(double), cmp);
    qsort(e, (size_t)steps, sizeof(double), cmp);
    double m = (d[steps / 2] - e[steps / 2]) * 1e6;
    free(d);
    free(e);
    return m;
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: %s LIBRARY GUID ENVIRONMENT(1 builtin, 2 inputs) [RUNS] [WARMUP] [STEPS]\n",
                argv[0]);
        return 1;
    }
    const char *guid = argv[2];
    int environment = atoi(argv[3]);
    int runs = argc > 4 ? atoi(argv[4]) : 5;
    long warmup = argc > 5 ? atol(argv[5]) : 3600;
    long steps = argc > 6 ? atol(argv[6]) : 3600;
    if (runs < 1 || runs > MAXRUNS || steps < 1 || warmup < 0 || (environment != 1 && environment != 2)) {
        fprintf(stderr, "error: bad arguments\n");
        return 1;
    }
    fmu_library f;
    if (!fmu_load(&f, argv[1])) return 2;
    fmu_log_from = fmi2Discard;

    size_t nout = getenv("NOUT") ? (size_t)atoi(getenv("NOUT")) : 10;
    if (nout < 1 || nout > 10) {
        fprintf(stderr, "error: NOUT must be 1..10\n");
        return 1;
    }
    const fmi2ValueReference env_vr = 104;
    const fmi2ValueReference changed_vr = environment == 2 ? 6 /* E_ir_down */ : 2 /* vent_cmd */;
    double per_step[NCASES][MAXRUNS];
    double z_end[NCASES] = {0};

    fmi2CallbackFunctions cb = {fmu_logger, calloc, free, NULL, NULL};
    for (int r = 0; r < runs; r++) {
        fmi2Component c = f.Instantiate("timing", 1 /* fmi2CoSimulation */, guid, getenv("FMU_RESOURCES"), &cb, 0, 0);
        if (!c) {
            fprintf(stderr, "error: fmi2Instantiate returned NULL\n");
            return 3;
        }
        CHECK(f.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
        CHECK(f.SetInteger(c, &env_vr, 1, &environment));
        CHECK(f.EnterInitializationMode(c));
        CHECK(f.ExitInitializationMode(c));
        double t = 0.0;
        for (long i = 0; i < warmup; i++, t += 1.0) CHECK(f.DoStep(c, t, 1.0, 1));
        double base = 0.0;
        if (environment == 2) CHECK(f.GetReal(c, &changed_vr, 1, &base));
        fmi2FMUstate cruise = NULL;
        CHECK(f.GetFMUstate(c, &cruise));
        const char *only = getenv("CASE");
        for (int k = 0; k < NCASES; k++) {
            if (only && atoi(only) != k) continue;
            CHECK(f.SetFMUstate(c, cruise));
            if (getenv("PER_STEP")) {
                per_step[k][r] = per_step_median(c, f.DoStep, f.SetReal, k >= 2, environment, changed_vr, base, t, steps);
            } else {
                double t0 = now();
                timed_case(c, f.DoStep, f.GetReal, f.SetReal, k == 1 || k == 3, k >= 2, environment, changed_vr, base,
                           t, steps, nout);
                per_step[k][r] = (now() - t0) / steps * 1e6;
            }
            CHECK(f.GetReal(c, outs, 1, &z_end[k]));
        }
        CHECK(f.FreeFMUstate(c, &cruise));
        f.FreeInstance(c);
    }
    printf("environment = %s, %d runs, %ld warm-up steps, %ld timed steps of 1 s\n",
           environment == 1 ? "builtin" : "inputs", runs, warmup, steps);
    const char *only = getenv("CASE");
    for (int k = 0; k < NCASES; k++) {
        if (only && atoi(only) != k) continue;
        printf("%-11s us/step:", CASES[k]);
        for (int r = 0; r < runs; r++) printf(" %.3f", per_step[k][r]);
        qsort(per_step[k], (size_t)runs, sizeof(double), cmp);
        printf("  median %.3f  (z at the end %.17g m)\n", per_step[k][runs / 2], z_end[k]);
    }
    return 0;
}
