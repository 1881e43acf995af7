/* A minimal FMI 2.0 co-simulation host with no Python, for tests and benchmarks of lvtorsion FMUs.
 *
 *   fmi_c_host run    BINARY GUID RESOURCE_URI STEP NOUT < inputs   # one input per line; prints the outputs
 *                                                                     # (value references 1..NOUT) per step
 *   fmi_c_host cycles BINARY GUID RESOURCE_URI STEP NOUT N < inputs # N times in one process: instantiate,
 *                                                                     # set up, initialize, run the inputs,
 *                                                                     # terminate, free; prints the last
 *                                                                     # step's outputs of every cycle
 *   fmi_c_host time   BINARY GUID RESOURCE_URI STEPS NOUT           # prints seconds per step (set/step/get)
 */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c, fmi2String m, ...) {
    (void)e; (void)n; (void)s; (void)c;
    fprintf(stderr, "%s\n", m);
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name); if (!name) return 2;
#define MAX_OUTPUTS 256

int main(int argc, char **argv) {
    int timing = argc == 7 && strcmp(argv[1], "time") == 0;
    int cycling = argc == 8 && strcmp(argv[1], "cycles") == 0;
    if (!timing && !cycling && !(argc == 7 && strcmp(argv[1], "run") == 0)) {
        fprintf(stderr, "usage: see the header of fmi_c_host.c\n");
        return 1;
    }
    void *lib = dlopen(argv[2], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 1; }
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2DoStep) LOAD(fmi2GetReal)
    LOAD(fmi2Terminate) LOAD(fmi2FreeInstance)
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    int n_out = atoi(argv[6]);
    int cycles = cycling ? atoi(argv[7]) : 1;
    if (n_out < 1 || n_out > MAX_OUTPUTS || cycles < 1) return 1;
    double h = timing ? 1e-4 : atof(argv[5]), y[MAX_OUTPUTS];
    long steps = timing ? atol(argv[5]) : 0, capacity = 1024;
    double *u = (double *)malloc((size_t)capacity * sizeof(double));
    if (timing) {
        u = (double *)realloc(u, (size_t)(steps > 0 ? steps : 1) * sizeof(double));
        for (long k = 0; k < steps; k++) u[k] = 1e5 * sin(2 * M_PI * 40 * k * h);
    } else {
        double value;
        while (scanf("%lf", &value) == 1) { /* every cycle replays the same inputs */
            if (steps == capacity) u = (double *)realloc(u, (size_t)(capacity *= 2) * sizeof(double));
            u[steps++] = value;
        }
    }
    fmi2ValueReference in = 0, out[MAX_OUTPUTS];
    for (int i = 0; i < n_out; i++) out[i] = (fmi2ValueReference)(i + 1);
    for (int cycle = 0; cycle < cycles; cycle++) {
        fmi2Component c = fmi2Instantiate("host", fmi2CoSimulation, argv[3], argv[4], &cb, fmi2False, fmi2True);
        if (!c) return 3;
        fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (long k = 0; k < steps; k++) {
            fmi2SetReal(c, &in, 1, &u[k]);
            if (fmi2DoStep(c, k * h, h, fmi2True) != fmi2OK) return 4;
            fmi2GetReal(c, out, (size_t)n_out, y);
            if (!timing && (!cycling || k == steps - 1))
                for (int i = 0; i < n_out; i++) printf("%.17g%c", y[i], i == n_out - 1 ? '\n' : ' ');
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        if (timing) printf("%.9g\n", ((t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec)) / steps);
        fmi2Terminate(c);
        fmi2FreeInstance(c);
    }
    free(u);
    dlclose(lib);
    return 0;
}
