/* The C harness: estimation, configuration, runtime paths, statuses, frame layouts, closed forms, the world probe and reflections. */
#include "harness.h"

void test_estimate_sh(void) {
    float out[27];
    uint8_t *img = make_uniform_rgba(64, 48, 128, 128, 128);
    int32_t st = envlight_estimate_sh(img, 64, 48, out);
    CHECK(st == ENVLIGHT_OK || st == ENVLIGHT_OK_FALLBACK, "estimate_sh(64x48) -> %s: %s", envlight_status_name(st),
          envlight_last_error_message());
    CHECK(all_finite(out, 27), "estimate_sh output finite");

    envlight_config def = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&def);
    if (def.method == ENVLIGHT_METHOD_CLASSICAL) {
        /* no embedded model: the shared estimator is classical; a uniform frame gives a uniform
           sphere of radiance srgb_to_linear(128/255), i.e. c0 = L * 2 sqrt(pi), the rest 0 */
        double Lg = srgb_to_linear(128.0 / 255.0), c0 = Lg * 2 * sqrt(PI);
        float expect[27] = {0};
        expect[0] = expect[9] = expect[18] = (float)c0;
        CHECK(st == ENVLIGHT_OK, "classical shared estimator returns ENVLIGHT_OK");
        CHECK(max_abs_diff(out, expect, 27) < 1e-4 * c0, "uniform grey: c0 = %.6f expected %.6f, max err %.3g", out[0],
              c0, max_abs_diff(out, expect, 27));
        printf("  estimate_sh: no embedded model -> classical estimator (uniform grey c0 %.6f, closed form %.6f)\n",
               out[0], c0);
    } else {
        printf("  estimate_sh: embedded model -> CNN (status %s)\n", envlight_status_name(st));
    }
    /* same answer as a handle with the default configuration */
    envlight_estimator *e = NULL;
    int32_t sn = envlight_estimator_new(NULL, &e);
    CHECK(sn == ENVLIGHT_OK || sn == ENVLIGHT_OK_FALLBACK, "estimator_new(NULL config) -> %s", envlight_status_name(sn));
    if (e) {
        envlight_frame f = frame_of(img, 64 * 48 * 4, 64, 48, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                    ENVLIGHT_ENCODING_SRGB);
        envlight_result r = ENVLIGHT_RESULT_INIT;
        EXPECT(st, envlight_estimate(e, &f, NULL, NAN, &r));
        CHECK(memcmp(r.sh_camera, out, sizeof out) == 0, "estimate_sh == default handle estimate");
        envlight_estimator_free(e);
    }
    free(img);

    /* invalid input: exact statuses, output untouched */
    uint8_t *big = calloc((size_t)8193 * 16 * 4, 1);
    fill(out, 27, SENTINEL);
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_estimate_sh(NULL, 64, 48, out));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_estimate_sh(big, 64, 48, NULL));
    const uint32_t bad[] = {0, 1, 15, 8193, 65536, UINT32_MAX};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        EXPECT(ENVLIGHT_ERR_INVALID_SIZE, envlight_estimate_sh(big, bad[i], 16, out));
        EXPECT(ENVLIGHT_ERR_INVALID_SIZE, envlight_estimate_sh(big, 16, bad[i], out));
    }
    EXPECT(ENVLIGHT_ERR_INVALID_SIZE, envlight_estimate_sh(big, UINT32_MAX, UINT32_MAX, out));
    EXPECT(ENVLIGHT_ERR_INVALID_SIZE, envlight_estimate_sh(big, 65536, 65536, out)); /* w*h*4 overflows 32 bits */
    CHECK(all_eq(out, 27, SENTINEL), "estimate_sh: output untouched on every error");
    /* the extremes of the valid range */
    st = envlight_estimate_sh(big, 16, 16, out);
    CHECK(st >= 0 && all_finite(out, 27), "estimate_sh 16x16 -> %s", envlight_status_name(st));
    st = envlight_estimate_sh(big, 8192, 16, out);
    CHECK(st >= 0 && all_finite(out, 27), "estimate_sh 8192x16 -> %s", envlight_status_name(st));
    st = envlight_estimate_sh(big, 16, 8192, out);
    CHECK(st >= 0 && all_finite(out, 27), "estimate_sh 16x8192 -> %s", envlight_status_name(st));
    /* black and white frames */
    memset(big, 255, (size_t)64 * 48 * 4);
    st = envlight_estimate_sh(big, 64, 48, out);
    CHECK(st >= 0 && all_finite(out, 27) && out[0] > 0, "white frame -> %s, c0 %g", envlight_status_name(st), out[0]);
    memset(big, 0, (size_t)64 * 48 * 4);
    st = envlight_estimate_sh(big, 64, 48, out);
    CHECK(st >= 0 && all_finite(out, 27), "black frame -> %s", envlight_status_name(st));
    free(big);
}

/* ------------------------------------------------------------------------------------------ */
/* Handle API                                                                                  */

void test_config_and_new(void) {
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_config_default(NULL));
    memset(&c, 0xA5, sizeof c);
    c.struct_size = sizeof c;
    EXPECT(ENVLIGHT_OK, envlight_config_default(&c));
    CHECK(c.model_path == NULL && c.runtime_path == NULL, "default paths NULL");
    CHECK(c.intra_op_threads == 1 && c.hfov_deg == 75.0f && c.smoothing_half_life_s == 0.0f && c.dering == 1 &&
              c.fallback_to_classical == 1,
          "defaults: threads %u hfov %g half-life %g dering %u fallback %u", c.intra_op_threads, c.hfov_deg,
          c.smoothing_half_life_s, c.dering, c.fallback_to_classical);
    CHECK(c.method == ENVLIGHT_METHOD_CNN || c.method == ENVLIGHT_METHOD_CLASSICAL, "default method %u", c.method);
    CHECK(c.hysteresis_enter == 0.0f && c.hysteresis_exit == 0.0f, "default hysteresis %g / %g (off)",
          c.hysteresis_enter, c.hysteresis_exit);

    envlight_estimator *const SENT = (envlight_estimator *)(uintptr_t)0x1234;
    envlight_estimator *e = SENT;
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_estimator_new(&c, NULL));
    struct { const char *what; envlight_config cfg; } bad[32];
    int nb = 0;
