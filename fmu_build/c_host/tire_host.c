/*
 * Minimal FMI 2.0 co-simulation master in C: loads the TireRing FMU from an extracted FMU directory, runs
 * static equilibrium + a few communication steps and prints the tire load Fz.
 *
 * The FMU's binary (fmu_build/native/fmi2_python.c) finds the Python C API at run time: if the host has no
 * libpython loaded, it loads $TIRE_FMU_LIBPYTHON or the build's libpython itself.  A host may also load one
 * first (the optional LIBPYTHON argument: dlopen(libpython, RTLD_NOW | RTLD_GLOBAL)).  PYTHONHOME /
 * PYTHONPATH must point at a Python environment that has numpy and scipy (the FMU carries its own code).
 *
 * Build: gcc -std=c99 -O2 -I<fmpy>/c-code tire_host.c -o tire_host -ldl
 * Usage: tire_host FMU_DIR [LIBPYTHON or ""] [N_STEPS] [DT]
 * Exit status: 0 if every call returned fmi2OK, Fz is finite and > 0, a NaN input was refused with fmi2Error
 * (fmi2Terminated true, the outputs unchanged) and the run went on from the state saved before it
 * (fmi2SetFMUstate), a wrong GUID was refused, and fmi2DoStep after fmi2Terminate returned fmi2Error.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "md_scan.h"

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    printf("[%s] status %d %s: %s\n", instance, (int)status, category ? category : "", text);
}

#define LOAD(name)                                                                  \
    name##TYPE *name = (name##TYPE *)dlsym(lib, #name);                             \
    if (!name) { fprintf(stderr, "missing symbol %s\n", #name); return 3; }

#define CHECK(call)                                                                 \
    do {                                                                            \
        fmi2Status s_ = (call);                                                     \
        if (s_ != fmi2OK) { fprintf(stderr, "%s returned %d\n", #call, (int)s_); return 4; } \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s FMU_DIR [LIBPYTHON] [N_STEPS] [DT]\n", argv[0]);
        return 2;
    }
    const char *dir = argv[1];
    const char *libpython = argc > 2 && argv[2][0] ? argv[2] : getenv("TIRE_HOST_LIBPYTHON");
    int n_steps = argc > 3 ? atoi(argv[3]) : 50;
    double dt = argc > 4 ? atof(argv[4]) : 1e-3;

    if (libpython) { /* make the Python C API visible to the FMU binary */
        if (!dlopen(libpython, RTLD_NOW | RTLD_GLOBAL)) {
            fprintf(stderr, "cannot load %s: %s\n", libpython, dlerror());
            return 3;
        }
    }

    char path[4096];
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    if (!xml) { fprintf(stderr, "cannot read %s\n", path); return 3; }
    char guid[128], model_id[128];
    const char *root = strstr(xml, "<fmiModelDescription");
    const char *cs = strstr(xml, "<CoSimulation");
    if (!root || !cs || !attribute(root, "guid", guid, sizeof guid) ||
        !attribute(cs, "modelIdentifier", model_id, sizeof model_id)) {
        fprintf(stderr, "cannot parse guid/modelIdentifier\n");
        return 3;
    }
    long vr_fz = value_reference(xml, "Fz"), vr_axle_z = value_reference(xml, "axle_z");
    long vr_speed = value_reference(xml, "speed"), vr_n_nodes = value_reference(xml, "n_nodes");
    long vr_n_modes = value_reference(xml, "n_modes");
    if (vr_fz < 0 || vr_axle_z < 0 || vr_speed < 0 || vr_n_nodes < 0 || vr_n_modes < 0) {
        fprintf(stderr, "variables Fz/axle_z/speed/n_nodes/n_modes not found\n");
        return 3;
    }

    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, model_id);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "cannot load %s: %s\n", path, dlerror()); return 3; }
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2SetInteger) LOAD(fmi2GetReal)
    LOAD(fmi2DoStep) LOAD(fmi2Terminate) LOAD(fmi2FreeInstance) LOAD(fmi2GetBooleanStatus)
    LOAD(fmi2GetFMUstate) LOAD(fmi2SetFMUstate) LOAD(fmi2FreeFMUstate)

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    char resources[4200];
    snprintf(resources, sizeof resources, "file://%s/resources", dir);
    /* A wrong GUID (another build's modelDescription.xml) must be refused. */
    fmi2Component wrong = fmi2Instantiate("wrong_guid", fmi2CoSimulation, "{00000000-0000-5000-8000-000000000000}",
                                          resources, &callbacks, fmi2False, fmi2False);
    if (wrong) { fprintf(stderr, "a wrong GUID was accepted\n"); return 4; }
    fmi2Component c = fmi2Instantiate("tire", fmi2CoSimulation, guid, resources, &callbacks, fmi2False, fmi2True);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 4; }

    fmi2ValueReference vr_int[2] = {(fmi2ValueReference)vr_n_nodes, (fmi2ValueReference)vr_n_modes};
    fmi2Integer mesh[2] = {120, 20}; /* a small mesh: this is a loading test, not a physics run */
    CHECK(fmi2SetInteger(c, vr_int, 2, mesh));
    CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(fmi2EnterInitializationMode(c));
    fmi2ValueReference vr_in[2] = {(fmi2ValueReference)vr_axle_z, (fmi2ValueReference)vr_speed};
    fmi2Real in[2] = {0.31, 30.0 / 3.6};
    CHECK(fmi2SetReal(c, vr_in, 2, in));
    CHECK(fmi2ExitInitializationMode(c));

    fmi2ValueReference vr_out = (fmi2ValueReference)vr_fz;
    fmi2Real fz = 0.0;
    CHECK(fmi2GetReal(c, &vr_out, 1, &fz));
    printf("t = %.6f s  Fz = %.6f N (static equilibrium)\n", 0.0, fz);
    double t = 0.0;
    for (int k = 0; k < n_steps; k++) {
        CHECK(fmi2SetReal(c, vr_in, 2, in));
        CHECK(fmi2DoStep(c, t, dt, fmi2True));
        t += dt;
    }
    CHECK(fmi2GetReal(c, &vr_out, 1, &fz));
    printf("t = %.6f s  Fz = %.6f N\n", t, fz);

    /* A NaN input is the master's error: fmi2Error (never fmi2Fatal), the outputs unchanged and finite; the way
     * back is the state saved before the step (or fmi2Reset). */
    fmi2FMUstate saved = NULL;
    CHECK(fmi2GetFMUstate(c, &saved));
    fmi2Real bad[2] = {NAN, 30.0 / 3.6};
    CHECK(fmi2SetReal(c, vr_in, 2, bad));
    fmi2Status s = fmi2DoStep(c, t, dt, fmi2True);
    fmi2Real fz_after = NAN;
    CHECK(fmi2GetReal(c, &vr_out, 1, &fz_after));
    printf("NaN axle_z: fmi2DoStep status %d (3 = fmi2Error), Fz still %.6f N\n", (int)s, fz_after);
    fmi2Boolean wants_stop = fmi2False;
    CHECK(fmi2GetBooleanStatus(c, fmi2Terminated, &wants_stop));
    printf("after the Error: fmi2Terminated = %d (1: restore a state or reset)\n", (int)wants_stop);
    CHECK(fmi2SetFMUstate(c, saved));
    CHECK(fmi2FreeFMUstate(c, &saved));
    CHECK(fmi2SetReal(c, vr_in, 2, in));
    CHECK(fmi2DoStep(c, t, dt, fmi2True)); /* the step again, from the restored state */
    printf("after fmi2SetFMUstate: the step again returned fmi2OK\n");

    CHECK(fmi2Terminate(c));
    fmi2Status after_terminate = fmi2DoStep(c, t + dt, dt, fmi2True);
    printf("fmi2DoStep after fmi2Terminate: status %d (3 = fmi2Error)\n", (int)after_terminate);
    fmi2FreeInstance(c);
    free(xml);
    int ok = isfinite(fz) && fz > 0.0 && s == fmi2Error && fz_after == fz && wants_stop == fmi2True &&
             after_terminate == fmi2Error;
    printf("%s\n", ok ? "C host: OK" : "C host: FAILED");
    return ok ? 0 : 1;
}
