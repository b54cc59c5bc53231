/*
 * C test harness for the envlight C ABI (include/envlight.h), linked against libenvlight.so.
 *
 * It calls every exported function with valid and invalid input and checks exact statuses,
 * finiteness, outputs left untouched on error (sentinel-filled buffers), layout invariance of the
 * frame descriptor, thread safety (8 threads vs single-threaded results) and 1,000 create/free
 * cycles. SH results are checked against an independent implementation of the SH contract
 * written here in C (basis, rotation by evaluation, irradiance, Unity scale).
 *
 * Usage: harness [--fixture tests/fixtures/mean_color.onnx] [--nonfinite-model tests/c/nonfinite.onnx]
 *                [--non-ort-lib ABS_PATH] [--bound-models DIR] [--ort-copy ABS_PATH] [--no-uaf]
 *   --bound-models  tests/c/models: model-size bounds and external data (needs ORT)
 *   --ort-copy      a copy of ONNX Runtime at another path: a second runtime must be refused
 *   --no-uaf  skip the use-after-free probe (run.sh passes it under valgrind, which would rightly
 *             flag the deliberate read of freed memory).
 * Last line of output: "N passed, N failed"; exit status 0 only when nothing failed.
 */
#include "harness.h"

int main(int argc, char **argv) {
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--fixture") == 0 && i + 1 < argc) g_fixture = argv[++i];
        else if (strcmp(argv[i], "--nonfinite-model") == 0 && i + 1 < argc) g_nonfinite = argv[++i];
        else if (strcmp(argv[i], "--non-ort-lib") == 0 && i + 1 < argc) g_non_ort_lib = argv[++i];
        else if (strcmp(argv[i], "--bound-models") == 0 && i + 1 < argc) g_bound_models = argv[++i];
        else if (strcmp(argv[i], "--ort-copy") == 0 && i + 1 < argc) g_ort_copy = argv[++i];
        else if (strcmp(argv[i], "--no-uaf") == 0) g_uaf = 0;
        else {
            fprintf(stderr, "usage: %s [--fixture PATH] [--nonfinite-model PATH] [--non-ort-lib ABS_PATH]\n"
                    "       [--bound-models DIR] [--ort-copy ABS_PATH] [--no-uaf]\n",
                    argv[0]);
            return 2;
        }
    }
    printf("envlight %s C harness\n", envlight_version());
    test_info();
    test_sh_rotate();
    test_sh_unity();
    test_sh_irradiance();
    test_sh_dering_and_dominant();
    test_estimate_sh();
    test_config_and_new();
    test_ort_path();
    test_estimate_errors();
    test_hardening();
    envlight_estimator *cl = new_classical();
    test_layouts(cl, "classical");
    envlight_estimator_free(cl);
    if (g_have_ort) {
        envlight_config c = ENVLIGHT_CONFIG_INIT;
        envlight_config_default(&c);
        c.method = ENVLIGHT_METHOD_CNN;
        c.model_path = g_fixture;
        c.fallback_to_classical = 0;
        envlight_estimator *cn = NULL;
        EXPECT(ENVLIGHT_OK, envlight_estimator_new(&c, &cn));
        if (cn) test_layouts(cn, "cnn-fixture");
        envlight_estimator_free(cn);
    }
    test_classical_closed_forms();
    test_world_probe();
    test_reflections();
    test_threads();
    test_create_free_cycles();
    printf("%d passed, %d failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
