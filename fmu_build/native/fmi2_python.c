/*
 * The project's FMI 2.0 Co-Simulation layer for a Python slave (TireRing.fmu, QuarterCar.fmu).
 *
 * It replaces pythonfmu's binary.  pythonfmu 0.7.0 maps every Python exception to fmi2Fatal, cannot return
 * fmi2Error from fmi2ExitInitializationMode, checks neither GUID nor fmuType nor the calling sequence, and its
 * interpreter handling (a borrowed module dict released once per instantiation, Py_Finalize from an exit
 * handler) corrupts the heap.  This layer:
 *
 *  - finds the Python C API at run time (already loaded by the host, e.g. fmpy, libcosimpy; else the
 *    libpython named by $TIRE_FMU_LIBPYTHON or recorded at build time), so the binary links no libpython and
 *    a C master needs no LD_PRELOAD; it starts an interpreter only if none runs, and never finalises one;
 *  - holds the GIL only inside each call (PyGILState_Ensure/Release), so instances in other threads run
 *    between calls as before;
 *  - runs resources/fmu_bootstrap.py, which checks the GUID and the host's Python packages and imports the
 *    FMU's package under its per-build name; the slave object it returns implements the protocol below;
 *  - enforces the FMI 2.0 calling sequence, returns fmi2Error for caller errors, fmi2Fatal only when the
 *    interpreter itself fails, and implements the fmi2Get*Status functions;
 *  - declares its own log categories and filters messages by them (fmi2Error/fmi2Fatal are always logged).
 *
 * Nothing that Python keeps refers to code in this library (no C functions or capsules are handed to
 * Python), so a master may dlclose and reload the FMU while the interpreter lives on.  (The other way round, this
 * library calls the slave's compiled step by its address while the slave's plan holds: Instance.fast.)
 *
 * Slave protocol (every method returns a status code 0..4, never raises; lists are Python lists/tuples):
 *   set_real(vrs, values) -> int          (also set_integer, set_boolean, set_string)
 *   get_real(vrs) -> (int, values)        (also get_integer, get_boolean, get_string)
 *   setup_experiment(start, stop_or_None, tolerance_or_None) -> int
 *   enter_initialization_mode() / exit_initialization_mode() / terminate() / reset() -> int
 *   do_step(t, h, no_set_prior_state) -> int (never fmi2Discard)
 *   optional: do_step_cached(t, h, no_set_prior_state) -> (int, values[, plan]) with cached_real_refs (the values
 *   kept after a step, see Instance.cache), and set_real_keeps_cache (true: fmi2SetReal changes none of them);
 *   the plan (or None) of a one-call step (Instance.fast: a C function of the slave's compiled model, the
 *   addresses of the arrays it works on, which the slave keeps alive until its next Python step), with
 *   fast_sync(time, input values) -> int, called before any other call into the slave after such steps
 *   get_fmu_state(mode, last_time) -> (int, snapshot);  set_fmu_state(snapshot) -> (int, mode, last_time)
 *   serialize_fmu_state(snapshot) -> (int, bytes);  deserialize_fmu_state(bytes) -> (int, snapshot)
 *   messages: a list of (status, category or None, text) the layer drains after every call.
 */
#if !defined(_WIN32)
#define _GNU_SOURCE
#endif
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <time.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#include <pthread.h>
#endif

#include "fmi2Functions.h"

#ifndef TIRE_FMU_LIBPYTHON
#define TIRE_FMU_LIBPYTHON "" /* the build's libpython, tried last */
#endif
#ifndef TIRE_FMU_MODEL
#define TIRE_FMU_MODEL "TireRing" /* the model identifier, in messages written to stderr */
#endif

/* ---- the Python C API, resolved at run time (stable ABI functions only) -------------------------------- */
typedef struct _object PyObject;
typedef intptr_t Py_ssize_t;
typedef int PyGILState_STATE;
#define PY_FILE_INPUT 257

#define PY_FUNCTIONS(X)                                                                  \
    X(int, Py_IsInitialized, (void))                                                     \
    X(void, Py_InitializeEx, (int))                                                      \
    X(void *, PyEval_SaveThread, (void))                                                 \
    X(PyGILState_STATE, PyGILState_Ensure, (void))                                       \
    X(void, PyGILState_Release, (PyGILState_STATE))                                      \
    X(void *, PyGILState_GetThisThreadState, (void))                                     \
    X(void, Py_IncRef, (PyObject *))                                                     \
    X(void, Py_DecRef, (PyObject *))                                                     \
    X(PyObject *, PyUnicode_DecodeUTF8, (const char *, Py_ssize_t, const char *))        \
    X(const char *, PyUnicode_AsUTF8AndSize, (PyObject *, Py_ssize_t *))                 \
    X(PyObject *, PyLong_FromLong, (long))                                               \
    X(PyObject *, PyLong_FromUnsignedLong, (unsigned long))                              \
    X(long, PyLong_AsLong, (PyObject *))                                                 \
    X(long long, PyLong_AsLongLong, (PyObject *))                                        \
    X(PyObject *, PyFloat_FromDouble, (double))                                          \
    X(double, PyFloat_AsDouble, (PyObject *))                                            \
    X(PyObject *, PyBool_FromLong, (long))                                               \
    X(PyObject *, PyTuple_New, (Py_ssize_t))                                             \
    X(int, PyTuple_SetItem, (PyObject *, Py_ssize_t, PyObject *))                        \
    X(Py_ssize_t, PySequence_Size, (PyObject *))                                         \
    X(PyObject *, PySequence_GetItem, (PyObject *, Py_ssize_t))                          \
    X(int, PySequence_DelSlice, (PyObject *, Py_ssize_t, Py_ssize_t))                    \
    X(PyObject *, PyObject_GetAttrString, (PyObject *, const char *))                    \
    X(PyObject *, PyObject_CallObject, (PyObject *, PyObject *))                         \
    X(int, PyObject_IsTrue, (PyObject *))                                                \
    X(PyObject *, PyObject_Str, (PyObject *))                                            \
    X(PyObject *, PyBytes_FromStringAndSize, (const char *, Py_ssize_t))                 \
    X(int, PyBytes_AsStringAndSize, (PyObject *, char **, Py_ssize_t *))                 \
    X(PyObject *, PyErr_Occurred, (void))                                                \
    X(void, PyErr_Fetch, (PyObject **, PyObject **, PyObject **))                        \
    X(void, PyErr_Clear, (void))                                                         \
    X(PyObject *, Py_CompileString, (const char *, const char *, int))                   \
    X(PyObject *, PyEval_EvalCode, (PyObject *, PyObject *, PyObject *))                 \
    X(PyObject *, PyDict_New, (void))                                                    \
    X(int, PyDict_SetItemString, (PyObject *, const char *, PyObject *))                 \
    X(PyObject *, PyDict_GetItemString, (PyObject *, const char *))                      \
    X(PyObject *, PyImport_ImportModule, (const char *))

#define DECLARE(ret, name, args) ret(*name) args;
static struct { PY_FUNCTIONS(DECLARE) } py;
#undef DECLARE

static int g_py_ready = 0;        /* API resolved and an interpreter is running */
static PyObject *g_boot = NULL;   /* globals of fmu_bootstrap.py (one per loaded copy of this library) */
static char g_py_error[1024] = ""; /* why the Python runtime could not be found, for the log */

#ifdef _WIN32
static CRITICAL_SECTION g_lock;
static INIT_ONCE g_lock_once = INIT_ONCE_STATIC_INIT;
static BOOL CALLBACK init_lock(PINIT_ONCE o, PVOID p, PVOID *c) {
    (void)o; (void)p; (void)c;
    InitializeCriticalSection(&g_lock);
    return TRUE;
}
static void lock(void) { InitOnceExecuteOnce(&g_lock_once, init_lock, NULL, NULL); EnterCriticalSection(&g_lock); }
static void unlock(void) { LeaveCriticalSection(&g_lock); }
#else
static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;
static void lock(void) { pthread_mutex_lock(&g_lock); }
static void unlock(void) { pthread_mutex_unlock(&g_lock); }
#endif

