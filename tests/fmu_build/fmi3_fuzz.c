/* A host that misuses the FMI 3.0 API (Model Exchange and Co-Simulation) at random, built with the FMU's
 * own sources (fmi3.c, fmu.c, model.c) under AddressSanitizer and UndefinedBehaviorSanitizer
 * (tests/fmu_build/test_fuzz.py): the FMI 3.0 entry points on the skeleton the FMI 2.0 host drives too.
 *
 *     fmi3_fuzz TOKEN N_INPUTS N_OUTPUTS N_STATES SEQUENCES SEED
 *
 * Each sequence instantiates (sometimes wrongly: another token, event mode asked for, Scheduled
 * Execution), then makes up to 80 calls drawn from the whole FMI 3.0 API in any order with random
 * arguments (NaN and infinite values and steps, unknown value references, nValues that do not match,
 * NULL where the standard forbids it, corrupted and truncated serialized states). Promises checked besides
 * the sanitizers (leaks included): every status is an fmi3Status; after fmi3Error every step
 * (fmi3DoStep, fmi3EnterContinuousTimeMode, fmi3CompletedIntegratorStep) is refused until fmi3Reset or
 * fmi3SetFMUState; a Float64 read with fmi3OK is finite while every accepted value was moderate; nValues
 * that does not match the references is refused.
 */
#include <string.h>

#include "fmi3Functions.h"
#include "fuzz_common.h"

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env; (void)status; (void)category;
    if (strlen(message) > 4096) fprintf(stderr, "a log message of %zu characters\n", strlen(message));
}

static fmi3Instance instantiate(const char *token, int model_exchange) {
    if (model_exchange) return fmi3InstantiateModelExchange("fuzz", token, NULL, fmi3False, pick(2), NULL, logger);
    return fmi3InstantiateCoSimulation("fuzz", token, NULL, fmi3False, pick(2), fmi3False, pick(2), NULL, 0, NULL,
                                       pick(3) ? logger : NULL, NULL);
}