#define BAD(field, value)                        \
    do {                                         \
        bad[nb].what = #field " = " #value;      \
        bad[nb].cfg.struct_size = sizeof(envlight_config); \
        envlight_config_default(&bad[nb].cfg);   \
        bad[nb].cfg.method = ENVLIGHT_METHOD_CLASSICAL; \
        bad[nb].cfg.field = value;               \
        nb++;                                    \
    } while (0)
    BAD(method, 2);
    BAD(method, UINT32_MAX);
    BAD(dering, 2);
    BAD(fallback_to_classical, 7);
    BAD(intra_op_threads, 0);
    BAD(intra_op_threads, 65);
    BAD(intra_op_threads, 100000);
    BAD(intra_op_threads, UINT32_MAX);
    BAD(hysteresis_enter, -0.01f);
    BAD(hysteresis_enter, NAN);
    BAD(hysteresis_exit, 0.5f); /* exit > enter (0) */
    BAD(hysteresis_exit, -1.0f);
    BAD(hfov_deg, NAN);
    BAD(hfov_deg, INFINITY);
    BAD(hfov_deg, 0.0f);
    BAD(hfov_deg, 180.0f);
    BAD(hfov_deg, -75.0f);
    BAD(smoothing_half_life_s, -1.0f);
    BAD(smoothing_half_life_s, NAN);
    BAD(smoothing_half_life_s, INFINITY);
    BAD(model_path, "");
    BAD(runtime_path, "");
#undef BAD
    for (int i = 0; i < nb; i++) {
        int32_t st = envlight_estimator_new(&bad[i].cfg, &e);
        CHECK(st == ENVLIGHT_ERR_INVALID_ARGUMENT && e == SENT && last_error_nonempty(),
              "config %s -> %s (%s), handle %s", bad[i].what, envlight_status_name(st), envlight_last_error_message(),
              e == SENT ? "untouched" : "WRITTEN");
    }

    /* runtime and model errors: CNN without fallback */
    envlight_config cnn = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&cnn);
    cnn.method = ENVLIGHT_METHOD_CNN;
    cnn.fallback_to_classical = 0;
    cnn.model_path = MISSING PATH_SEP "envlight" PATH_SEP "model.onnx";
    EXPECT(ENVLIGHT_ERR_IO, envlight_estimator_new(&cnn, &e));
    cnn.model_path = g_fixture;
    cnn.runtime_path = MISSING PATH_SEP "libonnxruntime.so";
    EXPECT(ENVLIGHT_ERR_RUNTIME_NOT_FOUND, envlight_estimator_new(&cnn, &e));
    if (g_non_ort_lib) { /* loads, but is not ONNX Runtime */
        cnn.runtime_path = g_non_ort_lib;
        EXPECT(ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE, envlight_estimator_new(&cnn, &e));
    }
    cnn.runtime_path = NOT_ONNX_RUNTIME_LIBRARY; /* a bare name is never searched for: a configuration error */
    EXPECT(ENVLIGHT_ERR_INVALID_ARGUMENT, envlight_estimator_new(&cnn, &e));
    CHECK(e == SENT, "handle untouched after failed creation");
    cnn.runtime_path = NULL;
    cnn.model_path = NULL;
    if (c.method == ENVLIGHT_METHOD_CLASSICAL) /* no embedded model in this build */
        EXPECT(ENVLIGHT_ERR_MODEL_INVALID, envlight_estimator_new(&cnn, &e));
    /* ... and with fallback: OK_FALLBACK, flagged on the handle and in every result */
    cnn.fallback_to_classical = 1;
    cnn.model_path = g_fixture;
    cnn.runtime_path = MISSING PATH_SEP "libonnxruntime.so";
    e = NULL;
    EXPECT(ENVLIGHT_OK_FALLBACK, envlight_estimator_new(&cnn, &e));
    CHECK(e != NULL, "fallback estimator created");
    if (e) {
        uint32_t fb = 7;
        EXPECT(ENVLIGHT_OK, envlight_estimator_uses_fallback(e, &fb));
        CHECK(fb == 1, "uses_fallback = %u", fb);
        uint8_t *img = make_uniform_rgba(32, 32, 10, 20, 30);
        envlight_frame f = frame_of(img, 32 * 32 * 4, 32, 32, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                    ENVLIGHT_ENCODING_SRGB);
        envlight_result r = ENVLIGHT_RESULT_INIT;
        EXPECT(ENVLIGHT_OK_FALLBACK, envlight_estimate(e, &f, NULL, NAN, &r));
        CHECK(r.used_fallback == 1, "result.used_fallback = %u", r.used_fallback);
        free(img);
        EXPECT(ENVLIGHT_OK, envlight_estimator_free(e));
    }
    if (g_non_ort_lib) {
        cnn.runtime_path = g_non_ort_lib;
        e = NULL;
        EXPECT(ENVLIGHT_OK_FALLBACK, envlight_estimator_new(&cnn, &e));
        envlight_estimator_free(e);
    }
    cnn.runtime_path = "libm.so.6"; /* configuration errors do not fall back */
    e = SENT;
    EXPECT(ENVLIGHT_ERR_INVALID_ARGUMENT, envlight_estimator_new(&cnn, &e));
    CHECK(e == SENT, "handle untouched after a relative runtime_path");
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(NULL));

    /* classical: not a fallback */
    e = new_classical();
    uint32_t fb = 7;
    EXPECT(ENVLIGHT_OK, envlight_estimator_uses_fallback(e, &fb));
    CHECK(fb == 0, "classical uses_fallback = %u", fb);
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_estimator_uses_fallback(e, NULL));
    EXPECT(ENVLIGHT_ERR_INVALID_HANDLE, envlight_estimator_uses_fallback(NULL, &fb));
    EXPECT(ENVLIGHT_OK, envlight_estimator_reset(e));
    EXPECT(ENVLIGHT_ERR_INVALID_HANDLE, envlight_estimator_reset(NULL));
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(e));
}

