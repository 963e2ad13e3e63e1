/* The FMI 2.0 unit's front library: every fmi2* call is passed on to pythonfmu's library, and a rejected call is
 * reported as fmi2Error.
 *
 * Why: pythonfmu 0.7's wrapper returns fmi2OK from fmi2Set* whatever the Python side does, and fmi2Discard as the
 * only failure of fmi2DoStep; a Python exception becomes fmi2Fatal and leaves the instance unusable (fmu/README.md,
 * "Bad input"). The Python unit therefore never raises; it records whether the call it just served was rejected and
 * answers fmi2GetInteger for the reserved value reference LOOKREACH_STATUS_VR, which is not in the model description.
 * This library asks for it after each call that can be rejected and turns a rejection into fmi2Error. A refused
 * step (fmi2Discard from pythonfmu; the unit refuses steps only for bad input) becomes fmi2Error too.
 *
 * fmu/build.py compiles this file into binaries/linux64/<modelIdentifier>.so and renames pythonfmu's library to
 * <modelIdentifier>_pythonfmu.so in the same folder, where this library finds it (dladdr of itself).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

/* FMI 2.0 types (fmi2TypesPlatform.h / fmi2FunctionTypes.h), declared here so the build needs no FMI headers. */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* Must equal fmu.slave2.STATUS_VR. */
#define LOOKREACH_STATUS_VR 4294967295u
#define EXPORT __attribute__((visibility("default")))

static void *inner;
static char load_error[PATH_MAX + 256];

/* Resolve one symbol of pythonfmu's library, loading it on first use. */
static void *sym(const char *name) {
    if (!inner) {
        Dl_info info;
        char path[PATH_MAX];
        if (!dladdr((void *)&sym, &info) || !info.dli_fname) {
            snprintf(load_error, sizeof load_error, "lookreach front library: cannot locate itself");
            return NULL;
        }
        const char *dot = strrchr(info.dli_fname, '.');
        size_t stem = dot ? (size_t)(dot - info.dli_fname) : strlen(info.dli_fname);
        snprintf(path, sizeof path, "%.*s_pythonfmu%s", (int)stem, info.dli_fname, dot ? dot : "");
        inner = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (!inner) {
            snprintf(load_error, sizeof load_error, "lookreach front library: %s", dlerror());
            return NULL;
        }
    }
    return dlsym(inner, name);
}

#define INNER(name, type) ((type)sym(#name))

/* 1 if the unit rejected the call it served last, 0 if not, -1 if it could not be asked. */
static int rejected(fmi2Component c) {
    typedef fmi2Status (*get_t)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
    get_t get = INNER(fmi2GetInteger, get_t);
    const fmi2ValueReference vr = LOOKREACH_STATUS_VR;
    fmi2Integer flag = 0;
    if (!get || get(c, &vr, 1, &flag) != fmi2OK) return -1;
    return flag != 0;
}

/* A call that returned fmi2OK but was rejected by the unit is an fmi2Error (the unit has logged the reason). */
static fmi2Status checked(fmi2Component c, fmi2Status status) {
    if (status == fmi2OK && rejected(c) == 1) return fmi2Error;
    return status;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                                     fmi2Boolean logging) {
    typedef fmi2Component (*f_t)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                                 fmi2Boolean, fmi2Boolean);
    f_t f = INNER(fmi2Instantiate, f_t);
    if (!f) {
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, name, fmi2Fatal, "logStatusFatal", "%s",
                              load_error[0] ? load_error : "lookreach front library: fmi2Instantiate not found");
        return NULL;
    }
    return f(name, type, guid, resources, functions, visible, logging);
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    typedef void (*f_t)(fmi2Component);
    f_t f = INNER(fmi2FreeInstance, f_t);
    if (f) f(c);
}

/* Calls passed on unchanged. */
#define PASS(name, params, args)                       \
    EXPORT fmi2Status name params {                    \
        typedef fmi2Status(*f_t) params;               \
        f_t f = INNER(name, f_t);                      \
        return f ? f args : fmi2Fatal;                 \
    }

/* Calls the unit can reject: fmi2OK is checked against the unit's verdict. */
#define CHECK(name, params, args)                      \
    EXPORT fmi2Status name params {                    \
        typedef fmi2Status(*f_t) params;               \
        f_t f = INNER(name, f_t);                      \
        return f ? checked(c, f args) : fmi2Fatal;     \
    }

PASS(fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]),
     (c, on, n, categories))
CHECK(fmi2SetupExperiment, (fmi2Component c, fmi2Boolean tol_on, fmi2Real tol, fmi2Real start, fmi2Boolean stop_on,
                            fmi2Real stop),
      (c, tol_on, tol, start, stop_on, stop))
CHECK(fmi2EnterInitializationMode, (fmi2Component c), (c))
CHECK(fmi2ExitInitializationMode, (fmi2Component c), (c))
CHECK(fmi2Terminate, (fmi2Component c), (c))
CHECK(fmi2Reset, (fmi2Component c), (c))

CHECK(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]), (c, vr, n, v))
CHECK(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]), (c, vr, n, v))
CHECK(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]), (c, vr, n, v))
CHECK(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]), (c, vr, n, v))
CHECK(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]), (c, vr, n, v))
CHECK(fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]),
      (c, vr, n, v))
CHECK(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]),
      (c, vr, n, v))
CHECK(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]),
      (c, vr, n, v))

CHECK(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))
CHECK(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (c, s))
PASS(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))
CHECK(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *size), (c, s, size))
CHECK(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t size), (c, s, bytes, size))
CHECK(fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *s),
      (c, bytes, size, s))
PASS(fmi2GetDirectionalDerivative, (fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                    const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]),
     (c, u, nu, z, nz, dv, dz))

PASS(fmi2SetRealInputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[],
                                   const fmi2Real v[]),
     (c, vr, n, o, v))
PASS(fmi2GetRealOutputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[],
                                    fmi2Real v[]),
     (c, vr, n, o, v))
PASS(fmi2CancelStep, (fmi2Component c), (c))
PASS(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Status *v), (c, k, v))
PASS(fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Real *v), (c, k, v))
PASS(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Integer *v), (c, k, v))
PASS(fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v), (c, k, v))
PASS(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind k, fmi2String *v), (c, k, v))

/* The unit refuses a step only after bad input (logged with the reason): that is an error, not a discard. */
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    typedef fmi2Status (*f_t)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    f_t f = INNER(fmi2DoStep, f_t);
    if (!f) return fmi2Fatal;
    fmi2Status status = f(c, t, h, no_prior);
    return status == fmi2Discard ? fmi2Error : status;
}
