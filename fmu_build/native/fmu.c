/* The FMI skeleton shared by the FMI 2.0 and FMI 3.0 entry points (fmu.h says what it promises). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmu.h"

static const char *state_name(const Instance *m) {
    switch (m->state) {
    case INSTANTIATED: return "instantiated";
    case INITIALIZATION: return "initialization mode";
    case STEP_COMPLETE: return m->version == 3 ? "step mode" : "step complete";
    case STEP_FAILED: return "step failed";
    case TERMINATED: return "terminated";
    case EVENT_MODE: return "event mode";
    case CONTINUOUS_TIME: return "continuous-time mode";
    default: return "error";
    }
}

static void changed(Instance *m) {
    m->dirty_y = 1;
    m->dirty_dx = 1;
}

void fmu_log(const Instance *m, int status, const char *message) {
    if (m->host_logger && m->logging) m->log(m, status, message);
}

int fmu_fail(Instance *m, const char *call, const char *detail) {
    char message[512];
    snprintf(message, sizeof message, "%s: %s", call, detail);
    fmu_log(m, FMU_ERROR, message);
    m->state = ERROR_STATE;
    return FMU_ERROR;
}

int fmu_allowed(Instance *m, const char *call, int mask) {
    char detail[64];
    if (m->state & mask) return 1;
    snprintf(detail, sizeof detail, "not allowed in state %s", state_name(m));
    fmu_fail(m, call, detail);
    return 0;
}

Instance *fmu_instantiate(int version, Interface interface, const char *name, const char *token, Logger log,
                          void (*host_logger)(void), void *environment, void *(*allocate)(size_t, size_t),
                          void (*release)(void *), int logging) {
    Instance probe, *m;
    memset(&probe, 0, sizeof probe);
    probe.version = version;
    probe.log = log;
    probe.host_logger = host_logger;
    probe.environment = environment;
    probe.logging = 1;
    snprintf(probe.name, sizeof probe.name, "%s", name ? name : "");
    if (!token || strcmp(token, MODEL_GUID_TEXT) != 0) {
        fmu_log(&probe, FMU_ERROR, version == 3 ? "fmi3Instantiate: wrong instantiation token"
                                                : "fmi2Instantiate: wrong GUID or FMU type");
        return NULL;
    }
    m = (Instance *)allocate(1, sizeof(Instance));
    if (!m) return NULL;
    *m = probe;
    m->interface = interface;
    m->logging = logging;
    m->allocate = allocate;
    m->release = release;
    m->model = (ModelState *)allocate(1, model_state_size());
    m->y = (double *)allocate(MODEL_N_OUTPUTS + 1, sizeof(double));
    m->dx = (double *)allocate(MODEL_N_STATES + 1, sizeof(double));
    m->work = allocate(1, model_workspace_size() + 1);
    if (!m->model || !m->y || !m->dx || !m->work) {
        fmu_free(m);
        return NULL;
    }
    m->state = INSTANTIATED;
    model_reset(m->model);
    changed(m);
    return m;
}

void fmu_free(Instance *m) {
    if (!m) return;
    if (m->model) m->release(m->model);
    if (m->y) m->release(m->y);
    if (m->dx) m->release(m->dx);
    if (m->work) m->release(m->work);
    m->release(m);
}

int fmu_set_debug_logging(Instance *m, const char *call, int on, size_t n, const char *const categories[]) {
    size_t i;
    char detail[160];
    if (n > 0 && !categories) return fmu_fail(m, call, "categories is NULL");
    for (i = 0; i < n; i++) {
        if (!categories[i] || strcmp(categories[i], LOG_CATEGORY) != 0) {
            snprintf(detail, sizeof detail, "unknown log category %.64s (declared: " LOG_CATEGORY ")",
                     categories[i] ? categories[i] : "(NULL)");
            return fmu_fail(m, call, detail);
        }
    }
    m->logging = on; /* n == 0: every category; otherwise the one listed */
    return FMU_OK;
}

