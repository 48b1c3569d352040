/*
 * A minimal FMI 2.0 Co-Simulation importer in C, built for Windows with mingw-w64 (and
 * natively on Linux, for the comparison): loads an FMU's shared library, then
 * instantiate, setupExperiment, initialize, a flight of doSteps, state save/restore
 * (fmi2GetFMUstate/fmi2SetFMUstate and serialize/deserialize), terminate, free.
 *
 * usage: fmu_driver LIBRARY RESOURCE_URI GUID VR STOP_TIME STEP
 *
 * Prints "z <time> <value>" (%.17g) after every step for the real variable VR, then
 * "restored <how> identical" for each restore whose second half repeats the first run bit
 * for bit. Exit status 0 only if every call returned fmi2OK or fmi2Warning (a physical limit
 * logged, e.g. an envelope over its rating) and both restores repeated it.
 * tests/e2e/test_platforms.py runs it under Wine and compares with the Linux library.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../c/fmu_loader.h"

int main(int argc, char **argv) {
    if (argc != 7) {
        fprintf(stderr, "usage: %s LIBRARY RESOURCE_URI GUID VR STOP_TIME STEP\n", argv[0]);
        return 1;
    }
    const char *uri = argv[2], *guid = argv[3];
    fmi2ValueReference vr = (fmi2ValueReference)strtoul(argv[4], NULL, 10);
    double stop = atof(argv[5]), h = atof(argv[6]);
    long n = (long)(stop / h + 0.5), half = n / 2;
    if (n < 2 || h <= 0) {
        fprintf(stderr, "error: STOP_TIME/STEP must give at least two steps\n");
        return 1;
    }
    fmu_library f;
    if (!fmu_load(&f, argv[1])) return 2;
    if (strcmp(f.GetVersion(), "2.0") != 0) {
        fprintf(stderr, "error: fmi2GetVersion() = %s\n", f.GetVersion());
        return 3;
    }

    fmi2CallbackFunctions cb = {fmu_logger, calloc, free, NULL, NULL};
    fmi2Component c = f.Instantiate("driver", 1 /* fmi2CoSimulation */, guid, uri, &cb, 0, 0);
    if (!c) {
        fprintf(stderr, "error: fmi2Instantiate returned NULL\n");
        return 3;
    }
    CHECK(f.SetupExperiment(c, 0, 0.0, 0.0, 1, stop));
    CHECK(f.EnterInitializationMode(c));
    CHECK(f.ExitInitializationMode(c));

    double *z = malloc(sizeof(double) * (size_t)n);
    fmi2FMUstate mid = NULL;
    for (long i = 0; i < n; i++) {
        if (i == half) CHECK(f.GetFMUstate(c, &mid));
        CHECK(f.DoStep(c, i * h, h, 1));
        CHECK(f.GetReal(c, &vr, 1, &z[i]));
        printf("z %.17g %.17g\n", (i + 1) * h, z[i]);
    }

    /* The serialized copy of the mid-flight state, deserialized into a new state. */
    size_t size = 0;
    CHECK(f.SerializedFMUstateSize(c, mid, &size));
    fmi2Byte *bytes = malloc(size);
    CHECK(f.SerializeFMUstate(c, mid, bytes, size));
    fmi2FMUstate copy = NULL;
    CHECK(f.DeSerializeFMUstate(c, bytes, size, &copy));

    const char *how[2] = {"getFMUstate", "deserialized"};
    fmi2FMUstate states[2] = {mid, copy};
    int bad = 0;
    for (int k = 0; k < 2; k++) {
        CHECK(f.SetFMUstate(c, states[k]));
        long diff = -1;
        for (long i = half; i < n; i++) {
            double v;
            CHECK(f.DoStep(c, i * h, h, 1));
            CHECK(f.GetReal(c, &vr, 1, &v));
            if (diff < 0 && memcmp(&v, &z[i], sizeof v) != 0) diff = i;
        }
        if (diff < 0) {
            printf("restored %s identical\n", how[k]);
        } else {
            printf("restored %s differs at step %ld\n", how[k], diff);
            bad = 1;
        }
    }
    CHECK(f.FreeFMUstate(c, &mid));
    CHECK(f.FreeFMUstate(c, &copy));
    CHECK(f.Terminate(c));
    f.FreeInstance(c);
    free(bytes);
    free(z);
    return bad ? 4 : 0;
}
