/* A host that misuses the FMI 2.0 API (co-simulation and Model Exchange) at random, built with the FMU's
 * own sources under AddressSanitizer and UndefinedBehaviorSanitizer (tests/fmu_build/test_fuzz.py).
 *
 *     fmi_fuzz GUID N_INPUTS N_OUTPUTS N_STATES SEQUENCES SEED
 *
 * Each sequence instantiates (sometimes wrongly; as either interface), then makes up to 80 calls drawn
 * from the whole API, both interfaces' functions, in any order, with random arguments: valid and unknown value references, NaN, infinities, zero and negative
 * steps, NULL where the standard forbids it, serialized states that are truncated, corrupted or of another
 * size. Only what a host can never do legally and a library cannot detect is left out: dangling or wild
 * pointers, arrays shorter than their count. Besides the sanitizers, it checks what the FMU promises:
 * every status is an fmi2Status; after fmi2Error every step (fmi2DoStep, fmi2EnterContinuousTimeMode,
 * fmi2CompletedIntegratorStep) is refused until fmi2Reset or fmi2SetFMUstate;
 * an output read with fmi2OK is finite while every accepted input and step was moderate; every allocation
 * is freed. Exit status 0: no finding; 1: a broken promise (printed).
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fuzz_common.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char text[2048];
    va_list args;
    (void)env; (void)name; (void)status; (void)category;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args); /* the FMU promises a message that is its own format */
    va_end(args);
}