int fmu_setup(Instance *m, const char *call, double start, int stop_defined, double stop) {
    if (!isfinite(start)) return fmu_fail(m, call, "start time is not finite");
    if (stop_defined && !(stop >= start)) return fmu_fail(m, call, "stop time is before the start time");
    model_set_time(m->model, start);
    return FMU_OK;
}

int fmu_exit_initialization(Instance *m) {
    m->state = m->interface == MODEL_EXCHANGE ? EVENT_MODE : STEP_COMPLETE;
    return FMU_OK;
}

int fmu_reset(Instance *m) {
    model_reset(m->model);
    m->state = INSTANTIATED;
    changed(m);
    return FMU_OK;
}

/* ---- variables ---- */

/* Outputs and derivatives, recomputed only after the input or the state changed. */
static const double *outputs_of(Instance *m) {
    if (m->dirty_y) model_outputs(m->model, m->y);
    m->dirty_y = 0;
    return m->y;
}

static const double *derivatives_of(Instance *m) {
    if (m->dirty_dx) model_derivatives(m->model, m->dx);
    m->dirty_dx = 0;
    return m->dx;
}

static unsigned n_references(const Instance *m) { return N_VARIABLES + (m->version == 3 ? 1u : 0u); }

int fmu_get_real(Instance *m, const char *call, const unsigned vr[], size_t n, double values[]) {
    size_t i;
    if (n > 0 && (!vr || !values)) return fmu_fail(m, call, "NULL array");
    for (i = 0; i < n; i++)
        if (vr[i] >= n_references(m)) return fmu_fail(m, call, "unknown value reference");
    for (i = 0; i < n; i++) {
        unsigned r = vr[i];
        if (r < FIRST_OUTPUT) values[i] = model_input(m->model, r);
        else if (r < FIRST_STATE) values[i] = outputs_of(m)[r - FIRST_OUTPUT];
        else if (r < FIRST_DERIVATIVE) values[i] = model_states(m->model)[r - FIRST_STATE];
        else if (r < FIRST_PARAMETER) values[i] = derivatives_of(m)[r - FIRST_DERIVATIVE];
        else if (r < N_VARIABLES) values[i] = model_parameter(m->model, r - FIRST_PARAMETER);
        else values[i] = model_time(m->model);
    }
    return FMU_OK;
}

int fmu_set_real(Instance *m, const char *call, const unsigned vr[], size_t n, const double values[]) {
    size_t i;
    char detail[400];
    if (n > 0 && (!vr || !values)) return fmu_fail(m, call, "NULL array");
    for (i = 0; i < n; i++) { /* all or nothing: check every value before taking any */
        int state = vr[i] >= FIRST_STATE && vr[i] < FIRST_DERIVATIVE;
        if (vr[i] >= FIRST_PARAMETER && vr[i] < N_VARIABLES) {
            unsigned k = vr[i] - FIRST_PARAMETER;
            char why[160];
            if (!(m->state & (INSTANTIATED | INITIALIZATION))) {
                snprintf(detail, sizeof detail,
                         "parameter %.64s has variability fixed: set it before initialization mode ends",
                         model_parameter_name(k));
                return fmu_fail(m, call, detail);
            }
            if (!model_check_parameter(k, values[i], why, sizeof why)) {
                snprintf(detail, sizeof detail, "parameter %.64s = %.15g refused: %.160s", model_parameter_name(k),
                         values[i], why);
                return fmu_fail(m, call, detail);
            }
            continue;
        }
        if (state && !(m->state & (INSTANTIATED | INITIALIZATION))) {
            snprintf(detail, sizeof detail,
                     "state value reference %u: initial states are set before or during initialization "
                     "(in continuous-time mode with the continuous-states call)", vr[i]);
            return fmu_fail(m, call, detail);
        }
        if (vr[i] >= MODEL_N_INPUTS && !state) {
            snprintf(detail, sizeof detail, "value reference %u is not an input; inputs are value references 0..%u",
                     vr[i], MODEL_N_INPUTS - 1);
            return fmu_fail(m, call, detail);
        }
        if (!isfinite(values[i])) { /* the pythonfmu runtime's words: same refusal, same message */
            if (state) snprintf(detail, sizeof detail, "state value reference %u = %g is not finite", vr[i], values[i]);
            else snprintf(detail, sizeof detail, "input %s = %g is not finite", model_input_name(vr[i]), values[i]);
            return fmu_fail(m, call, detail);
        }
    }
    for (i = 0; i < n; i++) {
        if (vr[i] < MODEL_N_INPUTS) model_set_input(m->model, vr[i], values[i]);
        else if (vr[i] >= FIRST_PARAMETER) model_set_parameter(m->model, vr[i] - FIRST_PARAMETER, values[i]);
        else model_states(m->model)[vr[i] - FIRST_STATE] = values[i];
    }
    if (n > 0) changed(m);
    return FMU_OK;
}