void test_ort_path(void) {
    envlight_config cnn = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&cnn);
    cnn.method = ENVLIGHT_METHOD_CNN;
    cnn.fallback_to_classical = 0;
    cnn.model_path = g_fixture;
    envlight_estimator *e = NULL;
    int32_t st = envlight_estimator_new(&cnn, &e);
    if (st == ENVLIGHT_ERR_RUNTIME_NOT_FOUND) {
        printf("  ORT: not available (%s) -> CNN tests cover the fallback path only\n", envlight_last_error_message());
        CHECK(e == NULL, "no handle on failure");
        return;
    }
    CHECK(st == ENVLIGHT_OK && e != NULL, "fixture model with ORT -> %s: %s", envlight_status_name(st),
          envlight_last_error_message());
    if (st != ENVLIGHT_OK) return;
    g_have_ort = 1;
    printf("  ORT: available -> CNN path tested with the analytic fixture %s\n", g_fixture);
    uint32_t fb = 7;
    EXPECT(ENVLIGHT_OK, envlight_estimator_uses_fallback(e, &fb));
    CHECK(fb == 0, "fixture estimator is not a fallback");

    /* the fixture outputs sh[c*9] = mean of the sRGB-encoded input / 255 */
    const uint8_t rgb[3] = {50, 100, 200};
    uint8_t *img = make_uniform_rgba(96, 64, rgb[0], rgb[1], rgb[2]);
    envlight_frame f = frame_of(img, 96 * 64 * 4, 96, 64, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                ENVLIGHT_ENCODING_SRGB);
    envlight_result r = ENVLIGHT_RESULT_INIT;
    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, NULL, NAN, &r));
    float expect[27] = {0};
    for (int c = 0; c < 3; c++) expect[c * 9] = rgb[c] / 255.0f;
    CHECK(max_abs_diff(r.sh_camera, expect, 27) < 1e-6, "fixture: sh0 = %g %g %g expected %g %g %g", r.sh_camera[0],
          r.sh_camera[9], r.sh_camera[18], expect[0], expect[9], expect[18]);
    CHECK(r.used_fallback == 0, "fixture result not a fallback");
    /* linear frames are sRGB-encoded for the model */
    f.encoding = ENVLIGHT_ENCODING_LINEAR;
    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, NULL, NAN, &r));
    for (int c = 0; c < 3; c++) expect[c * 9] = (float)linear_to_srgb(rgb[c] / 255.0);
    CHECK(max_abs_diff(r.sh_camera, expect, 27) < 2e-3, "fixture, linear frame: sh0 = %g %g %g expected %g %g %g",
          r.sh_camera[0], r.sh_camera[9], r.sh_camera[18], expect[0], expect[9], expect[18]);
    free(img);
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(e));

    /* a file that is not ONNX */
    char path[4096];
    temp_path(path, sizeof path, "envlight_harness_XXXXXX");
    FILE *fp = NULL;
    int fd = mkstemp(path);
    if (fd >= 0) fp = fdopen(fd, "wb");
    if (fp) {
        fputs("this is not an onnx model", fp);
        fclose(fp);
        cnn.model_path = path;
        e = NULL;
        EXPECT(ENVLIGHT_ERR_MODEL_INVALID, envlight_estimator_new(&cnn, &e));
        CHECK(e == NULL, "no handle for a bad model");
        cnn.fallback_to_classical = 1;
        EXPECT(ENVLIGHT_OK_FALLBACK, envlight_estimator_new(&cnn, &e));
        envlight_estimator_free(e);
        remove(path);
    }
    /* a model whose output is inf/NaN: ENVLIGHT_ERR_INFERENCE, result untouched */
    cnn.model_path = g_nonfinite;
    cnn.fallback_to_classical = 0;
    e = NULL;
    EXPECT(ENVLIGHT_OK, envlight_estimator_new(&cnn, &e));
    if (e) {
        uint8_t *g = make_uniform_rgba(64, 48, 1, 2, 3);
        envlight_frame gf = frame_of(g, 64 * 48 * 4, 64, 48, 0, 0, 0, 0);
        envlight_result rr = ENVLIGHT_RESULT_INIT, sent = ENVLIGHT_RESULT_INIT;
        memset(&sent, 0xA5, sizeof sent);
    sent.struct_size = sizeof sent;
        memcpy(&rr, &sent, sizeof rr);
        EXPECT(ENVLIGHT_ERR_INFERENCE, envlight_estimate(e, &gf, NULL, NAN, &rr));
        CHECK(memcmp(&rr, &sent, sizeof rr) == 0, "result untouched after ENVLIGHT_ERR_INFERENCE");
        memset(g, 0, 64 * 48 * 4); /* 0/0 = NaN */
        EXPECT(ENVLIGHT_ERR_INFERENCE, envlight_estimate(e, &gf, NULL, NAN, &rr));
        free(g);
        EXPECT(ENVLIGHT_OK, envlight_estimator_free(e));
    }
    /* an explicit bad runtime path is reported even with ORT already loaded */
    cnn.model_path = g_fixture;
    cnn.fallback_to_classical = 0;
    cnn.runtime_path = MISSING PATH_SEP "libonnxruntime.so";
    EXPECT(ENVLIGHT_ERR_RUNTIME_NOT_FOUND, envlight_estimator_new(&cnn, &e));
}

