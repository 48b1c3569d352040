/* The whole FMI 2.0 co-simulation life cycle of one unpacked FMU of this project (the
 * aerobot's two, the environment's, the controller's), as a C importer drives it, for a
 * leak checker (tests/leak/run): instantiate, a short run (the aerobot: a flight with the
 * pump and the vent; the others: their inputs read and written back each step), every
 * getter, get/set/serialize/deserialize/free FMU states (one left for fmi2FreeInstance to
 * free), reset and a second initialization, terminate, free; and the refusals that
 * allocate on their way (wrong GUID, unknown value references, corrupt serialized states);
 * then the library is unloaded, loaded again for one more instance and unloaded (its
 * process-wide caches are released by its destructor: nothing is left). The binary is binaries/linux64/<modelIdentifier>.so, as an importer finds it.
 *
 * usage: lifecycle <unpacked FMU directory> <number of 60 s steps>
 * Exit status 0 when every call returned the status expected, 1 otherwise. */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../c/fmu_loader.h"

static int failures;

#define EXPECT(call, want)                                                                  \
    do {                                                                                    \
        fmi2Status got_ = (call);                                                           \
        if (got_ != (want)) {                                                               \
            fprintf(stderr, "lifecycle: %s returned %d, expected %d\n", #call, (int)got_,    \
                    (int)(want));                                                           \
            failures++;                                                                     \
        }                                                                                   \
    } while (0)

/* An attribute (the first " name=\"...\"") of modelDescription.xml. */
static char *read_attribute(const char *dir, const char *name) {
    char path[4096], *text, *p, *q;
    FILE *f;
    long n;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    f = fopen(path, "rb");
    if (!f) {
        perror(path);
        exit(2);
    }
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    rewind(f);
    text = calloc(1, (size_t)n + 1);
    if (fread(text, 1, (size_t)n, f) != (size_t)n) exit(2);
    fclose(f);
    {
        char key[64];
        snprintf(key, sizeof key, " %s=\"", name);
        p = strstr(text, key);
        if (!p) exit(2);
        p += strlen(key);
    }
    q = strchr(p, '"');
    *q = 0;
    p = strdup(p);
    free(text);
    return p;
}