/* Resolve every API function from `handle` (NULL: the process's global symbols); 1 if all were found. */
static int resolve_api(void *handle, const char **missing) {
#ifdef _WIN32
#define RESOLVE(ret, name, args)                                                          \
    py.name = (ret(*) args)(void (*)(void))GetProcAddress((HMODULE)handle, #name);        \
    if (!py.name) { *missing = #name; return 0; }
    if (!handle) return 0;
#else
#define RESOLVE(ret, name, args)                                                          \
    *(void **)(&py.name) = dlsym(handle ? handle : RTLD_DEFAULT, #name);                  \
    if (!py.name) { *missing = #name; return 0; }
#endif
    PY_FUNCTIONS(RESOLVE)
#undef RESOLVE
    return 1;
}

#ifdef _WIN32
/* The python3X.dll the host process has loaded, if any. */
static void *loaded_python_dll(void) {
    char name[32];
    for (int minor = 20; minor >= 8; minor--) {
        snprintf(name, sizeof name, "python3%d.dll", minor);
        HMODULE h = GetModuleHandleA(name);
        if (h) return h;
    }
    return NULL;
}
#endif

/* Find the Python C API and make sure an interpreter runs; 1 on success, else g_py_error says why. */
static int ensure_python(void) {
    const char *missing = "";
    lock();
    if (g_py_ready) { unlock(); return 1; }
#ifdef _WIN32
    void *handle = loaded_python_dll();
    int found = handle && resolve_api(handle, &missing);
    const char *env = getenv("TIRE_FMU_LIBPYTHON");
    if (!found && env && *env) {
        handle = LoadLibraryA(env);
        found = handle && resolve_api(handle, &missing);
    }
#else
    int found = resolve_api(NULL, &missing); /* a Python host (fmpy, libcosimpy) has libpython loaded */
    const char *candidates[2] = {getenv("TIRE_FMU_LIBPYTHON"), TIRE_FMU_LIBPYTHON};
    for (int i = 0; i < 2 && !found; i++) {
        if (!candidates[i] || !*candidates[i]) continue;
        /* RTLD_GLOBAL: Python's extension modules (numpy, scipy) resolve the C API from the global scope. */
        void *handle = dlopen(candidates[i], RTLD_NOW | RTLD_GLOBAL);
        found = handle && resolve_api(handle, &missing);
    }
#endif
    if (!found) {
        snprintf(g_py_error, sizeof g_py_error,
                 "the Python runtime was not found in the host process (missing %s) and no libpython could "
                 "be loaded: run the FMU from a Python host, preload the shared libpython of the Python "
                 "environment that has the packages of resources/fmu_runtime.json's \"requires\", or set "
                 "TIRE_FMU_LIBPYTHON to its path (build-time "
                 "libpython: '%s')", missing, TIRE_FMU_LIBPYTHON);
        unlock();
        return 0;
    }
    if (!py.Py_IsInitialized()) {
        /* A C host: start an interpreter (no signal handlers) and release the GIL; it is never finalised,
         * since other FMUs or the host may still use it (and finalising at exit is what crashed before). */
        py.Py_InitializeEx(0);
        py.PyEval_SaveThread();
    }
    g_py_ready = 1;
    unlock();
    return 1;
}

/* ---- instances --------------------------------------------------------------------------------------------- */
typedef enum {
    S_INSTANTIATED, S_INIT, S_STEP_COMPLETE, S_STEP_FAILED, S_TERMINATED, S_ERROR, S_FATAL
} State;
static const char *STATE_NAMES[] = {"Instantiated", "InitializationMode", "StepComplete", "StepFailed",
                                    "Terminated", "Error", "Fatal"};

#define B(s) (1u << (s))
#define ALL_BUT_FATAL (B(S_INSTANTIATED) | B(S_INIT) | B(S_STEP_COMPLETE) | B(S_STEP_FAILED) | B(S_TERMINATED) | B(S_ERROR))
#define GETTABLE (B(S_INSTANTIATED) | B(S_INIT) | B(S_STEP_COMPLETE) | B(S_STEP_FAILED) | B(S_TERMINATED) | B(S_ERROR))
#define SETTABLE (B(S_INSTANTIATED) | B(S_INIT) | B(S_STEP_COMPLETE))
#define STATUS_STATES (B(S_STEP_COMPLETE) | B(S_STEP_FAILED) | B(S_TERMINATED) | B(S_ERROR))

/* Log categories, as declared in modelDescription.xml (fmu_build/build.py LOG_CATEGORIES, same order). */
static const char *CATEGORIES[] = {"logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                   "logStatusFatal", "logAll"};
#define N_CATEGORIES 6
#define CAT_ALL 5

typedef struct {
    char *name;
    fmi2CallbackFunctions cb;
    State state;
    int logging_on;
    int category_on[N_CATEGORIES];
    double last_successful_time;
    PyObject *slave, *messages;
    PyObject *set_real, *get_real, *do_step; /* bound methods of the hot path */
    /* The values of the slave's Real variables after the last successful step (issue 23): the slave's
     * do_step_cached returns them with the step's status, in the order of its cached_real_refs, and fmi2GetReal
     * copies them from here without Python or the GIL while no other call into the slave has been made since. */
    PyObject *do_step_cached;                /* bound method, or NULL: the slave offers no cache (then none) */
    size_t n_slots;                          /* value references below n_slots have an entry in slot */
    int *slot;                               /* value reference -> index into cache, -1: not cached */
    double *cache;
    size_t n_cache;
    int cache_valid;
    int set_real_keeps_cache;                /* the slave's set_real_keeps_cache: a successful fmi2SetReal changes no
                                              * cached value (the body: only inputs are set while stepping, and they
                                              * are not cached), so the cache stays valid across it */
    /* The one-call step (issue 23, tire_fmu/models/fast_step.py): a C function of the slave's compiled model that
     * runs a whole step without Python or the GIL.  Its plan comes with each Python step (do_step_cached's third
     * value) and holds while no other call goes into Python: then fmi2SetReal of its inputs writes them to its io
     * vector (and the cache), fmi2DoStep calls it and copies its outputs to the cache, and the next call into Python
     * first tells the slave what it missed (fast_sync: the inputs, the time). */
    struct {
        long long (*entry)(long long); /* int64 f(int64 table): 0 done, else the Python step goes on or reports */
        long long table;
        double *io, *out;              /* the io vector, the model's output vector (the slave's arrays) */
        int *io_of_vr;                 /* value reference (< n_slots) -> index into io, -1: not an input of it */
        int n_in, *in_vr;              /* its inputs' value references, io[io_in + k] */
        int n_out, *out_slot, *out_k;  /* cache[out_slot[k]] = out[out_k[k]] after a step */
        double min_step, max_step, time_tol;
        int io_t, io_h, io_in;
        int ok;                        /* the plan holds (no call into Python since the step that gave it) */
        int stale;                     /* inputs set or steps done by it since the last call into Python */
    } fast;
    PyObject *strings;                       /* keeps the strings of the last fmi2GetString alive */
    char last_error[1024];                   /* the last fmi2Error message before the error state, for refusals */
    int refusals;                            /* fmi2DoStep calls refused in the error state since it was entered */
    struct Profile *profile;                 /* the hot path's call profile, NULL unless $TIRE_FMU_PROFILE */
} Instance;

#define STATE_MAGIC 0x54524653u /* "TRFS" */
typedef struct {
    unsigned magic;
    PyObject *snapshot;
} FmuState;

static int category_index(const char *category) {
    if (!category) return -1;
    for (int i = 0; i < N_CATEGORIES; i++)
        if (strcmp(category, CATEGORIES[i]) == 0) return i;
    return -1;
}

static const char *default_category(fmi2Status status) {
    switch (status) {
        case fmi2Warning: return "logStatusWarning";
        case fmi2Discard: return "logStatusDiscard";
        case fmi2Error: return "logStatusError";
        case fmi2Fatal: return "logStatusFatal";
        default: return "logEvents";
    }
}

/* Send one message to the master's logger if its category is on (fmi2Error and fmi2Fatal always). */
static void emit(Instance *in, fmi2Status status, const char *category, const char *text) {
    /* the error that put the instance in error is the one a refused step repeats (not a later refusal) */
    if (status >= fmi2Error && in->state != S_ERROR) snprintf(in->last_error, sizeof in->last_error, "%s", text);
    if (!in->cb.logger) return; /* never: fmi2Instantiate refuses a master without a logger */
    int idx = category_index(category);
    if (idx < 0) category = default_category(status), idx = category_index(category);
    int on = status >= fmi2Error ||
             (in->logging_on && (in->category_on[idx] || in->category_on[CAT_ALL]));
    if (!on) return;
    /* The logger is printf-like, but masters that cannot read variadic arguments (ctypes callbacks) get only
     * the format string: so the message itself is the format, with every '%' doubled. */
    size_t n = 0;
    for (const char *p = text; *p; p++) n += (*p == '%') ? 2 : 1;
    char *escaped = malloc(n + 1);
    if (!escaped) return;
    char *q = escaped;
    for (const char *p = text; *p; p++) {
        *q++ = *p;
        if (*p == '%') *q++ = '%';
    }
    *q = '\0';
    in->cb.logger(in->cb.componentEnvironment, in->name, status, category, escaped);
    free(escaped);
}

static void logf_(Instance *in, fmi2Status status, const char *fmt, ...) {
    char text[2048];
    va_list args;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    emit(in, status, NULL, text);
}

/* Calling-sequence check: log and return 0 if `fn` is not allowed in the instance's current state. */
static int allowed(Instance *in, const char *fn, unsigned mask) {
    if (mask & B(in->state)) return 1;
    if (in->state == S_FATAL) return 0; /* already reported */
    logf_(in, fmi2Error, "%s is not allowed in state %s (FMI 2.0 calling sequence); the call was ignored", fn,
          STATE_NAMES[in->state]);
    return 0;
}

#define GUARD(fn, mask)                                                             \
    Instance *in = (Instance *)c;                                                   \
    if (!in) return fmi2Error;                                                      \
    if (!allowed(in, fn, mask)) return in->state == S_FATAL ? fmi2Fatal : fmi2Error;

/* The GIL for one call (PyGILState_Ensure; PyGILState_Release gives it back).  On a thread that Python does not
 * know -- a master's own worker thread: libcosim steps its slaves from a thread pool -- PyGILState_Ensure creates a
 * thread state and PyGILState_Release destroys it again, at every call, and a call in a fresh thread state costs
 * many times the same call in a lasting one (issue 23: measured with $TIRE_FMU_PROFILE, README "Performance").
 * So such a thread gets one extra count that is never released: its thread state lives as long as the thread (a
 * few kB per thread that ever called the FMU, freed by the interpreter when it is finalised). */
static PyGILState_STATE gil_acquire(void) {
    if (py.PyGILState_GetThisThreadState() != NULL) return py.PyGILState_Ensure();
    PyGILState_STATE g = py.PyGILState_Ensure();
    py.PyGILState_Ensure(); /* the lasting count */
    return g;
}

/* ---- the hot path's call profile ($TIRE_FMU_PROFILE) ---------------------------------------------------------
 * A measurement aid (issue 23: what a master's per-step calls cost): with $TIRE_FMU_PROFILE set to "1" (stderr) or
 * to a file path (one JSON line appended per instance), every fmi2Set*, fmi2Get* and fmi2DoStep is timed -- the
 * call's wall time, the part spent waiting for the GIL, the values it moved, whether it came from a thread with no
 * Python thread state (a master's own worker thread) and from another thread than the call before -- and the sums
 * are written at fmi2FreeInstance.  Only calls made in the stepping state count (in initialisation, a getter of an
 * output computes the static equilibrium: not the hot path).  Unset, the cost is one test of a NULL pointer per call. */
enum { P_SET_REAL, P_SET_OTHER, P_GET_REAL, P_GET_INTEGER, P_GET_BOOLEAN, P_GET_STRING, P_DO_STEP, P_KINDS };
static const char *PROFILE_NAMES[P_KINDS] = {"fmi2SetReal", "fmi2SetOther", "fmi2GetReal", "fmi2GetInteger",
                                             "fmi2GetBoolean", "fmi2GetString", "fmi2DoStep"};
typedef struct { unsigned long long calls, values, wall_ns, cpu_ns, gil_ns, cached, foreign; } ProfileSlot;
struct Profile {
    ProfileSlot slot[P_KINDS];
    unsigned long long thread_changes; /* calls made from another thread than the instance's previous call */
    uintptr_t last_thread;
};

static uint64_t now_ns(void) {
#ifdef _WIN32
    LARGE_INTEGER f, c;
    QueryPerformanceFrequency(&f);
    QueryPerformanceCounter(&c);
    return (uint64_t)((double)c.QuadPart * (1e9 / (double)f.QuadPart));
#else
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
#endif
}

/* CPU time of the calling thread [ns] (0 where not available). */
static uint64_t thread_cpu_ns(void) {
#ifdef _WIN32
    FILETIME a, b, k, u;
    if (!GetThreadTimes(GetCurrentThread(), &a, &b, &k, &u)) return 0;
    return 100u * ((((uint64_t)k.dwHighDateTime << 32) | k.dwLowDateTime) +
                   (((uint64_t)u.dwHighDateTime << 32) | u.dwLowDateTime));
#else
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0;
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
#endif
}

static uintptr_t this_thread(void) {
#ifdef _WIN32
    return (uintptr_t)GetCurrentThreadId();
#else
    return (uintptr_t)pthread_self();
#endif
}

/* One timed call: started by prof_start, the GIL's arrival marked by prof_gil, closed by prof_end. */
typedef struct { struct Profile *p; int kind; uint64_t t0, t_gil, cpu0; int foreign; } ProfileCall;

static ProfileCall prof_start(Instance *in, int kind) {
    ProfileCall c = {in->profile, kind, 0, 0, 0, 0};
    if (!c.p) return c;
    if (in->state != S_STEP_COMPLETE) { c.p = NULL; return c; } /* stepping only: initialisation is not the hot path */
    uintptr_t me = this_thread();
    if (c.p->last_thread && c.p->last_thread != me) c.p->thread_changes++;
    c.p->last_thread = me;
    c.foreign = g_py_ready && py.PyGILState_GetThisThreadState() == NULL;
    c.cpu0 = thread_cpu_ns();
    c.t0 = c.t_gil = now_ns();
    return c;
}

static void prof_gil(ProfileCall *c) { if (c->p) c->t_gil = now_ns(); }

static void prof_end(ProfileCall *c, size_t values, int cached) {
    if (!c->p) return;
    uint64_t t = now_ns();
    ProfileSlot *s = &c->p->slot[c->kind];
    s->calls++, s->values += values, s->wall_ns += t - c->t0, s->gil_ns += c->t_gil - c->t0;
    s->cpu_ns += thread_cpu_ns() - c->cpu0;
    s->cached += cached != 0, s->foreign += c->foreign != 0;
}

static struct Profile *profile_new(void) {
    const char *env = getenv("TIRE_FMU_PROFILE");
    if (!env || !*env || strcmp(env, "0") == 0) return NULL;
    return calloc(1, sizeof(struct Profile));
}

/* Write the instance's profile (stderr for "1", else a JSON line appended to the file $TIRE_FMU_PROFILE). */
static void profile_write(Instance *in) {
    struct Profile *p = in->profile;
    const char *env = getenv("TIRE_FMU_PROFILE");
    if (!p || !env) return;
    int to_stderr = strcmp(env, "1") == 0;
    FILE *f = to_stderr ? stderr : fopen(env, "a");
    if (!f) return;
    fprintf(f, to_stderr ? TIRE_FMU_MODEL " FMU profile, instance '%s': thread changes %llu\n"
                         : "{\"model\": \"" TIRE_FMU_MODEL "\", \"instance\": \"%s\", \"thread_changes\": %llu",
            in->name, p->thread_changes);
    for (int k = 0; k < P_KINDS; k++) {
        ProfileSlot *s = &p->slot[k];
        if (!s->calls) continue;
        fprintf(f, to_stderr ? "  %-15s %9llu calls %9llu values %10.2f us/call (CPU %.2f us, GIL wait %.2f us) "
                               "cached %llu, from threads without a Python thread state %llu\n"
                             : ", \"%s\": {\"calls\": %llu, \"values\": %llu, \"us_per_call\": %.4f, \"cpu_us_per_call\": "
                               "%.4f, \"gil_us_per_call\": %.4f, \"cached\": %llu, \"foreign\": %llu}",
                PROFILE_NAMES[k], s->calls, s->values, 1e-3 * (double)s->wall_ns / (double)s->calls,
                1e-3 * (double)s->cpu_ns / (double)s->calls, 1e-3 * (double)s->gil_ns / (double)s->calls, s->cached,
                s->foreign);
    }
    if (!to_stderr) fprintf(f, "}\n");
    if (to_stderr) fflush(f); else fclose(f);
}

/* ---- calling Python ---------------------------------------------------------------------------------------- */
static void decref(PyObject *o) { if (o) py.Py_DecRef(o); }

/* Text of the pending Python exception (cleared), into buf. */
static void exception_text(char *buf, size_t size) {
    PyObject *type = NULL, *value = NULL, *tb = NULL;
    py.PyErr_Fetch(&type, &value, &tb);
    PyObject *s = value ? py.PyObject_Str(value) : (type ? py.PyObject_Str(type) : NULL);
    const char *text = s ? py.PyUnicode_AsUTF8AndSize(s, NULL) : NULL;
    snprintf(buf, size, "%s", text ? text : "unknown Python error");
    if (!s) py.PyErr_Clear();
    decref(s);
    decref(type);
    decref(value);
    decref(tb);
}

/* Forward the slave's queued messages to the logger (GIL held). */
static void drain(Instance *in) {
    if (!in->messages) return;
    Py_ssize_t n = py.PySequence_Size(in->messages);
    if (n <= 0) { if (n < 0) py.PyErr_Clear(); return; }
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *item = py.PySequence_GetItem(in->messages, i);
        if (!item) { py.PyErr_Clear(); continue; }
        PyObject *st = py.PySequence_GetItem(item, 0), *cat = py.PySequence_GetItem(item, 1);
        PyObject *msg = py.PySequence_GetItem(item, 2);
        if (st && cat && msg) {
            long status = py.PyLong_AsLong(st);
            const char *category = py.PyObject_IsTrue(cat) ? py.PyUnicode_AsUTF8AndSize(cat, NULL) : NULL;
            const char *text = py.PyUnicode_AsUTF8AndSize(msg, NULL);
            if (status < 0 || status > 4) status = fmi2Error;
            if (text) emit(in, (fmi2Status)status, category, text);
        }
        if (py.PyErr_Occurred()) py.PyErr_Clear();
        decref(st); decref(cat); decref(msg); decref(item);
    }
    if (py.PySequence_DelSlice(in->messages, 0, n) < 0) py.PyErr_Clear();
}

/* An exception escaped the slave (a bug: the protocol returns codes): log it, the instance is in error. */
static fmi2Status escaped(Instance *in, const char *fn) {
    char text[1500];
    exception_text(text, sizeof text);
    drain(in);
    logf_(in, fmi2Error, "%s: Python exception in the slave: %s", fn, text);
    in->state = S_ERROR, in->refusals = 0;
    return fmi2Error;
}

static fmi2Status to_status(PyObject *o) {
    long s = py.PyLong_AsLong(o);
    if (s == -1 && py.PyErr_Occurred()) { py.PyErr_Clear(); return fmi2Error; }
    return (s >= 0 && s <= 4) ? (fmi2Status)s : fmi2Error;
}

static PyObject *tuple_of(int n, ...);

/* The slave learns what the one-call steps and the inputs they took changed since the last call into Python (GIL
 * held): fast_sync(time of the last step's end, (input values)). */
static void fast_sync(Instance *in) {
    in->fast.stale = 0;
    PyObject *values = py.PyTuple_New(in->fast.n_in);
    for (int k = 0; values && k < in->fast.n_in; k++)
        py.PyTuple_SetItem(values, k, py.PyFloat_FromDouble(in->fast.io[in->fast.io_in + k]));
    PyObject *m = py.PyObject_GetAttrString(in->slave, "fast_sync");
    PyObject *args = tuple_of(2, py.PyFloat_FromDouble(in->last_successful_time), values);
    PyObject *r = m && args ? py.PyObject_CallObject(m, args) : NULL;
    if (!r) py.PyErr_Clear();
    decref(r); decref(args); decref(m);
}

/* Call `method` (a bound method, borrowed; or a name) with a new-reference argument tuple (may be NULL). */
static PyObject *call(Instance *in, PyObject *method, const char *name, PyObject *args) {
    if (in->fast.stale) fast_sync(in);
    in->cache_valid = 0; /* any call into the slave may change its values */
    in->fast.ok = 0;     /* ... and the arrays of the one-call step (a new plan comes with the next Python step) */
    PyObject *m = method;
    if (!m) m = py.PyObject_GetAttrString(in->slave, name);
    PyObject *r = m ? py.PyObject_CallObject(m, args) : NULL;
    if (!method) decref(m);
    decref(args);
    return r;
}

static PyObject *tuple_of(int n, ...) {
    PyObject *t = py.PyTuple_New(n);
    va_list args;
    va_start(args, n);
    for (int i = 0; i < n; i++) {
        PyObject *o = va_arg(args, PyObject *);
        if (t && o) py.PyTuple_SetItem(t, i, o); /* steals o */
        else decref(o);
    }
    va_end(args);
    return t;
}

static PyObject *vr_tuple(const fmi2ValueReference vr[], size_t nvr) {
    PyObject *t = py.PyTuple_New((Py_ssize_t)nvr);
    for (size_t i = 0; t && i < nvr; i++) py.PyTuple_SetItem(t, (Py_ssize_t)i, py.PyLong_FromUnsignedLong(vr[i]));
    return t;
}

/* A life-cycle call returning a status: Error puts the instance in the error state, Fatal in fatal. */
static fmi2Status lifecycle(Instance *in, const char *fn, PyObject *method, const char *name, PyObject *args,
                            State on_ok) {
    PyGILState_STATE g = gil_acquire();
    PyObject *r = call(in, method, name, args);
    fmi2Status s;
    if (!r) {
        s = escaped(in, fn);
    } else {
        s = to_status(r);
        decref(r);
        drain(in);
        if (s <= fmi2Warning) in->state = on_ok;
        else if (s == fmi2Error) in->state = S_ERROR, in->refusals = 0;
        else if (s == fmi2Fatal) in->state = S_FATAL;
    }
    py.PyGILState_Release(g);
    return s;
}

/* ---- the values kept after a step (Instance.cache) ------------------------------------------------------------ */
/* Set up the cache if the slave offers one (GIL held): do_step_cached(t, h, no_set_prior) -> (status, values) and
 * cached_real_refs, the value references of those values.  Without them (QuarterCar) every get goes to Python. */
static void setup_cache(Instance *in) {
    PyObject *m = py.PyObject_GetAttrString(in->slave, "do_step_cached");
    PyObject *refs = m ? py.PyObject_GetAttrString(in->slave, "cached_real_refs") : NULL;
    Py_ssize_t n = refs ? py.PySequence_Size(refs) : -1;
    unsigned long max_vr = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *o = py.PySequence_GetItem(refs, i);
        long vr = o ? py.PyLong_AsLong(o) : -1;
        decref(o);
        if (vr < 0) { n = -1; break; }
        if ((unsigned long)vr > max_vr) max_vr = (unsigned long)vr;
    }
    if (n > 0) {
        in->slot = malloc((max_vr + 1) * sizeof(int));
        in->cache = malloc((size_t)n * sizeof(double));
    }
    if (n > 0 && in->slot && in->cache) {
        for (unsigned long vr = 0; vr <= max_vr; vr++) in->slot[vr] = -1;
        for (Py_ssize_t i = 0; i < n; i++) {
            PyObject *o = py.PySequence_GetItem(refs, i);
            in->slot[py.PyLong_AsLong(o)] = (int)i;
            decref(o);
        }
        in->n_slots = max_vr + 1, in->n_cache = (size_t)n;
        in->do_step_cached = m;
        m = NULL;
        PyObject *keeps = py.PyObject_GetAttrString(in->slave, "set_real_keeps_cache");
        in->set_real_keeps_cache = keeps ? py.PyObject_IsTrue(keeps) == 1 : 0;
        decref(keeps);
    } else {
        free(in->slot); free(in->cache);
        in->slot = NULL, in->cache = NULL;
    }
    if (py.PyErr_Occurred()) py.PyErr_Clear(); /* no cache: the slave lacks it (not an error) */
    decref(m); decref(refs);
}

/* Fill the cache from a step's values (GIL held); it stays invalid if they are not what cached_real_refs promised. */
static void fill_cache(Instance *in, PyObject *values) {
    if (!values || py.PySequence_Size(values) != (Py_ssize_t)in->n_cache) { py.PyErr_Clear(); return; }
    for (size_t i = 0; i < in->n_cache; i++) {
        PyObject *o = py.PySequence_GetItem(values, (Py_ssize_t)i);
        in->cache[i] = o ? py.PyFloat_AsDouble(o) : NAN;
        decref(o);
    }
    if (py.PyErr_Occurred()) { py.PyErr_Clear(); return; }
    in->cache_valid = 1;
}

/* fmi2GetReal from the cache: 1 if every reference has a valid cached value (then copied), else 0. */
static int get_cached(Instance *in, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    if (!in->cache_valid) return 0;
    for (size_t i = 0; i < nvr; i++)
        if (vr[i] >= in->n_slots || in->slot[vr[i]] < 0) return 0;
    for (size_t i = 0; i < nvr; i++) value[i] = in->cache[in->slot[vr[i]]];
    return 1;
}

/* ---- the one-call step (Instance.fast) ------------------------------------------------------------------------ */
static long long seq_ll(PyObject *seq, Py_ssize_t i) {
    PyObject *o = py.PySequence_GetItem(seq, i);
    long long v = o ? py.PyLong_AsLongLong(o) : -1;
    decref(o);
    return v;
}

static double seq_d(PyObject *seq, Py_ssize_t i) {
    PyObject *o = py.PySequence_GetItem(seq, i);
    double v = o ? py.PyFloat_AsDouble(o) : NAN;
    decref(o);
    return v;
}

/* Take the plan of a Python step (GIL held): (entry, table, io, out, input refs, (ref, out index) pairs, (min step,
 * max step, time tolerance), (io_t, io_h, io_in)), or None; the one-call step stays off if it is not that. */
static void take_plan(Instance *in, PyObject *plan) {
    in->fast.ok = 0;
    if (!plan || !in->slot || py.PySequence_Size(plan) != 8) { py.PyErr_Clear(); return; }
    PyObject *ins = py.PySequence_GetItem(plan, 4), *outs = py.PySequence_GetItem(plan, 5);
    PyObject *lim = py.PySequence_GetItem(plan, 6), *idx = py.PySequence_GetItem(plan, 7);
    Py_ssize_t n_in = ins ? py.PySequence_Size(ins) : -1, n_out = outs ? py.PySequence_Size(outs) : -1;
    int ok = n_in > 0 && n_out > 0 && lim && idx;
    if (ok && !in->fast.io_of_vr) {            /* the references are the same in every plan: the maps once */
        in->fast.io_of_vr = malloc(in->n_slots * sizeof(int));
        in->fast.in_vr = malloc((size_t)n_in * sizeof(int));
        in->fast.out_slot = malloc((size_t)n_out * sizeof(int));
        in->fast.out_k = malloc((size_t)n_out * sizeof(int));
        in->fast.n_in = (int)n_in, in->fast.n_out = (int)n_out;
    }
    ok = ok && in->fast.io_of_vr && in->fast.in_vr && in->fast.out_slot && in->fast.out_k &&
         in->fast.n_in == n_in && in->fast.n_out == n_out;
    if (ok) {
        in->fast.entry = (long long (*)(long long))(intptr_t)seq_ll(plan, 0);
        in->fast.table = seq_ll(plan, 1);
        in->fast.io = (double *)(intptr_t)seq_ll(plan, 2);
        in->fast.out = (double *)(intptr_t)seq_ll(plan, 3);
        in->fast.min_step = seq_d(lim, 0), in->fast.max_step = seq_d(lim, 1), in->fast.time_tol = seq_d(lim, 2);
        in->fast.io_t = (int)seq_ll(idx, 0), in->fast.io_h = (int)seq_ll(idx, 1), in->fast.io_in = (int)seq_ll(idx, 2);
        for (size_t vr = 0; vr < in->n_slots; vr++) in->fast.io_of_vr[vr] = -1;
        for (Py_ssize_t k = 0; ok && k < n_in; k++) {
            long long vr = seq_ll(ins, k);
            ok = vr >= 0 && (size_t)vr < in->n_slots && in->slot[vr] >= 0;
            if (ok) in->fast.io_of_vr[vr] = in->fast.io_in + (int)k, in->fast.in_vr[k] = (int)vr;
        }
        for (Py_ssize_t k = 0; ok && k < n_out; k++) {
            PyObject *pair = py.PySequence_GetItem(outs, k);
            long long vr = pair ? seq_ll(pair, 0) : -1, j = pair ? seq_ll(pair, 1) : -1;
            decref(pair);
            ok = vr >= 0 && (size_t)vr < in->n_slots && in->slot[vr] >= 0 && j >= 0;
            if (ok) in->fast.out_slot[k] = in->slot[vr], in->fast.out_k[k] = (int)j;
        }
        ok = ok && in->fast.entry && in->fast.table && in->fast.io && in->fast.out;
    }
    if (py.PyErr_Occurred()) { py.PyErr_Clear(); ok = 0; }
    decref(ins); decref(outs); decref(lim); decref(idx);
    in->fast.ok = ok;
}

/* fmi2SetReal of the one-call step's inputs only: into its io vector and the cache; 0 if one is not such an input. */
static int fast_set(Instance *in, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    for (size_t i = 0; i < nvr; i++)
        if (vr[i] >= in->n_slots || in->fast.io_of_vr[vr[i]] < 0) return 0;
    for (size_t i = 0; i < nvr; i++) {
        in->fast.io[in->fast.io_of_vr[vr[i]]] = value[i];
        in->cache[in->slot[vr[i]]] = value[i];   /* as the slave stores an input: as given (checked by the step) */
    }
    in->fast.stale = 1;
    return 1;
}

/* fmi2DoStep by the one-call step, without the GIL: 1 if it did the step (outputs in the cache), 0 if the Python step
 * must run (nothing done, or the step begun and stopped there with a request, or to be reported: the slave knows). */
static int fast_step(Instance *in, double t, double h) {
    double last = in->last_successful_time;
    /* the slave's checks of the step size and of the communication point (TireInstance.do_step), else Python words */
    if (!(h >= in->fast.min_step && h <= in->fast.max_step)) return 0;
    double gap = t - last, size = last < 0.0 ? -last : last; /* no libm: the library links none */
    if (gap < 0.0) gap = -gap;
    if (!(gap <= in->fast.time_tol * h + 1e-12 * (size > 1.0 ? size : 1.0))) return 0;
    in->fast.io[in->fast.io_t] = t, in->fast.io[in->fast.io_h] = h;
    in->fast.stale = 1;                           /* whatever it did, the slave learns it before Python runs */
    if (in->fast.entry(in->fast.table) != 0) return 0;
    for (int k = 0; k < in->fast.n_out; k++) in->cache[in->fast.out_slot[k]] = in->fast.out[in->fast.out_k[k]];
    in->cache_valid = 1;
    in->last_successful_time = t + h;
    return 1;
}

/* ---- bootstrap --------------------------------------------------------------------------------------------- */
static char *read_text(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) { free(buf); buf = NULL; }
    if (buf) buf[n] = '\0';
    fclose(f);
    return buf;
}

/* Execute resources/fmu_bootstrap.py once per loaded library (GIL held); its globals go to g_boot. */
static int load_bootstrap(const char *resources, char *err, size_t size) {
    if (g_boot) return 1;
    char path[4200];
    snprintf(path, sizeof path, "%s/fmu_bootstrap.py", resources);
    char *source = read_text(path);
    if (!source) { snprintf(err, size, "cannot read %s", path); return 0; }
    PyObject *code = py.Py_CompileString(source, path, PY_FILE_INPUT);
    free(source);
    PyObject *globals = code ? py.PyDict_New() : NULL;
    PyObject *builtins = globals ? py.PyImport_ImportModule("builtins") : NULL;
    PyObject *result = NULL;
    if (builtins && py.PyDict_SetItemString(globals, "__builtins__", builtins) == 0)
        result = py.PyEval_EvalCode(code, globals, globals);
    if (!result) {
        char text[1000];
        exception_text(text, sizeof text);
        snprintf(err, size, "%s failed: %s", path, text);
        decref(globals);
        globals = NULL;
    }
    decref(result); decref(builtins); decref(code);
    g_boot = globals;
    return g_boot != NULL;
}

/* file:///path, file:/path, file://localhost/path -> /path (percent-decoded); NULL if not a file URI. */
static char *uri_to_path(const char *uri) {
    const char *p;
    if (!uri) return NULL;
    if (strncmp(uri, "file://localhost/", 17) == 0) p = uri + 16;
    else if (strncmp(uri, "file:///", 8) == 0) p = uri + 7;
    else if (strncmp(uri, "file:/", 6) == 0) p = uri + 5;
    else return NULL;
#ifdef _WIN32
    if (p[0] == '/' && p[1] && p[2] == ':') p++; /* /C:/dir -> C:/dir */
#endif
    char *out = malloc(strlen(p) + 1), *q = out;
    if (!out) return NULL;
    for (; *p; p++) {
        if (p[0] == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            *q++ = (char)strtol(hex, NULL, 16);
            p += 2;
        } else {
            *q++ = *p;
        }
    }
    *q = '\0';
    size_t n = strlen(out);
    while (n > 1 && out[n - 1] == '/') out[--n] = '\0';
    return out;
}

/* ---- FMI 2.0 functions ------------------------------------------------------------------------------------- */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

static void free_instance(Instance *in) {
    profile_write(in);
    free(in->fast.io_of_vr); free(in->fast.in_vr); free(in->fast.out_slot); free(in->fast.out_k);
    free(in->profile);
    free(in->slot);
    free(in->cache);
    free(in->name);
    free(in);
}

/* fmi2Instantiate's NULL: the reason, already logged, goes to stderr too -- a master that does not check for NULL
 * (the Ecos command line crashes on it) or that shows its FMUs' log only at debug level still says why. */
static fmi2Component instantiate_failed(Instance *in) {
    fprintf(stderr, TIRE_FMU_MODEL " FMU, instance '%s': %s (fmi2Instantiate returns NULL)\n", in->name, in->last_error);
    fflush(stderr);
    free_instance(in);
    return NULL;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    if (!functions || !functions->logger) { /* FMI 2.0 requires a logger: without one, say so on stderr */
        fprintf(stderr, TIRE_FMU_MODEL " FMU, instance '%s': fmi2Instantiate returns NULL: no logger callback "
                "(FMI 2.0 requires fmi2CallbackFunctions.logger)\n", instanceName ? instanceName : "");
        return NULL;
    }
    Instance *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    in->name = malloc(strlen(instanceName ? instanceName : "") + 1);
    if (!in->name) { free(in); return NULL; }
    strcpy(in->name, instanceName ? instanceName : "");
    in->cb = *functions;
    in->logging_on = loggingOn == fmi2True;
    in->last_successful_time = NAN;
    for (int i = 0; i < N_CATEGORIES; i++) in->category_on[i] = 1;

    if (fmuType != fmi2CoSimulation) {
        logf_(in, fmi2Error, "fmi2Instantiate: fmuType %d is not supported: this FMU implements only FMI 2.0 "
              "Co-Simulation (fmi2CoSimulation = %d)", (int)fmuType, (int)fmi2CoSimulation);
        return instantiate_failed(in);
    }
    if (!fmuGUID || !*fmuGUID) {
        logf_(in, fmi2Error, "fmi2Instantiate: no GUID given");
        return instantiate_failed(in);
    }
    char *resources = uri_to_path(fmuResourceLocation);
    if (!resources) {
        logf_(in, fmi2Error, "fmi2Instantiate: fmuResourceLocation '%s' is not a file URI (file:///...)",
              fmuResourceLocation ? fmuResourceLocation : "(null)");
        return instantiate_failed(in);
    }
    if (!ensure_python()) {
        logf_(in, fmi2Error, "fmi2Instantiate: %s", g_py_error);
        free(resources);
        return instantiate_failed(in);
    }
    PyGILState_STATE g = gil_acquire();
    char err[2048] = "";
    PyObject *slave = NULL;
    if (load_bootstrap(resources, err, sizeof err)) {
        PyObject *fn = py.PyDict_GetItemString(g_boot, "instantiate"); /* borrowed */
        PyObject *args = tuple_of(5, py.PyUnicode_DecodeUTF8(resources, (Py_ssize_t)strlen(resources), "replace"),
                                  py.PyUnicode_DecodeUTF8(fmuGUID, (Py_ssize_t)strlen(fmuGUID), "replace"),
                                  py.PyUnicode_DecodeUTF8(in->name, (Py_ssize_t)strlen(in->name), "replace"),
                                  py.PyBool_FromLong(loggingOn == fmi2True), py.PyBool_FromLong(visible == fmi2True));
        PyObject *r = fn ? py.PyObject_CallObject(fn, args) : NULL;
        decref(args);
        if (!r) {
            exception_text(err, sizeof err);
        } else {
            /* (slave or None, message) */
            PyObject *s = py.PySequence_GetItem(r, 0), *m = py.PySequence_GetItem(r, 1);
            if (s && py.PyObject_IsTrue(s)) {
                slave = s;
                s = NULL;
            } else {
                const char *text = m ? py.PyUnicode_AsUTF8AndSize(m, NULL) : NULL;
                snprintf(err, sizeof err, "%s", text ? text : "the bootstrap returned no slave");
            }
            if (py.PyErr_Occurred()) py.PyErr_Clear();
            decref(s); decref(m); decref(r);
        }
    }
    if (slave) {
        in->slave = slave;
        in->messages = py.PyObject_GetAttrString(slave, "messages");
        in->set_real = py.PyObject_GetAttrString(slave, "set_real");
        in->get_real = py.PyObject_GetAttrString(slave, "get_real");
        in->do_step = py.PyObject_GetAttrString(slave, "do_step");
        if (!in->messages || !in->set_real || !in->get_real || !in->do_step) {
            exception_text(err, sizeof err);
            decref(in->messages); decref(in->set_real); decref(in->get_real); decref(in->do_step);
            decref(slave);
            in->slave = NULL;
        } else {
            setup_cache(in);
            drain(in);
        }
    }
    py.PyGILState_Release(g);
    free(resources);
    if (!in->slave) {
        logf_(in, fmi2Error, "fmi2Instantiate: %s", err);
        return instantiate_failed(in);
    }
    in->state = S_INSTANTIATED;
    in->profile = profile_new();
    return in;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *in = (Instance *)c;
    if (!in) return;
    if (in->slave && g_py_ready) {
        PyGILState_STATE g = gil_acquire();
        decref(in->strings); decref(in->set_real); decref(in->get_real); decref(in->do_step);
        decref(in->do_step_cached);
        decref(in->messages); decref(in->slave);
        py.PyGILState_Release(g);
    }
    free_instance(in);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    GUARD("fmi2SetDebugLogging", ALL_BUT_FATAL)
    for (size_t i = 0; i < nCategories; i++) {
        if (category_index(categories ? categories[i] : NULL) < 0) {
            logf_(in, fmi2Error, "fmi2SetDebugLogging: unknown log category '%s' (declared: logEvents, "
                  "logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal, logAll)",
                  categories && categories[i] ? categories[i] : "(null)");
            return fmi2Error;
        }
    }
    /* No categories: all of them on or off; else only the given ones.  Logging is on while any is. */
    for (size_t i = 0; i < (nCategories ? nCategories : N_CATEGORIES); i++)
        in->category_on[nCategories ? category_index(categories[i]) : (int)i] = loggingOn == fmi2True;
    in->logging_on = 0;
    for (int i = 0; i < N_CATEGORIES; i++) in->logging_on |= in->category_on[i];
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    GUARD("fmi2SetupExperiment", B(S_INSTANTIATED))
    PyGILState_STATE g = gil_acquire();
    PyObject *none_stop = NULL, *none_tol = NULL;
    if (!stopTimeDefined) { none_stop = py.PyDict_GetItemString(g_boot, "NONE"); py.Py_IncRef(none_stop); }
    if (!toleranceDefined) { none_tol = py.PyDict_GetItemString(g_boot, "NONE"); py.Py_IncRef(none_tol); }
    PyObject *args = tuple_of(3, py.PyFloat_FromDouble(startTime),
                              stopTimeDefined ? py.PyFloat_FromDouble(stopTime) : none_stop,
                              toleranceDefined ? py.PyFloat_FromDouble(tolerance) : none_tol);
    py.PyGILState_Release(g);
    fmi2Status s = lifecycle(in, "fmi2SetupExperiment", NULL, "setup_experiment", args, S_INSTANTIATED);
    if (s <= fmi2Warning) in->last_successful_time = startTime;
    return s;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    GUARD("fmi2EnterInitializationMode", B(S_INSTANTIATED))
    return lifecycle(in, "fmi2EnterInitializationMode", NULL, "enter_initialization_mode", NULL, S_INIT);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    GUARD("fmi2ExitInitializationMode", B(S_INIT))
    return lifecycle(in, "fmi2ExitInitializationMode", NULL, "exit_initialization_mode", NULL, S_STEP_COMPLETE);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    GUARD("fmi2Terminate", B(S_STEP_COMPLETE) | B(S_STEP_FAILED) | B(S_ERROR))
    fmi2Status s = lifecycle(in, "fmi2Terminate", NULL, "terminate", NULL, S_TERMINATED);
    if (s == fmi2Error) in->state = S_TERMINATED; /* terminating an instance in error still ends it */
    return s;
}

fmi2Status fmi2Reset(fmi2Component c) {
    GUARD("fmi2Reset", ALL_BUT_FATAL)
    fmi2Status s = lifecycle(in, "fmi2Reset", NULL, "reset", NULL, S_INSTANTIATED);
    if (s <= fmi2Warning) in->last_successful_time = NAN;
    return s;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *in = (Instance *)c;
    if (!in) return fmi2Error;
    if (in->state == S_STEP_FAILED || in->state == S_ERROR) {
        /* A master that ignores statuses (ecospy, Ecos) keeps stepping: it is told once why, not at every step. */
        if (in->refusals++ == 0) {
            logf_(in, fmi2Error, "fmi2DoStep at t=%.17g s refused: the instance is in error after \"%s\"; call "
                  "fmi2Reset, or fmi2SetFMUstate with a state saved before the error (further refused steps are "
                  "not logged)", currentCommunicationPoint, in->last_error);
            /* A master that steps on after fmi2Error has ignored the status; those masters (ecospy, Ecos) show
             * their FMUs' log only at debug level, so the cause goes to stderr as well, once per error. */
            fprintf(stderr, TIRE_FMU_MODEL " FMU, instance '%s': fmi2DoStep at t=%.17g s after fmi2Error (the master "
                    "ignored the status; the outputs are held at their last valid values): %s\n", in->name,
                    currentCommunicationPoint, in->last_error);
            fflush(stderr);
        }
        return fmi2Error;
    }
    if (!allowed(in, "fmi2DoStep", B(S_STEP_COMPLETE))) return in->state == S_FATAL ? fmi2Fatal : fmi2Error;
    ProfileCall pc = prof_start(in, P_DO_STEP);
    if (in->fast.ok && fast_step(in, currentCommunicationPoint, communicationStepSize)) {
        prof_end(&pc, 0, 1);
        return fmi2OK;
    }
    PyGILState_STATE g = gil_acquire();
    prof_gil(&pc);
    PyObject *args = tuple_of(3, py.PyFloat_FromDouble(currentCommunicationPoint),
                              py.PyFloat_FromDouble(communicationStepSize),
                              py.PyBool_FromLong(noSetFMUStatePriorToCurrentPoint == fmi2True));
    PyObject *r = call(in, in->do_step_cached ? in->do_step_cached : in->do_step, "do_step", args);
    fmi2Status s;
    if (!r) {
        s = escaped(in, "fmi2DoStep");
    } else {
        if (in->do_step_cached) { /* (status, values[, plan of the one-call step]) */
            PyObject *st = py.PySequence_GetItem(r, 0), *values = py.PySequence_GetItem(r, 1);
            s = st ? to_status(st) : fmi2Error;
            if (s <= fmi2Warning) fill_cache(in, values);
            if (py.PyErr_Occurred()) py.PyErr_Clear();
            if (s <= fmi2Warning && in->cache_valid && py.PySequence_Size(r) > 2) {
                PyObject *plan = py.PySequence_GetItem(r, 2);
                take_plan(in, plan);
                decref(plan);
            }
            if (py.PyErr_Occurred()) py.PyErr_Clear();
            decref(st); decref(values);
        } else {
            s = to_status(r);
        }
        decref(r);
        drain(in);
        if (s <= fmi2Warning) {
            in->last_successful_time = currentCommunicationPoint + communicationStepSize;
        } else if (s == fmi2Discard || s == fmi2Error) {
            /* The slaves never discard a step (a bad input is fmi2Error: fmpy's simulate_fmu would retry a Discard
             * for ever); a Discard would be a protocol violation, reported as the error it stands for. */
            s = fmi2Error;
            in->state = S_ERROR, in->refusals = 0;
        } else if (s == fmi2Fatal) {
            in->state = S_FATAL;
        }
    }
    py.PyGILState_Release(g);
    prof_end(&pc, 0, in->cache_valid);
    return s;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    GUARD("fmi2CancelStep", ALL_BUT_FATAL)
    logf_(in, fmi2Error, "fmi2CancelStep: fmi2DoStep is synchronous (never fmi2Pending), nothing to cancel");
    return fmi2Error;
}

/* ---- status queries ---- */
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    GUARD("fmi2GetStatus", STATUS_STATES)
    (void)s; (void)value;
    return fmi2Discard; /* only fmi2DoStepStatus exists, and only for an asynchronous (pending) step */
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    GUARD("fmi2GetRealStatus", STATUS_STATES)
    if (s != fmi2LastSuccessfulTime || !value) return fmi2Discard;
    *value = in->last_successful_time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    GUARD("fmi2GetIntegerStatus", STATUS_STATES)
    (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    GUARD("fmi2GetBooleanStatus", STATUS_STATES)
    if (s != fmi2Terminated || !value) return fmi2Discard;
    *value = (in->state == S_STEP_FAILED || in->state == S_TERMINATED || in->state == S_ERROR) ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    GUARD("fmi2GetStringStatus", STATUS_STATES)
    (void)s; (void)value;
    return fmi2Discard;
}

/* ---- variables ---- */
typedef enum { T_REAL, T_INTEGER, T_BOOLEAN, T_STRING } VarType;

static fmi2Status set_values(Instance *in, const char *fn, const char *method, VarType type,
                             const fmi2ValueReference vr[], size_t nvr, const void *values) {
    if (nvr == 0) return fmi2OK;
    if (!vr || !values) { logf_(in, fmi2Error, "%s: NULL array for %zu values", fn, nvr); return fmi2Error; }
    ProfileCall pc = prof_start(in, type == T_REAL ? P_SET_REAL : P_SET_OTHER);
    PyGILState_STATE g = gil_acquire();
    prof_gil(&pc);
    PyObject *vals = py.PyTuple_New((Py_ssize_t)nvr);
    for (size_t i = 0; vals && i < nvr; i++) {
        PyObject *o = NULL;
        switch (type) {
            case T_REAL: o = py.PyFloat_FromDouble(((const fmi2Real *)values)[i]); break;
            case T_INTEGER: o = py.PyLong_FromLong(((const fmi2Integer *)values)[i]); break;
            case T_BOOLEAN: o = py.PyBool_FromLong(((const fmi2Boolean *)values)[i] != fmi2False); break;
            case T_STRING: {
                const char *s = ((const fmi2String *)values)[i];
                if (!s) s = "";
                o = py.PyUnicode_DecodeUTF8(s, (Py_ssize_t)strlen(s), "replace");
                break;
            }
        }
        py.PyTuple_SetItem(vals, (Py_ssize_t)i, o);
    }
    int valid = in->cache_valid;
    PyObject *r = call(in, type == T_REAL ? in->set_real : NULL, method, tuple_of(2, vr_tuple(vr, nvr), vals));
    fmi2Status s;
    if (!r) {
        s = escaped(in, fn);
    } else {
        s = to_status(r);
        decref(r);
        drain(in);
        if (s == fmi2Fatal) in->state = S_FATAL;
        /* fmi2Error here is a caller error (unknown reference, wrong type, an output): nothing was changed. */
        if (type == T_REAL && s <= fmi2Warning && in->set_real_keeps_cache) in->cache_valid = valid;
    }
    py.PyGILState_Release(g);
    prof_end(&pc, nvr, 0);
    return s;
}

static fmi2Status get_values(Instance *in, const char *fn, const char *method, VarType type,
                             const fmi2ValueReference vr[], size_t nvr, void *values) {
    if (nvr == 0) return fmi2OK;
    if (!vr || !values) { logf_(in, fmi2Error, "%s: NULL array for %zu values", fn, nvr); return fmi2Error; }
    ProfileCall pc = prof_start(in, P_GET_REAL + (int)type);
    if (type == T_REAL && get_cached(in, vr, nvr, (fmi2Real *)values)) {
        prof_end(&pc, nvr, 1);
        return fmi2OK;
    }
    PyGILState_STATE g = gil_acquire();
    prof_gil(&pc);
    /* a getter changes no value (the cache is valid only after a step) and no array of the one-call step */
    int valid = in->cache_valid, fast_ok = in->fast.ok;
    PyObject *r = call(in, type == T_REAL ? in->get_real : NULL, method, tuple_of(1, vr_tuple(vr, nvr)));
    fmi2Status s;
    if (!r) {
        s = escaped(in, fn);
    } else {
        PyObject *st = py.PySequence_GetItem(r, 0), *list = py.PySequence_GetItem(r, 1);
        s = st ? to_status(st) : fmi2Error;
        if (s <= fmi2Warning && (!list || py.PySequence_Size(list) != (Py_ssize_t)nvr)) {
            s = fmi2Error;
            logf_(in, fmi2Error, "%s: the slave returned a wrong number of values", fn);
        }
        for (size_t i = 0; s <= fmi2Warning && i < nvr; i++) {
            PyObject *o = py.PySequence_GetItem(list, (Py_ssize_t)i);
            switch (type) {
                case T_REAL: ((fmi2Real *)values)[i] = py.PyFloat_AsDouble(o); break;
                case T_INTEGER: ((fmi2Integer *)values)[i] = (fmi2Integer)py.PyLong_AsLong(o); break;
                case T_BOOLEAN: ((fmi2Boolean *)values)[i] = py.PyObject_IsTrue(o) ? fmi2True : fmi2False; break;
                case T_STRING: {
                    const char *text = o ? py.PyUnicode_AsUTF8AndSize(o, NULL) : NULL; /* owned by `list` */
                    ((fmi2String *)values)[i] = text ? text : "";
                    break;
                }
            }
            decref(o);
        }
        if (py.PyErr_Occurred()) { py.PyErr_Clear(); s = fmi2Error; logf_(in, fmi2Error, "%s: bad value type", fn); }
        if (type == T_STRING && s <= fmi2Warning) { /* valid until the next fmi2GetString or fmi2FreeInstance */
            decref(in->strings);
            in->strings = list;
            list = NULL;
        }
        decref(st); decref(list); decref(r);
        drain(in);
        if (s == fmi2Fatal) in->state = S_FATAL;
    }
    if (s <= fmi2Warning) in->cache_valid = valid, in->fast.ok = fast_ok;
    py.PyGILState_Release(g);
    prof_end(&pc, nvr, 0);
    return s;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    GUARD("fmi2SetReal", SETTABLE)
    if (in->fast.ok && nvr && vr && value) {
        ProfileCall pc = prof_start(in, P_SET_REAL);
        if (fast_set(in, vr, nvr, value)) {
            prof_end(&pc, nvr, 1);
            return fmi2OK;
        }
    }
    return set_values(in, "fmi2SetReal", "set_real", T_REAL, vr, nvr, value);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    GUARD("fmi2SetInteger", SETTABLE)
    return set_values(in, "fmi2SetInteger", "set_integer", T_INTEGER, vr, nvr, value);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    GUARD("fmi2SetBoolean", SETTABLE)
    return set_values(in, "fmi2SetBoolean", "set_boolean", T_BOOLEAN, vr, nvr, value);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    GUARD("fmi2SetString", SETTABLE)
    return set_values(in, "fmi2SetString", "set_string", T_STRING, vr, nvr, value);
}
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    GUARD("fmi2GetReal", GETTABLE)
    return get_values(in, "fmi2GetReal", "get_real", T_REAL, vr, nvr, value);
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    GUARD("fmi2GetInteger", GETTABLE)
    return get_values(in, "fmi2GetInteger", "get_integer", T_INTEGER, vr, nvr, value);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    GUARD("fmi2GetBoolean", GETTABLE)
    return get_values(in, "fmi2GetBoolean", "get_boolean", T_BOOLEAN, vr, nvr, value);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    GUARD("fmi2GetString", GETTABLE)
    return get_values(in, "fmi2GetString", "get_string", T_STRING, vr, nvr, value);
}

/* ---- FMU state ---- */
static FmuState *checked_state(Instance *in, const char *fn, fmi2FMUstate state) {
    FmuState *st = (FmuState *)state;
    if (!st || st->magic != STATE_MAGIC || !st->snapshot) {
        logf_(in, fmi2Error, "%s: the FMU state is NULL or was not created by this FMU", fn);
        return NULL;
    }
    return st;
}

/* Store the snapshot *snap (a new reference, taken over: *snap becomes NULL) in *FMUstate: in the state given
 * there when update_in_place and it is one of ours (FMI: fmi2GetFMUstate updates a given state), else in a new
 * one. Returns 0 if no memory for a new state (then *snap is left to the caller). */
static int keep_snapshot(fmi2FMUstate *FMUstate, PyObject **snap, int update_in_place) {
    FmuState *old = (FmuState *)*FMUstate;
    if (update_in_place && old && old->magic == STATE_MAGIC) {
        decref(old->snapshot);
        old->snapshot = *snap;
    } else {
        FmuState *fs = calloc(1, sizeof *fs);
        if (!fs) return 0;
        fs->magic = STATE_MAGIC;
        fs->snapshot = *snap;
        *FMUstate = fs;
    }
    *snap = NULL;
    return 1;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    GUARD("fmi2GetFMUstate", ALL_BUT_FATAL)
    if (!FMUstate) { logf_(in, fmi2Error, "fmi2GetFMUstate: NULL pointer"); return fmi2Error; }
    PyGILState_STATE g = gil_acquire();
    PyObject *r = call(in, NULL, "get_fmu_state",
                       tuple_of(2, py.PyLong_FromLong((long)in->state), py.PyFloat_FromDouble(in->last_successful_time)));
    fmi2Status s;
    if (!r) {
        s = escaped(in, "fmi2GetFMUstate");
    } else {
        PyObject *st = py.PySequence_GetItem(r, 0), *snap = py.PySequence_GetItem(r, 1);
        s = st ? to_status(st) : fmi2Error;
        if (s <= fmi2Warning && snap && !keep_snapshot(FMUstate, &snap, 1)) s = fmi2Error;
        if (py.PyErr_Occurred()) py.PyErr_Clear();
        decref(st); decref(snap); decref(r);
        drain(in);
        if (s == fmi2Fatal) in->state = S_FATAL;
    }
    py.PyGILState_Release(g);
    return s;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    GUARD("fmi2SetFMUstate", ALL_BUT_FATAL)
    FmuState *fs = checked_state(in, "fmi2SetFMUstate", FMUstate);
    if (!fs) return fmi2Error;
    PyGILState_STATE g = gil_acquire();
    py.Py_IncRef(fs->snapshot);
    PyObject *r = call(in, NULL, "set_fmu_state", tuple_of(1, fs->snapshot));
    fmi2Status s;
    if (!r) {
        s = escaped(in, "fmi2SetFMUstate");
    } else {
        PyObject *st = py.PySequence_GetItem(r, 0), *mode = py.PySequence_GetItem(r, 1);
        PyObject *t = py.PySequence_GetItem(r, 2);
        s = st ? to_status(st) : fmi2Error;
        if (s <= fmi2Warning && mode && t) {
            long m = py.PyLong_AsLong(mode);
            if (m >= S_INSTANTIATED && m < S_FATAL) in->state = (State)m, in->refusals = 0;
            in->last_successful_time = py.PyFloat_AsDouble(t);
        }
        if (py.PyErr_Occurred()) py.PyErr_Clear();
        decref(st); decref(mode); decref(t); decref(r);
        drain(in);
        if (s == fmi2Fatal) in->state = S_FATAL;
    }
    py.PyGILState_Release(g);
    return s;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *in = (Instance *)c;
    if (!in) return fmi2Error;
    if (!FMUstate || !*FMUstate) return fmi2OK;
    FmuState *fs = checked_state(in, "fmi2FreeFMUstate", *FMUstate);
    if (!fs) return fmi2Error;
    PyGILState_STATE g = gil_acquire();
    decref(fs->snapshot);
    py.PyGILState_Release(g);
    fs->magic = 0;
    free(fs);
    *FMUstate = NULL;
    return fmi2OK;
}

/* Bytes of a state (new reference to a Python bytes object, GIL held) or NULL with the status in *s. */
static PyObject *state_bytes(Instance *in, const char *fn, FmuState *fs, fmi2Status *s) {
    py.Py_IncRef(fs->snapshot);
    PyObject *r = call(in, NULL, "serialize_fmu_state", tuple_of(1, fs->snapshot));
    if (!r) { *s = escaped(in, fn); return NULL; }
    PyObject *st = py.PySequence_GetItem(r, 0), *data = py.PySequence_GetItem(r, 1);
    *s = st ? to_status(st) : fmi2Error;
    if (py.PyErr_Occurred()) py.PyErr_Clear();
    decref(st); decref(r);
    drain(in);
    if (*s > fmi2Warning) { decref(data); return NULL; }
    return data;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    GUARD("fmi2SerializedFMUstateSize", ALL_BUT_FATAL)
    FmuState *fs = checked_state(in, "fmi2SerializedFMUstateSize", FMUstate);
    if (!fs || !size) return fmi2Error;
    PyGILState_STATE g = gil_acquire();
    fmi2Status s;
    PyObject *data = state_bytes(in, "fmi2SerializedFMUstateSize", fs, &s);
    char *buf;
    Py_ssize_t n;
    if (data && py.PyBytes_AsStringAndSize(data, &buf, &n) == 0) *size = (size_t)n;
    else if (data) { py.PyErr_Clear(); s = fmi2Error; }
    decref(data);
    py.PyGILState_Release(g);
    return s;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    GUARD("fmi2SerializeFMUstate", ALL_BUT_FATAL)
    FmuState *fs = checked_state(in, "fmi2SerializeFMUstate", FMUstate);
    if (!fs || !serializedState) return fmi2Error;
    PyGILState_STATE g = gil_acquire();
    fmi2Status s;
    PyObject *data = state_bytes(in, "fmi2SerializeFMUstate", fs, &s);
    char *buf;
    Py_ssize_t n;
    if (data && py.PyBytes_AsStringAndSize(data, &buf, &n) == 0) {
        if ((size_t)n > size) {
            logf_(in, fmi2Error, "fmi2SerializeFMUstate: buffer of %zu bytes, the state needs %zu", size, (size_t)n);
            s = fmi2Error;
        } else {
            memcpy(serializedState, buf, (size_t)n);
        }
    } else if (data) {
        py.PyErr_Clear();
        s = fmi2Error;
    }
    decref(data);
    py.PyGILState_Release(g);
    return s;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    GUARD("fmi2DeSerializeFMUstate", ALL_BUT_FATAL)
    if (!FMUstate || (!serializedState && size)) {
        logf_(in, fmi2Error, "fmi2DeSerializeFMUstate: NULL pointer");
        return fmi2Error;
    }
    PyGILState_STATE g = gil_acquire();
    PyObject *data = py.PyBytes_FromStringAndSize(serializedState ? serializedState : "", (Py_ssize_t)size);
    PyObject *r = data ? call(in, NULL, "deserialize_fmu_state", tuple_of(1, data)) : NULL;
    fmi2Status s;
    if (!r) {
        s = escaped(in, "fmi2DeSerializeFMUstate");
    } else {
        PyObject *st = py.PySequence_GetItem(r, 0), *snap = py.PySequence_GetItem(r, 1);
        s = st ? to_status(st) : fmi2Error;
        if (s <= fmi2Warning && snap && !keep_snapshot(FMUstate, &snap, 0)) s = fmi2Error;
        if (py.PyErr_Occurred()) py.PyErr_Clear();
        decref(st); decref(snap); decref(r);
        drain(in);
        if (s == fmi2Fatal) in->state = S_FATAL;
        /* fmi2Error: bytes not from this FMU or corrupted; the instance is unchanged and usable. */
    }
    py.PyGILState_Release(g);
    return s;
}

/* ---- not supported (capability flags false) ---- */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    GUARD("fmi2GetDirectionalDerivative", ALL_BUT_FATAL)
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    logf_(in, fmi2Error, "fmi2GetDirectionalDerivative is not supported (providesDirectionalDerivative = false)");
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    GUARD("fmi2SetRealInputDerivatives", ALL_BUT_FATAL)
    (void)vr; (void)nvr; (void)order; (void)value;
    logf_(in, fmi2Error, "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs = false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    GUARD("fmi2GetRealOutputDerivatives", ALL_BUT_FATAL)
    (void)vr; (void)nvr; (void)order; (void)value;
    logf_(in, fmi2Error, "fmi2GetRealOutputDerivatives is not supported (maxOutputDerivativeOrder = 0)");
    return fmi2Error;
}