void test_estimate_errors(void) {
    envlight_estimator *e = new_classical();
    uint8_t *img = make_rgb(64, 48, 1);
    size_t len;
    uint8_t *rgba = layout(img, 64, 48, ENVLIGHT_FORMAT_RGBA8, 64 * 4, ENVLIGHT_ORIGIN_TOP_LEFT, &len);
    envlight_frame good = frame_of(rgba, len, 64, 48, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                   ENVLIGHT_ENCODING_SRGB);
    envlight_result r = ENVLIGHT_RESULT_INIT, sentinel = ENVLIGHT_RESULT_INIT;
    memset(&sentinel, 0xA5, sizeof sentinel);
    sentinel.struct_size = sizeof sentinel;
    const float qid[4] = {0, 0, 0, 1};
#define EXPECT_UNTOUCHED(expected, estimator, frame, q, t)                                 \
    do {                                                                                   \
        memcpy(&r, &sentinel, sizeof r);                                                   \
        EXPECT(expected, envlight_estimate(estimator, frame, q, t, &r));                   \
        CHECK(memcmp(&r, &sentinel, sizeof r) == 0, "result untouched after %s", #expected); \
    } while (0)

    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &good, qid, 0.0, &r));
    /* handles */
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_HANDLE, NULL, &good, NULL, NAN);
    uint64_t fake[16] = {0};
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_HANDLE, (envlight_estimator *)(void *)fake, &good, NULL, NAN);
    memset(fake, 0xFF, sizeof fake);
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_HANDLE, (envlight_estimator *)(void *)fake, &good, NULL, NAN);
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_HANDLE, (envlight_estimator *)(void *)((char *)fake + 1), &good, NULL, NAN);
    EXPECT(ENVLIGHT_ERR_INVALID_HANDLE, envlight_estimator_free((envlight_estimator *)(void *)fake));
    /* pointers */
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_NULL_POINTER, e, NULL, NULL, NAN);
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_estimate(e, &good, NULL, NAN, NULL));
    envlight_frame f = good;
    f.data = NULL;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_NULL_POINTER, e, &f, NULL, NAN);
    /* enums */
    f = good, f.format = 3;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_ARGUMENT, e, &f, NULL, NAN);
    f = good, f.format = UINT32_MAX;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_ARGUMENT, e, &f, NULL, NAN);
    f = good, f.origin = 2;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_ARGUMENT, e, &f, NULL, NAN);
    f = good, f.encoding = 2;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_ARGUMENT, e, &f, NULL, NAN);
    /* sizes */
    const uint32_t bad[] = {0, 15, 8193, UINT32_MAX};
    for (size_t i = 0; i < 4; i++) {
        f = good, f.width = bad[i];
        EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_SIZE, e, &f, NULL, NAN);
        f = good, f.height = bad[i];
        EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_SIZE, e, &f, NULL, NAN);
    }
    /* strides and lengths */
    f = good, f.stride_bytes = 64 * 4 - 1;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_STRIDE, e, &f, NULL, NAN);
    f = good, f.stride_bytes = 1;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_STRIDE, e, &f, NULL, NAN);
    f = good, f.format = ENVLIGHT_FORMAT_RGB8, f.stride_bytes = 64 * 3 - 1;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_STRIDE, e, &f, NULL, NAN);
    f = good, f.stride_bytes = SIZE_MAX / 2; /* stride * (height - 1) overflows size_t */
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_SIZE_OVERFLOW, e, &f, NULL, NAN);
    f = good, f.stride_bytes = SIZE_MAX;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_SIZE_OVERFLOW, e, &f, NULL, NAN);
    f = good, f.width = 8192, f.height = 8192, f.stride_bytes = SIZE_MAX / 4096;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_SIZE_OVERFLOW, e, &f, NULL, NAN);
    f = good, f.data_len = len - 1;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_BUFFER_TOO_SMALL, e, &f, NULL, NAN);
    f = good, f.data_len = 0;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_BUFFER_TOO_SMALL, e, &f, NULL, NAN);
    f = good, f.stride_bytes = 64 * 4 + 1; /* valid stride, but the buffer is tight */
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_BUFFER_TOO_SMALL, e, &f, NULL, NAN);
    f = good, f.width = 8192, f.height = 8192, f.stride_bytes = 0; /* large but plausible: too small */
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_BUFFER_TOO_SMALL, e, &f, NULL, NAN);
    f = good, f.data_len = SIZE_MAX;
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_ARGUMENT, e, &f, NULL, NAN);
    /* orientation and timestamp */
    const float q0[4] = {0, 0, 0, 0}, qn[4] = {NAN, 0, 0, 1}, qi[4] = {0, 0, INFINITY, 1};
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_INVALID_ARGUMENT, e, &good, q0, NAN);
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_NON_FINITE, e, &good, qn, NAN);
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_NON_FINITE, e, &good, qi, NAN);
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_NON_FINITE, e, &good, NULL, INFINITY);
    EXPECT_UNTOUCHED(ENVLIGHT_ERR_NON_FINITE, e, &good, NULL, -INFINITY);
    /* exactly the required length works */
    f = good, f.data_len = len;
    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, NULL, NAN, &r));
#undef EXPECT_UNTOUCHED

    /* use after free: the magic is cleared before the memory is released */
    envlight_estimator *dead = new_classical();
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(dead));
    if (g_uaf) {
        /* Deliberately reads freed memory (documented as detected "where cheap"). */
        EXPECT(ENVLIGHT_ERR_INVALID_HANDLE, envlight_estimate(dead, &good, NULL, NAN, &r));
        EXPECT(ENVLIGHT_ERR_INVALID_HANDLE, envlight_estimator_reset(dead));
    }
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(e));
    free(rgba);
    free(img);
}

/* ------------------------------------------------------------------------------------------ */
/* Results: layouts, encodings, orientation, smoothing                                        */