int main(int argc, char **argv) {
    const char *token;
    long sequences, sequence;
    double *x;
    if (argc != 7) {
        fprintf(stderr, "usage: fmi3_fuzz TOKEN N_INPUTS N_OUTPUTS N_STATES SEQUENCES SEED\n");
        return 2;
    }
    token = argv[1];
    n_inputs = (unsigned)atoi(argv[2]);
    n_outputs = (unsigned)atoi(argv[3]);
    n_states = (unsigned)atoi(argv[4]);
    sequences = atol(argv[5]);
    rng_state = 0x9E3779B97F4A7C15ULL ^ (uint64_t)atoll(argv[6]);
    x = (double *)calloc(n_states + 1, sizeof(double));
    for (sequence = 0; sequence < sequences; sequence++) {
        fmi3Instance c;
        fmi3FMUState saved = NULL;
        fmi3Byte *blob = NULL;
        size_t blob_size = 0;
        int in_error = 0, saved_wild = 0, call = 0, calls = 1 + (int)pick(80);
        switch (pick(20)) { /* wrong instantiations: NULL, nothing to free */
        case 0:
            PROMISE(!instantiate("{not-the-token}", (int)pick(2)), "wrong token");
            continue;
        case 1:
            PROMISE(!fmi3InstantiateCoSimulation("x", token, NULL, 0, 1, fmi3True, 0, NULL, 0, NULL, logger, NULL),
                    "event mode granted");
            PROMISE(!fmi3InstantiateScheduledExecution("x", token, NULL, 0, 1, NULL, logger, NULL, NULL, NULL),
                    "scheduled execution granted");
            continue;
        default: break;
        }
        c = instantiate(token, (int)pick(2));
        PROMISE(c != NULL, "instantiation failed");
        if (!c) continue;
        wild = 0;
        if (pick(2)) { /* half the sequences start from a proper start: deep states are reached more often */
            PROMISE(fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK, "no start");
            PROMISE(fmi3ExitInitializationMode(c) == fmi3OK, "no start");
        }
        for (call = 0; call < calls; call++) {
            fmi3Status s = fmi3OK;
            fmi3ValueReference vr[3];
            fmi3Float64 values[3];
            fmi3Int32 ints[3] = {0, 0, 0};
            fmi3Boolean flags[4] = {0, 0, 0, 0};
            fmi3Float64 time = 0.0;
            size_t i, n = pick(4), n_values = pick(6) ? n : n + 1;
            int is_step = 0, clears_error = 0;
            for (i = 0; i < 3; i++) {
                vr[i] = any_vr();
                values[i] = any_value();
            }
            switch (pick(36)) {
            case 0: case 1:
                s = fmi3EnterInitializationMode(c, pick(2), any_value(), pick(3) ? 0.0 : any_value(), pick(2), any_value());
                break;
            case 2: case 3: s = fmi3ExitInitializationMode(c); break;
            case 4: s = fmi3Terminate(c); break;
            case 5: s = fmi3Reset(c); clears_error = 1; wild = 0; break;
            case 6: case 7: case 8: {
                double h = any_step();
                is_step = 1;
                s = fmi3DoStep(c, pick(6) ? uniform(0.0, 10.0) : any_value(), h, pick(2), pick(10) ? &flags[0] : NULL,
                               &flags[1], &flags[2], &time);
                if (s == fmi3OK && h > 1.0) wild = 1;
                break;
            }
            case 9: case 10: case 11:
                if (pick(3)) vr[0] = pick(n_inputs);
                s = fmi3SetFloat64(c, pick(10) ? vr : NULL, n, values, n_values);
                PROMISE(n_values == n || s == fmi3Error, "fmi3SetFloat64 took %zu values for %zu references", n_values, n);
                if (s == fmi3OK)
                    for (i = 0; i < n; i++) if (fabs(values[i]) > 1e100) wild = 1;
                break;
            case 12: case 13: case 14:
                for (i = 0; i < n; i++) values[i] = 12345.0;
                s = fmi3GetFloat64(c, vr, n, pick(10) ? values : NULL, n_values);
                PROMISE(n_values == n || s == fmi3Error, "fmi3GetFloat64 gave %zu values for %zu references", n_values, n);
                if (s == fmi3OK && !wild)
                    for (i = 0; i < n; i++) PROMISE(isfinite(values[i]), "fmi3GetFloat64 gave %g for vr %u", values[i], vr[i]);
                break;
            case 15:
                switch (pick(4)) {
                case 0: s = fmi3GetInt32(c, vr, n, ints, n); break;
                case 1: s = fmi3SetInt32(c, vr, n, ints, n); break;
                case 2: s = fmi3GetBoolean(c, vr, n, flags, n); break;
                default: s = fmi3SetBoolean(c, vr, n, flags, n); break;
                }
                break;
            case 16:
                s = fmi3GetFMUState(c, pick(10) ? &saved : NULL);
                if (s == fmi3OK) saved_wild = wild;
                break;
            case 17:
                s = fmi3SetFMUState(c, pick(6) ? saved : NULL);
                if (s == fmi3OK) {
                    clears_error = 1;
                    wild = saved_wild;
                }
                break;
            case 18: s = fmi3FreeFMUState(c, pick(8) ? &saved : NULL); break;
            case 19: {
                size_t size = 0;
                s = fmi3SerializedFMUStateSize(c, saved, pick(8) ? &size : NULL);
                if (s == fmi3OK && size > 0 && saved) {
                    release(blob);
                    blob = (fmi3Byte *)allocate(1, size + 16);
                    blob_size = size;
                    s = fmi3SerializeFMUState(c, saved, pick(10) ? blob : NULL, pick(3) ? size : size - 1);
                }
                break;
            }
            case 20: {
                fmi3FMUState fresh = NULL;
                fmi3Byte *bytes = blob;
                if (blob && pick(2)) {
                    bytes = (fmi3Byte *)allocate(1, blob_size + 16);
                    memcpy(bytes, blob, blob_size);
                    bytes[pick((unsigned)blob_size)] ^= (fmi3Byte)(1 + pick(255));
                }
                s = fmi3DeserializeFMUState(c, pick(10) ? bytes : NULL, bytes ? blob_size : 0, pick(10) ? &fresh : NULL);
                if (fresh) fmi3FreeFMUState(c, &fresh);
                if (bytes != blob) release(bytes);
                break;
            }
            case 21: {
                fmi3String categories[2] = {"logStatusError", pick(2) ? "logNonsense" : NULL};
                s = fmi3SetDebugLogging(c, pick(2), pick(3), pick(8) ? categories : NULL);
                break;
            }
            case 22: {
                fmi3Float64 seed[3] = {1.0, 1.0, 1.0}, out[4];
                s = pick(4) ? fmi3GetDirectionalDerivative(c, vr, n, vr, n, seed, n_values > 3 ? 3 : n_values, out, n)
                            : fmi3GetAdjointDerivative(c, vr, n, vr, n, seed, n, out, n);
                break;
            }
            case 23: s = pick(2) ? fmi3EnterConfigurationMode(c) : fmi3ExitConfigurationMode(c); break;
            case 24: s = fmi3EnterEventMode(c); break;
            case 25: {
                fmi3Boolean b[5];
                s = fmi3UpdateDiscreteStates(c, &b[0], &b[1], pick(10) ? &b[2] : NULL, &b[3], &b[4], &time);
                break;
            }
            case 26: case 27: s = fmi3EnterContinuousTimeMode(c); is_step = 1; break;
            case 28: s = fmi3CompletedIntegratorStep(c, pick(2), pick(8) ? &flags[0] : NULL, &flags[1]); is_step = 1; break;
            case 29: s = fmi3SetTime(c, pick(6) ? uniform(0.0, 10.0) : any_value()); break;
            case 30: {
                for (i = 0; i < n_states; i++) x[i] = pick(4) ? uniform(-1.0, 1.0) : any_value();
                s = fmi3SetContinuousStates(c, pick(10) ? x : NULL, pick(8) ? n_states : n_states + 1);
                if (s == fmi3OK)
                    for (i = 0; i < n_states; i++) if (fabs(x[i]) > 1e100) wild = 1;
                break;
            }
            case 31: case 32: {
                size_t nx = pick(8) ? n_states : 0, count = 0;
                int kind = (int)pick(5);
                for (i = 0; i < n_states; i++) x[i] = 0.0;
                switch (kind) {
                case 0: s = fmi3GetContinuousStateDerivatives(c, pick(10) ? x : NULL, nx); break;
                case 1: s = fmi3GetContinuousStates(c, pick(10) ? x : NULL, nx); break;
                case 2: s = fmi3GetNominalsOfContinuousStates(c, pick(10) ? x : NULL, nx); break;
                case 3: s = fmi3GetNumberOfContinuousStates(c, pick(10) ? &count : NULL); break;
                default: s = fmi3GetEventIndicators(c, x, pick(4) ? 0 : 1); break;
                }
                if (s == fmi3OK && !wild && nx && kind < 3)
                    for (i = 0; i < n_states; i++) PROMISE(isfinite(x[i]), "a state vector entry is %g", x[i]);
                if (s == fmi3OK && kind == 3) PROMISE(count == n_states, "%zu continuous states", count);
                break;
            }
            case 33: s = fmi3EnterStepMode(c); break;
            case 34: s = fmi3GetOutputDerivatives(c, vr, n, ints, values, n); break;
            default: {
                fmi3Float64 intervals[3];
                fmi3IntervalQualifier qualifiers[3];
                s = fmi3GetIntervalDecimal(c, vr, n, intervals, qualifiers);
                PROMISE(fmi3DoStep(NULL, 0.0, 1e-3, 0, &flags[0], &flags[1], &flags[2], &time) == fmi3Error,
                        "NULL instance stepped");
                fmi3FreeInstance(NULL);
                break;
            }
            }
            PROMISE(s >= fmi3OK && s <= fmi3Fatal, "status %d is no fmi3Status", (int)s);
            if (is_step && in_error) PROMISE(s == fmi3Error, "a step in the error state returned %d", (int)s);
            if (s == fmi3Error) in_error = 1;
            else if (clears_error) in_error = 0;
        }
        if (saved) fmi3FreeFMUState(c, &saved);
        release(blob);
        fmi3FreeInstance(c);
        PROMISE(outstanding == 0, "%ld host allocations not freed", outstanding);
        outstanding = 0;
    }
    free(x);
    return findings ? 1 : 0;
}