int fmu_no_variables(Instance *m, const char *call, size_t n) {
    if (!n) return FMU_OK;
    return fmu_fail(m, call, m->version == 3 ? "this FMU has Float64 variables only" : "this FMU has Real variables only");
}

/* First-order hold: the inputs' derivatives over the next step. Setting an input's value resets its
 * derivative to 0, so a host that sets values only gets a zero-order hold. */
int fmu_set_input_derivatives(Instance *m, const char *call, const unsigned vr[], size_t n, const int order[],
                              const double values[]) {
    size_t i;
    char detail[160];
    if (m->interface != CO_SIMULATION) return fmu_fail(m, call, "input derivatives are for co-simulation");
    if (n > 0 && (!vr || !order || !values)) return fmu_fail(m, call, "NULL array");
    for (i = 0; i < n; i++) {
        if (vr[i] >= MODEL_N_INPUTS) {
            snprintf(detail, sizeof detail, "value reference %u is not an input", vr[i]);
            return fmu_fail(m, call, detail);
        }
        if (order[i] != 1) return fmu_fail(m, call, "only the first derivative (order 1) is used");
        if (!isfinite(values[i])) return fmu_fail(m, call, "the derivative is not finite");
    }
    for (i = 0; i < n; i++) model_set_input_derivative(m->model, vr[i], values[i]);
    return FMU_OK;
}

/* The model is linear: the derivative of (x', y) along a seed of (x, u) is the linear map applied to the
 * seed, exact. Knowns are inputs and states, unknowns outputs and state derivatives. */
int fmu_directional_derivative(Instance *m, const char *call, const unsigned unknowns[], size_t n_unknowns,
                               const unsigned knowns[], size_t n_knowns, const double seed[], double sensitivity[]) {
    size_t i;
    double *x, *dx, *dy;
    if ((n_unknowns > 0 && (!unknowns || !sensitivity)) || (n_knowns > 0 && (!knowns || !seed)))
        return fmu_fail(m, call, "NULL array");
    for (i = 0; i < n_knowns; i++) {
        if (knowns[i] >= FIRST_OUTPUT && (knowns[i] < FIRST_STATE || knowns[i] >= FIRST_DERIVATIVE))
            return fmu_fail(m, call, "a known must be an input or a state");
        if (!isfinite(seed[i])) return fmu_fail(m, call, "a seed is not finite");
    }
    for (i = 0; i < n_unknowns; i++)
        if (unknowns[i] < FIRST_OUTPUT || (unknowns[i] >= FIRST_STATE && unknowns[i] < FIRST_DERIVATIVE) ||
            unknowns[i] >= FIRST_PARAMETER)
            return fmu_fail(m, call, "an unknown must be an output or a state derivative");
    /* one block: the seed [x; u], then x' and y */
    x = (double *)m->allocate(2 * MODEL_N_STATES + MODEL_N_INPUTS + MODEL_N_OUTPUTS + 1, sizeof(double));
    if (!x) return fmu_fail(m, call, "out of memory");
    dx = x + MODEL_N_STATES + MODEL_N_INPUTS;
    dy = dx + MODEL_N_STATES;
    for (i = 0; i < n_knowns; i++)
        x[knowns[i] < FIRST_OUTPUT ? MODEL_N_STATES + knowns[i] : knowns[i] - FIRST_STATE] += seed[i];
    model_linear(m->model, x, x + MODEL_N_STATES, dx, dy);
    for (i = 0; i < n_unknowns; i++)
        sensitivity[i] = unknowns[i] < FIRST_STATE ? dy[unknowns[i] - FIRST_OUTPUT] : dx[unknowns[i] - FIRST_DERIVATIVE];
    m->release(x);
    return FMU_OK;
}