void test_layouts(envlight_estimator *e, const char *label) {
    const uint32_t W = 80, H = 60;
    uint8_t *img = make_rgb(W, H, 2);
    size_t len;
    uint8_t *ref_buf = layout(img, W, H, ENVLIGHT_FORMAT_RGBA8, W * 4, ENVLIGHT_ORIGIN_TOP_LEFT, &len);
    envlight_frame rf = frame_of(ref_buf, len, W, H, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                 ENVLIGHT_ENCODING_SRGB);
    envlight_result ref = ENVLIGHT_RESULT_INIT, r = ENVLIGHT_RESULT_INIT;
    int32_t st0 = envlight_estimate(e, &rf, NULL, NAN, &ref);
    CHECK(st0 >= 0, "%s reference estimate -> %s", label, envlight_status_name(st0));
    /* the one-call API agrees for the tight RGBA top-left sRGB layout */
    const uint32_t formats[3] = {ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_FORMAT_BGRA8, ENVLIGHT_FORMAT_RGB8};
    const uint32_t origins[2] = {ENVLIGHT_ORIGIN_TOP_LEFT, ENVLIGHT_ORIGIN_BOTTOM_LEFT};
    int n = 0;
    double worst = 0;
    for (int fi = 0; fi < 3; fi++)
        for (int oi = 0; oi < 2; oi++)
            for (int pad = 0; pad < 3; pad++) {
                size_t bpp = formats[fi] == ENVLIGHT_FORMAT_RGB8 ? 3 : 4;
                size_t stride = W * bpp + (pad == 0 ? 0 : pad == 1 ? 1 : 64);
                uint8_t *buf = layout(img, W, H, formats[fi], stride, origins[oi], &len);
                envlight_frame f = frame_of(buf, len, W, H, pad == 0 ? 0 : stride, formats[fi], origins[oi],
                                            ENVLIGHT_ENCODING_SRGB);
                int32_t st = envlight_estimate(e, &f, NULL, NAN, &r);
                CHECK(st == st0, "%s layout format %u origin %u stride %zu -> %s", label, formats[fi], origins[oi],
                      stride, envlight_status_name(st));
                double d = max_abs_diff(r.sh_camera, ref.sh_camera, 27);
                if (d > worst) worst = d;
                CHECK(d <= 1e-6 * (max_abs(ref.sh_camera, 27) + 1e-6),
                      "%s layout format %u origin %u stride %zu: SH differs by %.3g", label, formats[fi], origins[oi],
                      stride, d);
                n++;
                free(buf);
            }
    printf("  %s: %d layouts (3 formats x 2 origins x 3 strides) vs tight RGBA top-left: max SH diff %.3g\n", label,
           n, worst);
    /* a bottom-left frame read as top-left is the vertically flipped image: different SH (y odd) */
    uint8_t *flip = layout(img, W, H, ENVLIGHT_FORMAT_RGBA8, W * 4, ENVLIGHT_ORIGIN_BOTTOM_LEFT, &len);
    envlight_frame ff = frame_of(flip, len, W, H, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                 ENVLIGHT_ENCODING_SRGB);
    envlight_estimate(e, &ff, NULL, NAN, &r);
    CHECK(max_abs_diff(r.sh_camera, ref.sh_camera, 27) > 1e-4, "%s: origin flag matters (flipped image differs)",
          label);
    free(flip);
    free(ref_buf);
    free(img);
}

