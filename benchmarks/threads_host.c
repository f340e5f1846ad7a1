/*
 * Thread scaling of the TireRing FMU under a C master (issue 23, item 4: "four tires in four threads of one process
 * run >= 1.6x faster than sequentially on 2 free cores"): N_TIRES instances of one FMU in one process, each on the
 * same road, stepped N_STEPS communication steps one after the other and then each in its own pthread, PAIRS
 * interleaved pairs.  A C master calls the FMI functions with no Python of its own (fmpy's ctypes calls take and give
 * back the GIL around every FMI call of every thread), so the figure is the FMU's own scaling.
 *
 * Each pair also times a GIL-free control: the same pthreads running a dependent chain of square roots (latency-bound)
 * for as long as one tire's steps, one after the other and in parallel: what the machine gives at that moment.
 *
 * Build: gcc -std=c99 -O2 -I<fmpy>/c-code threads_host.c -o threads_host -ldl -lpthread -lm
 * Usage: threads_host FMU_DIR LIBPYTHON ROAD AXLE_Z SPEED N_TIRES N_STEPS PAIRS
 * Prints one line per pair: "PAIR seq_s par_s control_seq_s control_par_s" and exits 0 when every call returned
 * fmi2OK (the environment: PYTHONHOME and PYTHONPATH as for fmu_build/c_host/tire_host.c).
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"
#include "../fmu_build/c_host/md_scan.h"

#define MAX_TIRES 16

static fmi2DoStepTYPE *do_step;
static fmi2Component tires[MAX_TIRES];
static double t_now[MAX_TIRES];
static int n_steps;
static volatile sig_atomic_t failed; /* set by any tire's thread on a failed step */
static double dt = 1e-3;

/* the FMU's value reference of `name`, or exit(3) */
static fmi2ValueReference vr_of(const char *xml, const char *name) {
    long vr = value_reference(xml, name);
    if (vr < 0) { fprintf(stderr, "no variable %s\n", name); exit(3); }
    return (fmi2ValueReference)vr;
}

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env; (void)category;
    if (status == fmi2OK) return;
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    fprintf(stderr, "[%s] status %d: %s\n", instance, (int)status, text);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* n_steps communication steps of tire k, from where its last run ended. */
static void *run_tire(void *arg) {
    int k = (int)(long)arg;
    for (int i = 0; i < n_steps; i++) {
        if (do_step(tires[k], t_now[k], dt, fmi2True) != fmi2OK) { failed = 1; break; }
        t_now[k] += dt;
    }
    return NULL;
}

/* The control: a dependent chain of square roots of `iterations` links (GIL-free, latency-bound). */
static long control_iterations;
static volatile double control_sink;
static void *run_control(void *arg) {
    (void)arg;
    double x = 2.0;
    for (long i = 0; i < control_iterations; i++) x = sqrt(x + 1.0);
    control_sink = x;
    return NULL;
}

/* Wall time [s] of fn for every tire, one after the other (parallel = 0) or each in its own thread. */
static double timed(void *(*fn)(void *), int n, int parallel) {
    pthread_t th[MAX_TIRES];
    double t0 = now();
    if (parallel) {
        for (int k = 0; k < n; k++) pthread_create(&th[k], NULL, fn, (void *)(long)k);
        for (int k = 0; k < n; k++) pthread_join(th[k], NULL);
    } else {
        for (int k = 0; k < n; k++) fn((void *)(long)k);
    }
    return now() - t0;
}

int main(int argc, char **argv) {
    if (argc < 9) {
        fprintf(stderr, "usage: %s FMU_DIR LIBPYTHON ROAD AXLE_Z SPEED N_TIRES N_STEPS PAIRS\n", argv[0]);
        return 2;
    }
    const char *dir = argv[1], *road = argv[3];
    double axle_z = atof(argv[4]), speed = atof(argv[5]);
    int n = atoi(argv[6]), pairs = atoi(argv[8]);
    n_steps = atoi(argv[7]);
    if (n < 1 || n > MAX_TIRES || n_steps < 1 || pairs < 1) { fprintf(stderr, "bad counts\n"); return 2; }
    if (argv[2][0] && !dlopen(argv[2], RTLD_NOW | RTLD_GLOBAL)) {
        fprintf(stderr, "cannot load %s: %s\n", argv[2], dlerror());
        return 3;
    }
    char path[4096], guid[128], model_id[128];
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    if (!xml || !attribute(strstr(xml, "<fmiModelDescription"), "guid", guid, sizeof guid) ||
        !attribute(strstr(xml, "<CoSimulation"), "modelIdentifier", model_id, sizeof model_id)) {
        fprintf(stderr, "cannot read %s\n", path);
        return 3;
    }
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, model_id);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "cannot load %s: %s\n", path, dlerror()); return 3; }
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)dlsym(lib, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)dlsym(lib, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = (fmi2EnterInitializationModeTYPE *)dlsym(lib, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *leave = (fmi2ExitInitializationModeTYPE *)dlsym(lib, "fmi2ExitInitializationMode");
    fmi2SetRealTYPE *set_real = (fmi2SetRealTYPE *)dlsym(lib, "fmi2SetReal");
    fmi2SetStringTYPE *set_string = (fmi2SetStringTYPE *)dlsym(lib, "fmi2SetString");
    fmi2FreeInstanceTYPE *free_instance = (fmi2FreeInstanceTYPE *)dlsym(lib, "fmi2FreeInstance");
    do_step = (fmi2DoStepTYPE *)dlsym(lib, "fmi2DoStep");
    if (!instantiate || !setup || !enter || !leave || !set_real || !set_string || !free_instance || !do_step) {
        fprintf(stderr, "missing FMI symbols\n");
        return 3;
    }
    fmi2ValueReference vr_road = vr_of(xml, "road_profile");
    fmi2ValueReference vr_in[2] = {vr_of(xml, "axle_z"), vr_of(xml, "speed")};
    fmi2Real in[2] = {axle_z, speed};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    char resources[4200];
    snprintf(resources, sizeof resources, "file://%s/resources", dir);
    for (int k = 0; k < n; k++) {
        char name[32];
        snprintf(name, sizeof name, "tire%d", k);
        tires[k] = instantiate(name, fmi2CoSimulation, guid, resources, &callbacks, fmi2False, fmi2False);
        if (!tires[k] || setup(tires[k], fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
            enter(tires[k]) != fmi2OK || set_string(tires[k], &vr_road, 1, &road) != fmi2OK ||
            set_real(tires[k], vr_in, 2, in) != fmi2OK || leave(tires[k]) != fmi2OK) {
            fprintf(stderr, "initialisation of tire %d failed\n", k);
            return 4;
        }
    }
    int warm = n_steps;
    n_steps = 50;
    timed(run_tire, n, 0); /* warm-up: the kernels loaded, the flat table's points of this load */
    n_steps = warm;
    /* the control's chain: as long as one tire's run, from a short calibration */
    control_iterations = 1000000;
    double c1 = timed(run_control, 1, 0);
    double one_tire = timed(run_tire, 1, 0);
    control_iterations = (long)(1e6 * one_tire / (c1 > 0 ? c1 : 1e-3));
    for (int p = 0; p < pairs && !failed; p++) {
        double seq = timed(run_tire, n, 0), par = timed(run_tire, n, 1);
        double cseq = timed(run_control, n, 0), cpar = timed(run_control, n, 1);
        printf("PAIR %.6f %.6f %.6f %.6f\n", seq, par, cseq, cpar);
        fflush(stdout);
    }
    for (int k = 0; k < n; k++) free_instance(tires[k]);
    free(xml);
    return failed ? 4 : 0;
}