int fmu_do_step(Instance *m, const char *call, double t, double h) {
    char detail[160];
    if (!isfinite(h) || h <= 0.0 || !isfinite(t)) {
        snprintf(detail, sizeof detail, "communication step %g s at t = %g s must be finite and > 0", h, t);
        return fmu_fail(m, call, detail);
    }
    if (!model_step(m->model, h, m->work))
        return fmu_fail(m, call, "the step's discretization failed (singular Pade denominator)");
    model_set_time(m->model, t + h);
    changed(m);
    return FMU_OK;
}

/* ---- FMU states ---- */

/* An FMU state: the machine state, then the model's state block (aligned for doubles). */
typedef struct {
    int machine;
    double align;
} SnapshotHead;
#define SNAPSHOT_SIZE (sizeof(SnapshotHead) + model_state_size())
#define SNAPSHOT_MODEL(p) ((ModelState *)((char *)(p) + sizeof(SnapshotHead)))

/* A serialized state: this header, then the snapshot. Refused for another model, size or layout version. */
#define STATE_MAGIC "LVTSTATE"
#define STATE_VERSION 3u
typedef struct {
    char magic[8];
    unsigned int version;
    unsigned int size;
    char guid[40];
} StateHeader;

int fmu_get_state(Instance *m, const char *call, void **state) {
    void *copy;
    if (!state) return fmu_fail(m, call, "NULL pointer");
    copy = *state ? *state : m->allocate(1, SNAPSHOT_SIZE);
    if (!copy) return fmu_fail(m, call, "out of memory");
    ((SnapshotHead *)copy)->machine = m->state;
    memcpy(SNAPSHOT_MODEL(copy), m->model, model_state_size());
    *state = copy;
    return FMU_OK;
}

int fmu_set_state(Instance *m, const char *call, const void *state) {
    if (!state) return fmu_fail(m, call, "no state");
    m->state = ((const SnapshotHead *)state)->machine;
    memcpy(m->model, SNAPSHOT_MODEL(state), model_state_size());
    changed(m);
    return FMU_OK;
}

int fmu_free_state(Instance *m, void **state) {
    if (state && *state) {
        m->release(*state);
        *state = NULL;
    }
    return FMU_OK;
}

size_t fmu_serialized_size(void) { return sizeof(StateHeader) + SNAPSHOT_SIZE; }

int fmu_serialize(Instance *m, const char *call, const void *state, unsigned char *bytes, size_t size) {
    StateHeader header;
    if (!state || !bytes) return fmu_fail(m, call, "NULL pointer");
    if (size != fmu_serialized_size()) return fmu_fail(m, call, "wrong size");
    memset(&header, 0, sizeof header);
    memcpy(header.magic, STATE_MAGIC, sizeof header.magic);
    header.version = STATE_VERSION;
    header.size = (unsigned int)SNAPSHOT_SIZE;
    snprintf(header.guid, sizeof header.guid, "%s", MODEL_GUID_TEXT);
    memcpy(bytes, &header, sizeof header);
    memcpy(bytes + sizeof header, state, SNAPSHOT_SIZE);
    return FMU_OK;
}