void test_classical_closed_forms(void) {
    /* every frame alone (no world probe), so an oriented frame is the same estimate, rotated */
    envlight_config pc = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&pc);
    pc.method = ENVLIGHT_METHOD_CLASSICAL;
    pc.world_probe = 0;
    envlight_estimator *e = NULL;
    EXPECT(ENVLIGHT_OK, envlight_estimator_new(&pc, &e));
    /* uniform frames: the whole sphere gets radiance L; c0 = 2 sqrt(pi) L, others 0 */
    const uint8_t v = 128;
    uint8_t *img = make_uniform_rgba(64, 48, v, v, v);
    envlight_result r = ENVLIGHT_RESULT_INIT;
    const uint32_t enc[2] = {ENVLIGHT_ENCODING_SRGB, ENVLIGHT_ENCODING_LINEAR};
    for (int k = 0; k < 2; k++) {
        envlight_frame f = frame_of(img, 64 * 48 * 4, 64, 48, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT, enc[k]);
        EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, NULL, NAN, &r));
        double L = k == 0 ? srgb_to_linear(v / 255.0) : v / 255.0;
        float expect[27] = {0};
        for (int c = 0; c < 3; c++) expect[c * 9] = (float)(2 * sqrt(PI) * L);
        double d = max_abs_diff(r.sh_camera, expect, 27);
        CHECK(d < 1e-4 * expect[0], "classical uniform %s frame: c0 %.6f expected %.6f, max err %.3g",
              k == 0 ? "sRGB" : "linear", r.sh_camera[0], expect[0], d);
        CHECK(memcmp(r.sh_world, r.sh_camera, sizeof r.sh_world) == 0, "no orientation: world == camera");
    }
    free(img);
    /* a bright top half lights from +y: band-1 y coefficient positive, dominant light points up */
    uint8_t *sky = make_uniform_rgba(64, 48, 20, 20, 20);
    for (int y = 0; y < 24; y++)
        for (int x = 0; x < 64; x++) memset(sky + ((size_t)y * 64 + x) * 4, 250, 3);
    envlight_frame f = frame_of(sky, 64 * 48 * 4, 64, 48, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                ENVLIGHT_ENCODING_SRGB);
    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, NULL, NAN, &r));
    CHECK(r.sh_camera[1] > 0 && r.light_direction[1] > 0.5f, "bright top: c_y %g, light dir y %g", r.sh_camera[1],
          r.light_direction[1]);
    /* the same frame from a bottom-left buffer, flagged as such, is identical */
    uint8_t *rgb = malloc(64 * 48 * 3);
    for (size_t i = 0; i < 64 * 48; i++) memcpy(rgb + i * 3, sky + i * 4, 3);
    size_t len;
    uint8_t *bl = layout(rgb, 64, 48, ENVLIGHT_FORMAT_RGBA8, 64 * 4, ENVLIGHT_ORIGIN_BOTTOM_LEFT, &len);
    envlight_frame fb = frame_of(bl, len, 64, 48, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_BOTTOM_LEFT,
                                 ENVLIGHT_ENCODING_SRGB);
    envlight_result r2 = ENVLIGHT_RESULT_INIT;
    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &fb, NULL, NAN, &r2));
    CHECK(memcmp(r2.sh_camera, r.sh_camera, sizeof r.sh_camera) == 0, "bottom-left buffer gives the same SH");
    /* orientation: world = rotate(camera, q); dominant light and ambient describe the world SH */
    double q[4] = {0.1, 0.7, -0.2, 0.6};
    double ql = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    float qf[4] = {(float)(q[0] / ql), (float)(q[1] / ql), (float)(q[2] / ql), (float)(q[3] / ql)};
    float q3[4] = {qf[0] * 3, qf[1] * 3, qf[2] * 3, qf[3] * 3};
    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, q3, NAN, &r2));
    float rot[27], dir[3], color[3], amb[27];
    EXPECT(ENVLIGHT_OK, envlight_sh_rotate(r.sh_camera, qf, rot));
    CHECK(max_abs_diff(r2.sh_world, rot, 27) < 1e-5, "sh_world = rotate(sh_camera, q): err %.3g",
          max_abs_diff(r2.sh_world, rot, 27));
    CHECK(max_abs_diff(r2.sh_camera, r.sh_camera, 27) < 1e-6, "sh_camera independent of orientation");
    CHECK(r2.coverage == 0.0f && r2.frames_fused == 0, "world_probe 0: coverage %g, frames_fused %u", r2.coverage,
          r2.frames_fused);
    EXPECT(ENVLIGHT_OK, envlight_sh_dominant_light(r2.sh_world, dir, color, amb));
    CHECK(max_abs_diff(dir, r2.light_direction, 3) < 1e-6 && max_abs_diff(color, r2.light_color, 3) < 1e-6 &&
              max_abs_diff(amb, r2.ambient_world, 27) < 1e-6,
          "result light/ambient = dominant_light(sh_world)");
    double up[3] = {0, 1, 0}, upw[3];
    double qd[4] = {qf[0], qf[1], qf[2], qf[3]};
    quat_rotate(qd, up, upw);
    double dot = upw[0] * r2.light_direction[0] + upw[1] * r2.light_direction[1] + upw[2] * r2.light_direction[2];
    CHECK(dot > 0.5, "world light direction follows the camera's up (dot %g)", dot);
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(e));

    /* temporal smoothing: half-life 1 s; a step from dark to bright moves halfway after 1 s */
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&c);
    c.method = ENVLIGHT_METHOD_CLASSICAL;
    c.smoothing_half_life_s = 1.0f;
    c.dering = 0;
    envlight_estimator *s = NULL;
    EXPECT(ENVLIGHT_OK, envlight_estimator_new(&c, &s));
    uint8_t *dark = make_uniform_rgba(32, 32, 40, 40, 40), *bright = make_uniform_rgba(32, 32, 200, 200, 200);
    envlight_frame fd = frame_of(dark, 32 * 32 * 4, 32, 32, 0, 0, 0, 0), fbr = frame_of(bright, 32 * 32 * 4, 32, 32, 0, 0, 0, 0);
    envlight_result rd = ENVLIGHT_RESULT_INIT, rb = ENVLIGHT_RESULT_INIT, rm = ENVLIGHT_RESULT_INIT, rraw = ENVLIGHT_RESULT_INIT;
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fd, NULL, 10.0, &rd));
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fbr, NULL, NAN, &rb)); /* no smoothing step: raw */
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fbr, NULL, 11.0, &rm));
    double expect_mid = 0.5 * (rd.sh_camera[0] + rb.sh_camera[0]);
    CHECK(fabs(rm.sh_camera[0] - expect_mid) < 1e-3 * expect_mid, "half-life: after 1 s c0 %g, expected %g",
          rm.sh_camera[0], expect_mid);
    EXPECT(ENVLIGHT_OK, envlight_estimator_reset(s));
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fbr, NULL, 12.0, &rraw));
    CHECK(fabs(rraw.sh_camera[0] - rb.sh_camera[0]) < 1e-6 * rb.sh_camera[0], "reset: first step is the raw estimate");
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fd, NULL, 11.0, &rm)); /* time going backwards: finite */
    CHECK(all_finite(rm.sh_camera, 27), "backwards timestamp gives finite SH");
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(s));

    /* hysteresis (no smoothing): a 3 % brighter frame is held out, a 2x brighter one is followed */
    envlight_config_default(&c);
    c.method = ENVLIGHT_METHOD_CLASSICAL;
    c.dering = 0;
    c.hysteresis_enter = 0.10f;
    c.hysteresis_exit = 0.01f;
    EXPECT(ENVLIGHT_OK, envlight_estimator_new(&c, &s));
    uint8_t *dark2 = make_uniform_rgba(32, 32, 41, 41, 41), *mid = make_uniform_rgba(32, 32, 80, 80, 80);
    envlight_frame fd2 = frame_of(dark2, 32 * 32 * 4, 32, 32, 0, 0, 0, 0), fmid = frame_of(mid, 32 * 32 * 4, 32, 32, 0, 0, 0, 0);
    envlight_result h0 = ENVLIGHT_RESULT_INIT, h1 = ENVLIGHT_RESULT_INIT, h2 = ENVLIGHT_RESULT_INIT, hraw = ENVLIGHT_RESULT_INIT;
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fd, NULL, 1.0, &h0));
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fd2, NULL, 1.1, &h1));
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fd2, NULL, NAN, &hraw)); /* one-off: raw, state untouched */
    CHECK(h1.sh_camera[0] == h0.sh_camera[0] && hraw.sh_camera[0] > h0.sh_camera[0],
          "hysteresis holds a small change (c0 %g vs %g; raw %g)", h1.sh_camera[0], h0.sh_camera[0], hraw.sh_camera[0]);
    EXPECT(ENVLIGHT_OK, envlight_estimate(s, &fmid, NULL, 1.2, &h2));
    CHECK(h2.sh_camera[0] > 1.5 * h0.sh_camera[0], "hysteresis follows a large change (c0 %g vs %g)", h2.sh_camera[0],
          h0.sh_camera[0]);
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(s));
    free(dark2), free(mid);
    free(dark), free(bright), free(sky), free(rgb), free(bl);
}