int main(int argc, char **argv) {
    const char *guid;
    long sequences, sequence;
    fmi2CallbackFunctions callbacks = {logger, allocate, release, NULL, NULL};
    fmi2CallbackFunctions no_memory = {logger, NULL, NULL, NULL, NULL};
    double *x;
    if (argc != 7) {
        fprintf(stderr, "usage: fmi_fuzz GUID N_INPUTS N_OUTPUTS N_STATES SEQUENCES SEED\n");
        return 2;
    }
    guid = argv[1];
    n_inputs = (unsigned)atoi(argv[2]);
    n_outputs = (unsigned)atoi(argv[3]);
    n_states = (unsigned)atoi(argv[4]);
    sequences = atol(argv[5]);
    rng_state = 0x9E3779B97F4A7C15ULL ^ (uint64_t)atoll(argv[6]);
    x = (double *)calloc(n_states + 1, sizeof(double)); /* the host's state vector */
    for (sequence = 0; sequence < sequences; sequence++) {
        fmi2Component c;
        fmi2Type type = pick(2) ? fmi2CoSimulation : fmi2ModelExchange;
        fmi2FMUstate saved = NULL;
        fmi2Byte *blob = NULL;
        size_t blob_size = 0;
        int in_error = 0, saved_wild = 0, call = 0, calls = 1 + (int)pick(80);
        switch (pick(20)) { /* wrong instantiations: NULL, nothing to free */
        case 0:
            PROMISE(!fmi2Instantiate("x", fmi2CoSimulation, "not-the-guid", "", &callbacks, 0, 1), "wrong GUID");
            continue;
        case 1:
            PROMISE(!fmi2Instantiate("x", (fmi2Type)7, guid, "", &callbacks, 0, 1), "unknown type instantiated");
            continue;
        case 2:
            PROMISE(!fmi2Instantiate("x", fmi2CoSimulation, guid, "", NULL, 0, 1), "NULL callbacks");
            PROMISE(!fmi2Instantiate("x", fmi2CoSimulation, guid, "", &no_memory, 0, 1), "no allocator");
            PROMISE(!fmi2Instantiate("x", fmi2CoSimulation, NULL, "", &callbacks, 0, 1), "NULL GUID");
            continue;
        default: break;
        }
        c = fmi2Instantiate(pick(4) ? "fuzz" : NULL, type, guid, NULL, &callbacks, 0, pick(2));
        PROMISE(c != NULL, "instantiation failed");
        if (!c) continue;
        wild = 0;
        for (call = 0; call < calls; call++) {
            fmi2Status s = fmi2OK;
            fmi2ValueReference vr[3];
            fmi2Real values[3];
            fmi2Integer ints[3] = {0, 0, 0};
            fmi2Boolean bools[3] = {0, 0, 0};
            fmi2String strings[3] = {NULL, NULL, NULL};
            size_t i, n = pick(4);
            int is_step = 0, clears_error = 0;
            for (i = 0; i < 3; i++) {
                vr[i] = any_vr();
                values[i] = any_value();
            }
            switch (pick(40)) {
            case 0: s = fmi2SetupExperiment(c, pick(2), any_value(), pick(3) ? 0.0 : any_value(), pick(2), any_value()); break;
            case 1: case 2: s = fmi2EnterInitializationMode(c); break;
            case 3: case 4: s = fmi2ExitInitializationMode(c); break;
            case 5: s = fmi2Terminate(c); break;
            case 6: s = fmi2Reset(c); clears_error = 1; wild = 0; break;
            case 7: case 8: case 9: case 10: {
                double h = any_step();
                is_step = 1;
                s = fmi2DoStep(c, pick(6) ? uniform(0.0, 10.0) : any_value(), h, pick(2));
                if (s == fmi2OK && h > 1.0) wild = 1;
                break;
            }
            case 11: case 12: case 13: {
                int null_array = pick(8) == 0 && n > 0;
                if (pick(3)) vr[0] = pick(n_inputs);
                s = fmi2SetReal(c, null_array ? NULL : vr, n, null_array && pick(2) ? NULL : values);
                if (s == fmi2OK)
                    for (i = 0; i < n; i++) if (fabs(values[i]) > 1e100) wild = 1;
                break;
            }
            case 14: case 15: case 16: {
                int null_array = pick(8) == 0 && n > 0;
                for (i = 0; i < n; i++) values[i] = 12345.0;
                s = fmi2GetReal(c, null_array ? NULL : vr, n, values);
                if (s == fmi2OK && !wild)
                    for (i = 0; i < n; i++) PROMISE(isfinite(values[i]), "fmi2GetReal gave %g for vr %u", values[i], vr[i]);
                break;
            }
            case 17:
                switch (pick(6)) {
                case 0: s = fmi2GetInteger(c, vr, n, ints); break;
                case 1: s = fmi2SetInteger(c, vr, n, ints); break;
                case 2: s = fmi2GetBoolean(c, vr, n, bools); break;
                case 3: s = fmi2SetBoolean(c, vr, n, bools); break;
                case 4: s = fmi2GetString(c, vr, n, strings); break;
                default: s = fmi2SetString(c, vr, n, strings); break;
                }
                break;
            case 18:
                s = fmi2GetFMUstate(c, pick(10) ? &saved : NULL);
                if (s == fmi2OK) saved_wild = wild;
                break;
            case 19:
                s = fmi2SetFMUstate(c, pick(6) ? saved : NULL);
                if (s == fmi2OK) {
                    clears_error = 1;
                    wild = saved_wild;
                }
                break;
            case 20: s = fmi2FreeFMUstate(c, pick(8) ? &saved : NULL); break;
            case 21: {
                size_t size = 0;
                s = fmi2SerializedFMUstateSize(c, saved, pick(8) ? &size : NULL);
                if (s == fmi2OK && size > 0 && saved) {
                    size_t asked = pick(3) ? size : (pick(2) ? size - 1 : 0);
                    release(blob);
                    blob = (fmi2Byte *)allocate(1, size + 16);
                    blob_size = size;
                    s = fmi2SerializeFMUstate(c, saved, pick(10) ? blob : NULL, asked);
                }
                break;
            }
            case 22: {
                fmi2FMUstate fresh = NULL;
                size_t size = blob_size;
                fmi2Byte *bytes = blob;
                if (blob && pick(2)) { /* corrupt a copy: a byte in the header or in the values */
                    bytes = (fmi2Byte *)allocate(1, blob_size + 16);
                    memcpy(bytes, blob, blob_size);
                    bytes[pick((unsigned)blob_size)] ^= (fmi2Byte)(1 + pick(255));
                }
                if (pick(4) == 0) size = pick(2) ? (size ? size - 1 : 0) : size + 8;
                s = fmi2DeSerializeFMUstate(c, pick(10) ? bytes : NULL, bytes ? size : 0, pick(10) ? &fresh : NULL);
                if (fresh) fmi2FreeFMUstate(c, &fresh);
                if (bytes != blob) release(bytes);
                break;
            }
            case 23: {
                fmi2String categories[2] = {"logStatusError", pick(2) ? "logNonsense" : NULL};
                s = fmi2SetDebugLogging(c, pick(2), pick(3), pick(8) ? categories : NULL);
                break;
            }
            case 24: {
                fmi2Real r = 0.0;
                fmi2Status st = fmi2OK;
                fmi2Integer k = 0;
                fmi2Boolean b = 0;
                fmi2String text = NULL;
                switch (pick(5)) {
                case 0: s = fmi2GetRealStatus(c, (fmi2StatusKind)pick(4), pick(6) ? &r : NULL); break;
                case 1: s = fmi2GetStatus(c, (fmi2StatusKind)pick(4), &st); break;
                case 2: s = fmi2GetIntegerStatus(c, (fmi2StatusKind)pick(4), &k); break;
                case 3: s = fmi2GetBooleanStatus(c, (fmi2StatusKind)pick(4), &b); break;
                default: s = fmi2GetStringStatus(c, (fmi2StatusKind)pick(4), &text); break;
                }
                break;
            }
            case 25: {
                fmi2Real dv[3] = {1.0, 1.0, 1.0}, out[3];
                s = fmi2GetDirectionalDerivative(c, vr, n, vr, n, dv, out);
                break;
            }
            case 26: {
                fmi2Integer orders[3] = {1, 1, 1};
                if (pick(4) == 0) orders[0] = (fmi2Integer)pick(3);
                if (pick(3)) vr[0] = pick(n_inputs);
                s = fmi2SetRealInputDerivatives(c, vr, n, pick(10) ? orders : NULL, values);
                if (s == fmi2OK)
                    for (i = 0; i < n; i++) if (fabs(values[i]) > 1e100) wild = 1;
                break;
            }
            case 27: s = fmi2GetRealOutputDerivatives(c, vr, n, ints, values); break;
            case 28: s = fmi2CancelStep(c); break;
            case 29: s = fmi2EnterEventMode(c); break;
            case 30: {
                fmi2EventInfo info;
                s = fmi2NewDiscreteStates(c, pick(8) ? &info : NULL);
                break;
            }
            case 31: case 32: s = fmi2EnterContinuousTimeMode(c); is_step = 1; break;
            case 33: {
                fmi2Boolean enter = 0, stop = 0;
                s = fmi2CompletedIntegratorStep(c, pick(2), pick(8) ? &enter : NULL, &stop);
                is_step = 1;
                break;
            }
            case 34: s = fmi2SetTime(c, pick(6) ? uniform(0.0, 10.0) : any_value()); break;
            case 35: {
                size_t nx = pick(8) ? n_states : n_states + 1;
                for (i = 0; i < n_states; i++) x[i] = pick(4) ? uniform(-1.0, 1.0) : any_value();
                s = fmi2SetContinuousStates(c, pick(10) ? x : NULL, nx);
                if (s == fmi2OK)
                    for (i = 0; i < n_states; i++) if (fabs(x[i]) > 1e100) wild = 1;
                break;
            }
            case 36: case 37: {
                size_t nx = pick(8) ? n_states : 0;
                int kind = (int)pick(4);
                for (i = 0; i < n_states; i++) x[i] = 0.0;
                switch (kind) {
                case 0: s = fmi2GetDerivatives(c, pick(10) ? x : NULL, nx); break;
                case 1: s = fmi2GetContinuousStates(c, pick(10) ? x : NULL, nx); break;
                case 2: s = fmi2GetNominalsOfContinuousStates(c, pick(10) ? x : NULL, nx); break;
                default: s = fmi2GetEventIndicators(c, x, pick(4) ? 0 : 1); break;
                }
                if (s == fmi2OK && !wild && nx)
                    for (i = 0; i < n_states; i++) PROMISE(isfinite(x[i]), "a state vector entry is %g", x[i]);
                break;
            }
            default: /* a NULL instance: refused, nothing touched */
                PROMISE(fmi2DoStep(NULL, 0.0, 1e-3, 0) == fmi2Error, "NULL instance stepped");
                PROMISE(fmi2SetReal(NULL, vr, n, values) == fmi2Error, "NULL instance set");
                fmi2FreeInstance(NULL);
                break;
            }
            PROMISE(s >= fmi2OK && s <= fmi2Pending, "status %d is no fmi2Status", (int)s);
            if (is_step && in_error) PROMISE(s == fmi2Error, "a step in the error state returned %d", (int)s);
            if (s == fmi2Error) in_error = 1;
            else if (clears_error) in_error = 0;
        }
        if (saved) fmi2FreeFMUstate(c, &saved);
        release(blob);
        fmi2FreeInstance(c);
        PROMISE(outstanding == 0, "%ld allocations not freed", outstanding);
        outstanding = 0;
    }
    free(x);
    return findings ? 1 : 0;
}