/* A snapshot from outside: one valid machine state of this interface and a model block of finite doubles. */
static int plausible(const Instance *m, const unsigned char *snapshot) {
    SnapshotHead head;
    size_t k, n = model_state_size() / sizeof(double);
    int own = m->interface == MODEL_EXCHANGE ? (EVENT_MODE | CONTINUOUS_TIME) : (STEP_COMPLETE | STEP_FAILED);
    double v;
    memcpy(&head, snapshot, sizeof head);
    if (head.machine <= 0 || head.machine > LAST_STATE || (head.machine & (head.machine - 1))) return 0;
    if ((head.machine & RUNNING) && !(head.machine & own)) return 0;
    for (k = 0; k < n; k++) {
        memcpy(&v, snapshot + sizeof(SnapshotHead) + k * sizeof(double), sizeof v);
        if (!isfinite(v)) return 0;
    }
    return 1;
}

int fmu_deserialize(Instance *m, const char *call, const unsigned char *bytes, size_t size, void **state) {
    StateHeader header;
    void *copy;
    const char *foreign = "the state belongs to another model (GUID, size or version differ)";
    if (!bytes || !state) return fmu_fail(m, call, "NULL pointer");
    if (size != fmu_serialized_size()) return fmu_fail(m, call, foreign);
    memcpy(&header, bytes, sizeof header);
    if (memcmp(header.magic, STATE_MAGIC, sizeof header.magic) != 0 || header.version != STATE_VERSION ||
        header.size != SNAPSHOT_SIZE || strncmp(header.guid, MODEL_GUID_TEXT, sizeof header.guid) != 0)
        return fmu_fail(m, call, foreign);
    if (!plausible(m, bytes + sizeof header)) return fmu_fail(m, call, "the state is corrupt (machine state or values)");
    copy = *state ? *state : m->allocate(1, SNAPSHOT_SIZE);
    if (!copy) return fmu_fail(m, call, "out of memory");
    memcpy(copy, bytes + sizeof header, SNAPSHOT_SIZE);
    *state = copy;
    return FMU_OK;
}

/* ---- Model Exchange: no events, no event indicators; the states are the model's ---- */

int fmu_set_time(Instance *m, const char *call, double t) {
    if (!isfinite(t)) return fmu_fail(m, call, "time is not finite");
    model_set_time(m->model, t); /* the model is time invariant: nothing else changes */
    return FMU_OK;
}

static int state_vector(Instance *m, const char *call, const double *x, size_t nx) {
    if (nx != MODEL_N_STATES) return fmu_fail(m, call, "wrong number of states");
    if (nx > 0 && !x) return fmu_fail(m, call, "NULL array");
    return FMU_OK;
}

int fmu_set_states(Instance *m, const char *call, const double x[], size_t nx) {
    size_t i;
    if (state_vector(m, call, x, nx) != FMU_OK) return FMU_ERROR;
    for (i = 0; i < nx; i++)
        if (!isfinite(x[i])) return fmu_fail(m, call, "a state is not finite");
    if (nx) memcpy(model_states(m->model), x, nx * sizeof(double));
    changed(m);
    return FMU_OK;
}

int fmu_get_states(Instance *m, const char *call, double x[], size_t nx) {
    if (state_vector(m, call, x, nx) != FMU_OK) return FMU_ERROR;
    if (nx) memcpy(x, model_states(m->model), nx * sizeof(double));
    return FMU_OK;
}

int fmu_get_derivatives(Instance *m, const char *call, double dx[], size_t nx) {
    if (state_vector(m, call, dx, nx) != FMU_OK) return FMU_ERROR;
    if (nx) memcpy(dx, derivatives_of(m), nx * sizeof(double));
    return FMU_OK;
}

int fmu_get_nominals(Instance *m, const char *call, double nominal[], size_t nx) {
    size_t i;
    if (state_vector(m, call, nominal, nx) != FMU_OK) return FMU_ERROR;
    for (i = 0; i < nx; i++) nominal[i] = 1.0;
    return FMU_OK;
}

int fmu_no_event_indicators(Instance *m, const char *call, size_t ni) {
    return ni ? fmu_fail(m, call, "this FMU has no event indicators") : FMU_OK;
}