/* ------------------------------------------------------------------------------------------ */
/* World probe                                                                                 */

/* A turn through a uniform world: the probe must reproduce it exactly (c0 = 2 sqrt(pi) L, the
   rest 0) in each frame's units, count the frames and grow its coverage; host exposures are
   used as given; bad exposures, orientations and clocks give their documented statuses. */
void test_world_probe(void) {
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&c);
    CHECK(c.world_probe == 1, "world_probe is on by default (%u)", c.world_probe);
    c.method = ENVLIGHT_METHOD_CLASSICAL;
    envlight_estimator *e = NULL;
    c.world_probe = 2;
    EXPECT(ENVLIGHT_ERR_INVALID_ARGUMENT, envlight_estimator_new(&c, &e));
    CHECK(e == NULL, "no handle for world_probe 2");
    c.world_probe = 1;
    EXPECT(ENVLIGHT_OK, envlight_estimator_new(&c, &e));
    /* linear frames of value 60 and 120: exactly twice the radiance x exposure */
    uint8_t *a = make_uniform_rgba(128, 96, 60, 60, 60), *b = make_uniform_rgba(128, 96, 120, 120, 120);
    envlight_frame fa = frame_of(a, 128 * 96 * 4, 128, 96, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                 ENVLIGHT_ENCODING_LINEAR);
    envlight_frame fb = fa;
    fb.data = b;
    envlight_result r = ENVLIGHT_RESULT_INIT;
    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &fa, NULL, NAN, &r));
    CHECK(r.coverage == 0.0f && r.frames_fused == 0, "no orientation: estimated alone");
    float last_cov = 0, worst = 0;
    for (int i = 0; i < 24; i++) {
        float q[4] = {0, (float)sin(i * 0.13), 0, (float)cos(i * 0.13)}; /* yaw 15 degrees a frame */
        envlight_frame f = i % 2 ? fb : fa;
        f.exposure = i % 2 ? 2.0f : 1.0f; /* the host's exposure: b is a at twice the exposure */
        if (i % 4 == 3) f.exposure = 0; /* unknown now and then: estimated from the overlap */
        EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, q, i / 30.0, &r));
        CHECK(r.frames_fused == (uint32_t)i + 1, "frame %d: frames_fused %u", i, r.frames_fused);
        CHECK(r.coverage >= last_cov && r.coverage <= 1.0f, "frame %d: coverage %g after %g", i, r.coverage, last_cov);
        last_cov = r.coverage;
        double L = (i % 2 ? 120 : 60) / 255.0, c0 = 2 * sqrt(PI) * L;
        for (int ch = 0; ch < 3; ch++) {
            float d = (float)fabs(r.sh_camera[ch * 9] / c0 - 1);
            if (d > worst) worst = d;
            for (int k = 1; k < 9; k++) CHECK(fabs(r.sh_camera[ch * 9 + k]) < 2e-2 * c0, "frame %d: uniform", i);
        }
        CHECK(all_finite(r.sh_world, 27) && all_finite(r.ambient_world, 27), "frame %d finite", i);
    }
    CHECK(worst < 0.02, "uniform world through the probe: c0 within %.3g of 2 sqrt(pi) L", worst);
    CHECK(last_cov > 0.4, "a 345-degree turn covers %.2f of the sphere", last_cov);
    printf("  world probe: uniform world over a 24-frame turn, c0 error %.3g, coverage %.2f\n", worst, last_cov);
    /* bad exposures, orientations: documented statuses, result untouched */
    envlight_result sentinel = ENVLIGHT_RESULT_INIT, rr = ENVLIGHT_RESULT_INIT;
    memset(&sentinel, 0xA5, sizeof sentinel);
    sentinel.struct_size = sizeof sentinel;
    const float qid[4] = {0, 0, 0, 1}, qn[4] = {NAN, 0, 0, 1}, q0[4] = {0, 0, 0, 0};
    envlight_frame f = fa;
    const struct { float exposure; const float *q; double t; int32_t status; } bad[] = {
        {-1.0f, qid, 1.0, ENVLIGHT_ERR_INVALID_ARGUMENT}, {INFINITY, qid, 1.0, ENVLIGHT_ERR_NON_FINITE},
        {-INFINITY, qid, 1.0, ENVLIGHT_ERR_NON_FINITE}, {1.0f, qn, 1.0, ENVLIGHT_ERR_NON_FINITE},
        {1.0f, q0, 1.0, ENVLIGHT_ERR_INVALID_ARGUMENT}, {1.0f, qid, INFINITY, ENVLIGHT_ERR_NON_FINITE},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        f.exposure = bad[k].exposure;
        memcpy(&rr, &sentinel, sizeof rr);
        EXPECT(bad[k].status, envlight_estimate(e, &f, bad[k].q, bad[k].t, &rr));
        CHECK(memcmp(&rr, &sentinel, sizeof rr) == 0, "result untouched after a bad input (%zu)", k);
    }
    /* NaN exposure = unknown; odd clocks (NaN, backwards, a huge gap) are fine */
    const double times[] = {NAN, -100.0, 1e9, 1e9 + 0.03};
    for (size_t k = 0; k < 4; k++) {
        f.exposure = k == 0 ? NAN : 0.0f;
        EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, qid, times[k], &r));
        CHECK(all_finite(r.sh_camera, 27) && r.frames_fused > 24, "odd clock %zu: finite, still fusing", k);
    }
    /* reset clears the probe */
    EXPECT(ENVLIGHT_OK, envlight_estimator_reset(e));
    f.exposure = 0;
    EXPECT(ENVLIGHT_OK, envlight_estimate(e, &f, qid, 2.0, &r));
    CHECK(r.frames_fused == 1, "after reset frames_fused %u", r.frames_fused);
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(e));
    free(a), free(b);
}