int main(int argc, char **argv) {
    char so[4096], uri[4096];
    char *guid, *id;
    int steps, k, aerobot;
    fmi2CallbackFunctions cb = {fmu_logger, NULL, NULL, NULL, NULL};
    fmu_library f;
    fmi2Component c;
    fmi2FMUstate s1 = NULL, s2 = NULL, s3 = NULL, leftover = NULL;
    size_t size = 0;
    char *bytes, *corrupt;
    double t = 0.0, x;
    fmi2ValueReference vr;

    if (argc != 3) {
        fprintf(stderr, "usage: lifecycle <unpacked FMU directory> <steps>\n");
        return 2;
    }
    steps = atoi(argv[2]);
    fmu_log_from = getenv("LEAK_VERBOSE") ? fmi2OK : FMU_LOG_NONE;
    id = read_attribute(argv[1], "modelIdentifier");
    aerobot = strcmp(id, "aerobot") == 0;
    snprintf(so, sizeof so, "%s/binaries/linux64/%s.so", argv[1], id);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
    if (!fmu_load(&f, so)) return 2;
    guid = read_attribute(argv[1], "guid");

    /* A refused instantiation (wrong GUID) frees what it built. */
    if (f.Instantiate("wrong", 1, "{not-this-fmu}", uri, &cb, 0, 1) != NULL) {
        fprintf(stderr, "lifecycle: a wrong GUID was accepted\n");
        failures++;
    }

    c = f.Instantiate("leak", 1, guid, uri, &cb, 0, 1);
    if (!c) {
        fprintf(stderr, "lifecycle: fmi2Instantiate failed\n");
        return 1;
    }
    EXPECT(f.SetDebugLogging(c, 1, 0, NULL), fmi2OK);
    EXPECT(f.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    EXPECT(f.EnterInitializationMode(c), fmi2OK);
    /* The aerobot: m_ZP, an output read in initialization mode, builds the initial state,
     * and a set of free_lift0 drops it. The others: their first input read and set. */
    vr = aerobot ? 220 : 1;
    EXPECT(f.GetReal(c, &vr, 1, &x), fmi2OK);
    vr = aerobot ? 171 : 1;
    EXPECT(f.GetReal(c, &vr, 1, &x), fmi2OK);
    EXPECT(f.SetReal(c, &vr, 1, &x), fmi2OK);
    EXPECT(f.ExitInitializationMode(c), fmi2OK);

    for (k = 0; k < steps; k++) {
        double pump = k < steps / 3 ? 1.0 : 0.0, vent = k >= 2 * steps / 3 ? 1.0 : 0.0;
        fmi2ValueReference cmd[2] = {1, 2};
        double v[2] = {pump, vent};
        if (!aerobot) /* inputs 1 and 2 (the controller's z and dP_SP, the environment's z and lat) */
            EXPECT(f.GetReal(c, cmd, 2, v), fmi2OK);
        EXPECT(f.SetReal(c, cmd, 2, v), fmi2OK);
        EXPECT(f.DoStep(c, t, 60.0, 1), fmi2OK);
        t += 60.0;
        if (k == steps / 2) {
            EXPECT(f.GetFMUstate(c, &s1), fmi2OK);
        }
    }
    EXPECT(f.GetRealStatus(c, 2 /* fmi2LastSuccessfulTime */, &x), fmi2OK);

    /* States: overwrite s1 in place, serialize, deserialize, restore, continue. */
    EXPECT(f.GetFMUstate(c, &s2), fmi2OK);
    EXPECT(f.SetFMUstate(c, s1), fmi2OK);
    EXPECT(f.GetFMUstate(c, &s1), fmi2OK);
    EXPECT(f.SerializedFMUstateSize(c, s2, &size), fmi2OK);
    bytes = malloc(size);
    EXPECT(f.SerializeFMUstate(c, s2, bytes, size), fmi2OK);
    EXPECT(f.DeSerializeFMUstate(c, bytes, size, &s3), fmi2OK);
    EXPECT(f.SetFMUstate(c, s3), fmi2OK);
    EXPECT(f.DoStep(c, t, 60.0, 0), fmi2OK);
    t += 60.0;
    corrupt = bytes;
    EXPECT(f.FreeFMUstate(c, &s1), fmi2OK);
    EXPECT(f.FreeFMUstate(c, &s2), fmi2OK);
    EXPECT(f.FreeFMUstate(c, &s3), fmi2OK);
    /* Left for fmi2FreeInstance. */
    EXPECT(f.GetFMUstate(c, &leftover), fmi2OK);

    {
        fmi2Boolean term = 0;
        EXPECT(f.GetBooleanStatus(c, 3 /* fmi2Terminated */, &term), fmi2OK);
    }
    EXPECT(f.Terminate(c), fmi2OK);

    /* Reset drops the simulation; a second setup and initialization mode on the same
     * instance (not a second initialization: it would only repeat the first's shape
     * table, a second of native time and a minute under valgrind). */
    EXPECT(f.Reset(c), fmi2OK);
    EXPECT(f.SetupExperiment(c, 1, 1e-6, 0.0, 1, 600.0), fmi2OK);
    EXPECT(f.EnterInitializationMode(c), fmi2OK);
    vr = aerobot ? 171 : 1;
    if (aerobot)
        x = 0.3;
    else
        EXPECT(f.GetReal(c, &vr, 1, &x), fmi2OK);
    EXPECT(f.SetReal(c, &vr, 1, &x), fmi2OK);

    /* The refusals, each answered with fmi2Error (a message allocated, logged, freed),
     * which puts the instance in the error state: fmi2Reset after each. */
    EXPECT(f.Reset(c), fmi2OK);
    EXPECT(f.DoStep(c, 0.0, 60.0, 1), fmi2Error); /* before initialization */
    EXPECT(f.Reset(c), fmi2OK);
    /* Every value reference up to 400, each base type: the unknown ones and the type
     * mismatches are refused. */
    for (vr = 0; vr < 400; vr++) {
        fmi2Integer i;
        fmi2Boolean b;
        fmi2String str;
        if (f.GetReal(c, &vr, 1, &x) != fmi2OK) EXPECT(f.Reset(c), fmi2OK);
        if (f.GetInteger(c, &vr, 1, &i) != fmi2OK) EXPECT(f.Reset(c), fmi2OK);
        if (f.GetBoolean(c, &vr, 1, &b) != fmi2OK) EXPECT(f.Reset(c), fmi2OK);
        if (f.GetString(c, &vr, 1, &str) != fmi2OK) EXPECT(f.Reset(c), fmi2OK);
    }
    /* Corrupt and truncated bytes are refused. */
    corrupt[size / 2] ^= 0x55;
    EXPECT(f.DeSerializeFMUstate(c, corrupt, size, &s3), fmi2Error);
    EXPECT(f.Reset(c), fmi2OK);
    EXPECT(f.DeSerializeFMUstate(c, corrupt, size / 3, &s3), fmi2Error);
    free(corrupt);
    f.FreeInstance(c);

    /* Unloaded and loaded again (as an importer that closes one FMU and opens the next
     * does): the process-wide caches (each resource folder's design point and GUID, the
     * shape tables, the value-reference index) are released when the library is unloaded,
     * so a load leaves nothing behind. A second instance of the new load checks it works. */
    {
        if (!fmu_unload(&f)) failures++;
        if (!fmu_load(&f, so)) return 1;
        c = f.Instantiate("again", 1, guid, uri, &cb, 0, 1);
        if (!c) {
            fprintf(stderr, "lifecycle: fmi2Instantiate after a reload failed\n");
            failures++;
        } else {
            f.FreeInstance(c);
        }
        if (!fmu_unload(&f)) failures++;
    }
    free(guid);
    free(id);
    fprintf(stderr, "lifecycle: %s: %d steps, %lu log calls, %d failures\n", argv[1], steps, fmu_log_calls, failures);
    return failures ? 1 : 0;
}
