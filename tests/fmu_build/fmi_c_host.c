/* A minimal FMI 2.0 co-simulation host with no Python, for tests and benchmarks of lvtorsion FMUs.
 *
 *   fmi_c_host run  BINARY GUID RESOURCE_URI STEP NOUT < inputs  # one input per line; prints the outputs
 *                                                                  # (value references 1..NOUT) per step
 *   fmi_c_host time BINARY GUID RESOURCE_URI STEPS NOUT          # prints seconds per step (set/step/get)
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

int main(int argc, char **argv) {
    if (argc != 7) { fprintf(stderr, "usage: see the header of fmi_c_host.c\n"); return 1; }
    int timing = strcmp(argv[1], "time") == 0;
    void *lib = dlopen(argv[2], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 1; }
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2DoStep) LOAD(fmi2GetReal)
    LOAD(fmi2Terminate) LOAD(fmi2FreeInstance)
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("host", fmi2CoSimulation, argv[3], argv[4], &cb, fmi2False, fmi2True);
    if (!c) return 3;
    int n_out = atoi(argv[6]);
    if (n_out < 1 || n_out > 256) return 1;
    double h = timing ? 1e-4 : atof(argv[5]), u, y[256];
    long steps = timing ? atol(argv[5]) : 0;
    fmi2ValueReference in = 0, out[256];
    for (int i = 0; i < n_out; i++) out[i] = (fmi2ValueReference)(i + 1);
    fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long k = 0; timing ? k < steps : scanf("%lf", &u) == 1; k++) {
        if (timing) u = 1e5 * sin(2 * M_PI * 40 * k * h);
        fmi2SetReal(c, &in, 1, &u);
        if (fmi2DoStep(c, k * h, h, fmi2True) != fmi2OK) return 4;
        fmi2GetReal(c, out, (size_t)n_out, y);
        if (!timing)
            for (int i = 0; i < n_out; i++) printf("%.17g%c", y[i], i == n_out - 1 ? '\n' : ' ');
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (timing) printf("%.9g\n", ((t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec)) / steps);
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    dlclose(lib);
    return 0;
}