/* Reflections (issue #26): a uniform world through the probe is uniform radiance everywhere,
   in every texel of every level of the cube map; bad input gets its status, output untouched. */
void test_reflections(void) {
    envlight_estimator *e = new_classical();
    uint8_t *a = make_uniform_rgba(128, 96, 60, 60, 60);
    envlight_frame fa = frame_of(a, 128 * 96 * 4, 128, 96, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                 ENVLIGHT_ENCODING_LINEAR);
    float dirs[3 * 200], out[3 * 200], sentinel[3 * 200];
    for (int i = 0; i < 200; i++) {
        double z = 1 - (2 * i + 1) / 200.0, r = sqrt(1 - z * z), phi = i * 2.399963;
        dirs[3 * i] = (float)(r * cos(phi) * 3), dirs[3 * i + 1] = (float)(z * 3), dirs[3 * i + 2] = (float)(r * sin(phi) * 3);
    }
    for (int i = 0; i < 600; i++) sentinel[i] = out[i] = 42.0f;
    EXPECT(ENVLIGHT_ERR_NO_PROBE, envlight_estimator_radiance(e, dirs, 200, out));
    size_t bytes = 0;
    EXPECT(ENVLIGHT_OK, envlight_cubemap_size(ENVLIGHT_CUBEMAP_DEFAULT_FACE_SIZE, 0, ENVLIGHT_CUBEMAP_RGBA32F, &bytes));
    CHECK(bytes == 2 * 65520, "default cube map in floats: %zu bytes", bytes);
    float *cube = malloc(bytes);
    EXPECT(ENVLIGHT_ERR_NO_PROBE, envlight_estimator_cubemap(e, 32, 0, ENVLIGHT_CUBEMAP_RGBA32F, cube, bytes));
    envlight_result r = ENVLIGHT_RESULT_INIT;
    for (int i = 0; i < 24; i++) {
        float q[4] = {0, (float)sin(i * 0.13), 0, (float)cos(i * 0.13)};
        EXPECT(ENVLIGHT_OK, envlight_estimate(e, &fa, q, i / 30.0, &r));
    }
    const float nan3[3] = {NAN, 0, 1}, zero3[3] = {0, 0, 0};
    EXPECT(ENVLIGHT_ERR_INVALID_HANDLE, envlight_estimator_radiance(NULL, dirs, 200, out));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_estimator_radiance(e, NULL, 200, out));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_estimator_radiance(e, dirs, 200, NULL));
    EXPECT(ENVLIGHT_ERR_INVALID_SIZE, envlight_estimator_radiance(e, dirs, 0, out));
    EXPECT(ENVLIGHT_ERR_INVALID_SIZE, envlight_estimator_radiance(e, dirs, (size_t)ENVLIGHT_RADIANCE_MAX_DIRECTIONS + 1, out));
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_estimator_radiance(e, nan3, 1, out));
    EXPECT(ENVLIGHT_ERR_INVALID_ARGUMENT, envlight_estimator_radiance(e, zero3, 1, out));
    CHECK(memcmp(out, sentinel, sizeof out) == 0, "radiance output untouched on error");
    EXPECT(ENVLIGHT_OK, envlight_estimator_radiance(e, dirs, 200, out));
    double L = 60 / 255.0, worst = 0;
    for (int i = 0; i < 600; i++) {
        double d = fabs(out[i] / L - 1);
        if (!(d <= worst)) worst = d;
    }
    CHECK(worst < 0.03, "uniform world: radiance within %.3g of %g everywhere", worst, L);
    /* cube map: statuses, then every texel of every level is L */
    EXPECT(ENVLIGHT_ERR_INVALID_SIZE, envlight_estimator_cubemap(e, 48, 0, ENVLIGHT_CUBEMAP_RGBA32F, cube, bytes));
    EXPECT(ENVLIGHT_ERR_INVALID_ARGUMENT, envlight_estimator_cubemap(e, 32, 7, ENVLIGHT_CUBEMAP_RGBA32F, cube, bytes));
    EXPECT(ENVLIGHT_ERR_INVALID_ARGUMENT, envlight_estimator_cubemap(e, 32, 0, 9, cube, bytes));
    EXPECT(ENVLIGHT_ERR_BUFFER_TOO_SMALL, envlight_estimator_cubemap(e, 32, 0, ENVLIGHT_CUBEMAP_RGBA32F, cube, bytes - 1));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_estimator_cubemap(e, 32, 0, ENVLIGHT_CUBEMAP_RGBA32F, NULL, bytes));
    EXPECT(ENVLIGHT_OK, envlight_estimator_cubemap(e, 32, 0, ENVLIGHT_CUBEMAP_RGBA32F, cube, bytes));
    double worst_cube = 0;
    int alpha_ok = 1;
    for (size_t t = 0; t < bytes / 16; t++) {
        for (int c = 0; c < 3; c++) {
            double d = fabs(cube[4 * t + c] / L - 1);
            if (!(d <= worst_cube)) worst_cube = d;
        }
        alpha_ok &= cube[4 * t + 3] == 1.0f;
    }
    CHECK(worst_cube < 0.03 && alpha_ok, "uniform world: cube map within %.3g of %g, alpha 1", worst_cube, L);
    printf("  reflections: uniform world, radiance within %.3g, cube map within %.3g\n", worst, worst_cube);
    EXPECT(ENVLIGHT_OK, envlight_estimator_reset(e));
    EXPECT(ENVLIGHT_ERR_NO_PROBE, envlight_estimator_radiance(e, dirs, 200, out));
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(e));
    free(cube), free(a);
}

/* ------------------------------------------------------------------------------------------ */
/* Threads                                                                                     */
