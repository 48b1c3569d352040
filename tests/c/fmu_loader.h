/*
 * What the C importers of this project share (benches/dostep_timing.c,
 * tests/platforms/fmu_driver.c, tests/leak/lifecycle.c): the FMI 2.0 types, the loading of
 * an FMU's shared library and of the functions they call (dlopen, or LoadLibrary under
 * Windows), a logger callback and a status check. Each includes it by a relative path, so
 * that a plain `cc file.c -ldl` (or x86_64-w64-mingw32-gcc) builds it.
 */
#ifndef FMU_LOADER_H
#define FMU_LOADER_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE fmu_handle;
static inline fmu_handle fmu_dlopen(const char *path) { return LoadLibraryA(path); }
static inline void *fmu_dlsym(fmu_handle h, const char *name) { return (void *)GetProcAddress(h, name); }
static inline int fmu_dlclose(fmu_handle h) { return FreeLibrary(h) ? 0 : -1; }
static inline const char *fmu_dlerror(void) {
    static char why[32];
    snprintf(why, sizeof why, "Windows error %lu", (unsigned long)GetLastError());
    return why;
}
#else
#include <dlfcn.h>
typedef void *fmu_handle;
static inline fmu_handle fmu_dlopen(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static inline void *fmu_dlsym(fmu_handle h, const char *name) { return dlsym(h, name); }
static inline int fmu_dlclose(fmu_handle h) { return dlclose(h); }
static inline const char *fmu_dlerror(void) { return dlerror(); }
#endif

/* The FMI 2.0 types used here (fmi2TypesPlatform.h, fmi2FunctionTypes.h). */
typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef int fmi2Boolean;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef unsigned int fmi2ValueReference;
typedef const char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef struct {
    void (*logger)(void *, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

/* The functions the importers call, X(return type, name without "fmi2", parameters). */
#define FMI2_FUNCTIONS(X)                                                                                  \
    X(const char *, GetVersion, (void))                                                                    \
    X(fmi2Component, Instantiate,                                                                          \
      (fmi2String, int, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean)) \
    X(void, FreeInstance, (fmi2Component))                                                                 \
    X(fmi2Status, SetDebugLogging, (fmi2Component, fmi2Boolean, size_t, const fmi2String *))               \
    X(fmi2Status, SetupExperiment, (fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real)) \
    X(fmi2Status, EnterInitializationMode, (fmi2Component))                                                \
    X(fmi2Status, ExitInitializationMode, (fmi2Component))                                                 \
    X(fmi2Status, Terminate, (fmi2Component))                                                              \
    X(fmi2Status, Reset, (fmi2Component))                                                                  \
    X(fmi2Status, GetReal, (fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *))                \
    X(fmi2Status, GetInteger, (fmi2Component, const fmi2ValueReference *, size_t, fmi2Integer *))          \
    X(fmi2Status, GetBoolean, (fmi2Component, const fmi2ValueReference *, size_t, fmi2Boolean *))          \
    X(fmi2Status, GetString, (fmi2Component, const fmi2ValueReference *, size_t, fmi2String *))            \
    X(fmi2Status, SetReal, (fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *))          \
    X(fmi2Status, SetInteger, (fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *))    \
    X(fmi2Status, GetFMUstate, (fmi2Component, fmi2FMUstate *))                                            \
    X(fmi2Status, SetFMUstate, (fmi2Component, fmi2FMUstate))                                              \
    X(fmi2Status, FreeFMUstate, (fmi2Component, fmi2FMUstate *))                                           \
    X(fmi2Status, SerializedFMUstateSize, (fmi2Component, fmi2FMUstate, size_t *))                         \
    X(fmi2Status, SerializeFMUstate, (fmi2Component, fmi2FMUstate, fmi2Byte *, size_t))                    \
    X(fmi2Status, DeSerializeFMUstate, (fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *))          \
    X(fmi2Status, DoStep, (fmi2Component, fmi2Real, fmi2Real, fmi2Boolean))                                \
    X(fmi2Status, GetRealStatus, (fmi2Component, int, fmi2Real *))                                         \
    X(fmi2Status, GetBooleanStatus, (fmi2Component, int, fmi2Boolean *))

/* The function types as the standard names them: fmi2DoStepTYPE and so on. */
#define FMU_TYPE(ret, name, params) typedef ret fmi2##name##TYPE params;
FMI2_FUNCTIONS(FMU_TYPE)
#undef FMU_TYPE

/* A loaded library and its functions: f.DoStep(c, t, h, 1). */
typedef struct {
    fmu_handle handle;
#define FMU_FIELD(ret, name, params) fmi2##name##TYPE *name;
    FMI2_FUNCTIONS(FMU_FIELD)
#undef FMU_FIELD
} fmu_library;

/* A function every FMU exports: one missing is fatal (exit status 2), the library is no FMU. */
static inline void *fmu_symbol(fmu_handle h, const char *name) {
    void *f = fmu_dlsym(h, name);
    if (!f) {
        fprintf(stderr, "error: the library does not export %s\n", name);
        exit(2);
    }
    return f;
}

/* Loads the library at path and its functions; 0 (the reason on stderr) if it cannot be loaded. */
static inline int fmu_load(fmu_library *f, const char *path) {
    f->handle = fmu_dlopen(path);
    if (!f->handle) {
        fprintf(stderr, "error: cannot load %s: %s\n", path, fmu_dlerror());
        return 0;
    }
#define FMU_RESOLVE(ret, name, params) f->name = (fmi2##name##TYPE *)fmu_symbol(f->handle, "fmi2" #name);
    FMI2_FUNCTIONS(FMU_RESOLVE)
#undef FMU_RESOLVE
    return 1;
}

/* Unloads the library; 0 (the reason on stderr) if the loader refused. */
static inline int fmu_unload(fmu_library *f) {
    if (fmu_dlclose(f->handle) != 0) {
        fprintf(stderr, "error: cannot unload the library: %s\n", fmu_dlerror());
        return 0;
    }
    f->handle = NULL;
    return 1;
}

/* The logger callback: the message (a printf format) printed to stderr when its status is at
 * least fmu_log_from (FMU_LOG_NONE: never); fmu_log_calls counts every call. Every message
 * is formatted, printed or not, so that a memory checker reads each one. */
enum { FMU_LOG_NONE = fmi2Pending + 1 };
static int fmu_log_from = fmi2OK;
static unsigned long fmu_log_calls;
static inline void fmu_logger(void *env, fmi2String instance, fmi2Status status, fmi2String category,
                              fmi2String message, ...) {
    char text[4096];
    va_list ap;
    (void)env;
    fmu_log_calls++;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message ? message : "", ap);
    va_end(ap);
    if ((int)status < fmu_log_from) return;
    fprintf(stderr, "[%d] %s %s: %s\n", (int)status, instance ? instance : "", category ? category : "", text);
}

/* Exits with status 3 unless the call returned fmi2OK or fmi2Warning. */
#define CHECK(call)                                                           \
    do {                                                                      \
        fmi2Status s_ = (call);                                               \
        if (s_ > fmi2Warning) {                                               \
            fprintf(stderr, "error: %s returned status %d\n", #call, (int)s_); \
            exit(3);                                                          \
        }                                                                     \
    } while (0)

#endif
