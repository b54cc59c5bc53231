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
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "envlight.h"

/* The bare name of a shared library every system has that is not ONNX Runtime: a bare name is never
   searched for, so it must be refused as a configuration error. MISSING is an absolute path that does
   not exist (on Windows, "/nonexistent" has no drive and is not absolute). */
#ifdef _WIN32
#include <direct.h>
#define NOT_ONNX_RUNTIME_LIBRARY "kernel32.dll"
#define MISSING "C:\\envlight-nonexistent"
#define PATH_SEP "\\"
#else
#define NOT_ONNX_RUNTIME_LIBRARY "libm.so.6"
#define MISSING "/nonexistent"
#define PATH_SEP "/"
#endif

static int g_passed = 0, g_failed = 0;
static const char *g_fixture = "tests/fixtures/mean_color.onnx";
static const char *g_nonfinite = "tests/c/nonfinite.onnx";
static const char *g_non_ort_lib = NULL; /* absolute path of a real shared library that is not ONNX Runtime */
static const char *g_bound_models = NULL; /* tests/c/models (make_bound_models.py) */
static const char *g_ort_copy = NULL;     /* a second, different file holding ONNX Runtime */
static int g_uaf = 1;
static int g_have_ort = 0;

#define CHECK(cond, ...)                                                  \
    do {                                                                  \
        if (cond) {                                                       \
            g_passed++;                                                   \
        } else {                                                          \
            g_failed++;                                                   \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                   \
            printf(__VA_ARGS__);                                          \
            printf("\n");                                                 \
        }                                                                 \
    } while (0)

/* Checks the exact status of a call; on mismatch prints both names and the last error. */
#define EXPECT(expected, call)                                                              \
    do {                                                                                    \
        int32_t got_ = (call);                                                              \
        CHECK(got_ == (expected), "%s -> %s (%d), expected %s; last error: %s", #call,      \
              envlight_status_name(got_), (int)got_, envlight_status_name(expected),        \
              envlight_last_error_message());                                               \
    } while (0)

/* ------------------------------------------------------------------------------------------ */
/* Helpers                                                                                     */

#define SENTINEL 1234.5f

static void fill(float *p, size_t n, float v) {
    for (size_t i = 0; i < n; i++) p[i] = v;
}
static int all_eq(const float *p, size_t n, float v) {
    for (size_t i = 0; i < n; i++)
        if (p[i] != v) return 0;
    return 1;
}
static int all_finite(const float *p, size_t n) {
    for (size_t i = 0; i < n; i++)
        if (!isfinite(p[i])) return 0;
    return 1;
}
static double max_abs_diff(const float *a, const float *b, size_t n) {
    double m = 0;
    for (size_t i = 0; i < n; i++) {
        double d = fabs((double)a[i] - (double)b[i]);
        if (!(d <= m)) m = d; /* NaN propagates as "large" */
    }
    return m;
}
static double max_abs(const float *a, size_t n) {
    double m = 0;
    for (size_t i = 0; i < n; i++)
        if (fabs(a[i]) > m) m = fabs(a[i]);
    return m;
}
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double urand(void) { /* xorshift64*, uniform in [0, 1) */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}
static int last_error_nonempty(void) { return envlight_last_error_message()[0] != '\0'; }
/* `name` in the system's temporary directory (TMPDIR, TEMP or TMP, else /tmp). */
static void temp_path(char *out, size_t n, const char *name) {
    const char *dirs[] = {getenv("TMPDIR"), getenv("TEMP"), getenv("TMP")};
    const char *dir = "/tmp";
    for (size_t i = 0; i < 3; i++)
        if (dirs[i] && dirs[i][0]) {
            dir = dirs[i];
            break;
        }
    snprintf(out, n, "%s" PATH_SEP "%s", dir, name);
}
static int last_error_empty(void) { return envlight_last_error_message()[0] == '\0'; }

/* ------------------------------------------------------------------------------------------ */
/* Independent implementation of the SH contract (double precision)                           */

static const double PI = 3.14159265358979323846;

static void basis(const double d[3], double y[9]) {
    double x = d[0], yy = d[1], z = d[2];
    y[0] = 0.282095;
    y[1] = 0.488603 * yy;
    y[2] = 0.488603 * z;
    y[3] = 0.488603 * x;
    y[4] = 1.092548 * x * yy;
    y[5] = 1.092548 * yy * z;
    y[6] = 0.315392 * (3 * z * z - 1);
    y[7] = 1.092548 * x * z;
    y[8] = 0.546274 * (x * x - yy * yy);
}
static void normalize3(double d[3]) {
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    d[0] /= l, d[1] /= l, d[2] /= l;
}
static void random_dir(double d[3]) {
    double z = 2 * urand() - 1, phi = 2 * PI * urand(), r = sqrt(1 - z * z);
    d[0] = r * cos(phi), d[1] = r * sin(phi), d[2] = z;
}
/* f(d) for channel c */
static double sh_eval(const float *sh27, int c, const double d[3]) {
    double y[9], s = 0;
    basis(d, y);
    for (int i = 0; i < 9; i++) s += sh27[c * 9 + i] * y[i];
    return s;
}
static double irradiance_ref(const float *sh27, int c, const double n[3]) {
    static const double A[9] = {PI, 2 * PI / 3, 2 * PI / 3, 2 * PI / 3, PI / 4, PI / 4, PI / 4, PI / 4, PI / 4};
    double y[9], s = 0;
    basis(n, y);
    for (int i = 0; i < 9; i++) s += A[i] * sh27[c * 9 + i] * y[i];
    return s;
}
/* v' = q v q^-1 for unit q (x, y, z, w) */
static void quat_rotate(const double q[4], const double v[3], double out[3]) {
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
    out[0] = v[0] + w * tx + (y * tz - z * ty);
    out[1] = v[1] + w * ty + (z * tx - x * tz);
    out[2] = v[2] + w * tz + (x * ty - y * tx);
}
/* SH of a delta light of colour col from direction d: c_i = col * Y_i(d) */
static void sh_directional(const double d[3], const double col[3], float out27[27]) {
    double y[9];
    basis(d, y);
    for (int c = 0; c < 3; c++)
        for (int i = 0; i < 9; i++) out27[c * 9 + i] = (float)(col[c] * y[i]);
}
static void random_sh(float sh[27]) {
    for (int i = 0; i < 27; i++) sh[i] = (float)(2 * urand() - 1);
}
static double srgb_to_linear(double v) { return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4); }
static double linear_to_srgb(double v) { return v <= 0.0031308 ? v * 12.92 : 1.055 * pow(v, 1 / 2.4) - 0.055; }

/* ------------------------------------------------------------------------------------------ */
/* Images                                                                                      */

/* A deterministic, non-uniform RGB test image (top row first, tight RGB8). */
static uint8_t *make_rgb(uint32_t w, uint32_t h, unsigned seed) {
    uint8_t *p = malloc((size_t)w * h * 3);
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            uint8_t *q = p + ((size_t)y * w + x) * 3;
            q[0] = (uint8_t)((x * 255u) / (w - 1));
            q[1] = (uint8_t)((y * 255u) / (h - 1));
            q[2] = (uint8_t)(((x * 7u + y * 13u + seed * 31u) % 97u) * 2u + (x > w / 2 && y < h / 3 ? 60u : 0u));
        }
    return p;
}
static uint8_t *make_uniform_rgba(uint32_t w, uint32_t h, uint8_t r, uint8_t g, uint8_t b) {
    uint8_t *p = malloc((size_t)w * h * 4);
    for (size_t i = 0; i < (size_t)w * h; i++) p[i * 4] = r, p[i * 4 + 1] = g, p[i * 4 + 2] = b, p[i * 4 + 3] = 255;
    return p;
}
/* Lays out an RGB8 top-first image in the given format/stride/origin. */
static uint8_t *layout(const uint8_t *rgb, uint32_t w, uint32_t h, uint32_t format, size_t stride, uint32_t origin,
                       size_t *len_out) {
    size_t bpp = format == ENVLIGHT_FORMAT_RGB8 ? 3 : 4;
    size_t len = stride * (h - 1) + w * bpp;
    uint8_t *p = malloc(len);
    memset(p, 0x5A, len); /* padding bytes are garbage on purpose */
    for (uint32_t y = 0; y < h; y++) {
        uint32_t row = origin == ENVLIGHT_ORIGIN_TOP_LEFT ? y : h - 1 - y;
        for (uint32_t x = 0; x < w; x++) {
            const uint8_t *s = rgb + ((size_t)y * w + x) * 3;
            uint8_t *d = p + row * stride + x * bpp;
            if (format == ENVLIGHT_FORMAT_BGRA8) d[0] = s[2], d[1] = s[1], d[2] = s[0], d[3] = 17;
            else if (format == ENVLIGHT_FORMAT_RGBA8) d[0] = s[0], d[1] = s[1], d[2] = s[2], d[3] = 200;
            else d[0] = s[0], d[1] = s[1], d[2] = s[2];
        }
    }
    *len_out = len;
    return p;
}
static envlight_frame frame_of(const uint8_t *data, size_t len, uint32_t w, uint32_t h, size_t stride,
                               uint32_t format, uint32_t origin, uint32_t encoding) {
    envlight_frame f = ENVLIGHT_FRAME_INIT;
    f.data = data, f.data_len = len, f.width = w, f.height = h, f.stride_bytes = stride;
    f.format = format, f.origin = origin, f.encoding = encoding;
    return f;
}

static envlight_estimator *new_classical(void) {
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&c);
    c.method = ENVLIGHT_METHOD_CLASSICAL;
    envlight_estimator *e = NULL;
    int32_t s = envlight_estimator_new(&c, &e);
    CHECK(s == ENVLIGHT_OK && e != NULL, "classical estimator_new -> %s: %s", envlight_status_name(s),
          envlight_last_error_message());
    return e;
}

/* ------------------------------------------------------------------------------------------ */
/* Library information                                                                         */

static void test_info(void) {
    const char *v = envlight_version();
    CHECK(v != NULL && strlen(v) >= 5 && strchr(v, '.') != NULL, "version '%s'", v ? v : "(null)");
    static const struct { int32_t code; const char *name; } names[] = {
        {ENVLIGHT_OK, "ENVLIGHT_OK"},
        {ENVLIGHT_OK_FALLBACK, "ENVLIGHT_OK_FALLBACK"},
        {ENVLIGHT_ERR_NULL_POINTER, "ENVLIGHT_ERR_NULL_POINTER"},
        {ENVLIGHT_ERR_INVALID_ARGUMENT, "ENVLIGHT_ERR_INVALID_ARGUMENT"},
        {ENVLIGHT_ERR_INVALID_SIZE, "ENVLIGHT_ERR_INVALID_SIZE"},
        {ENVLIGHT_ERR_INVALID_STRIDE, "ENVLIGHT_ERR_INVALID_STRIDE"},
        {ENVLIGHT_ERR_SIZE_OVERFLOW, "ENVLIGHT_ERR_SIZE_OVERFLOW"},
        {ENVLIGHT_ERR_BUFFER_TOO_SMALL, "ENVLIGHT_ERR_BUFFER_TOO_SMALL"},
        {ENVLIGHT_ERR_NON_FINITE, "ENVLIGHT_ERR_NON_FINITE"},
        {ENVLIGHT_ERR_RUNTIME_NOT_FOUND, "ENVLIGHT_ERR_RUNTIME_NOT_FOUND"},
        {ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE, "ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE"},
        {ENVLIGHT_ERR_MODEL_INVALID, "ENVLIGHT_ERR_MODEL_INVALID"},
        {ENVLIGHT_ERR_INFERENCE, "ENVLIGHT_ERR_INFERENCE"},
        {ENVLIGHT_ERR_INVALID_HANDLE, "ENVLIGHT_ERR_INVALID_HANDLE"},
        {ENVLIGHT_ERR_IO, "ENVLIGHT_ERR_IO"},
        {ENVLIGHT_ERR_PANIC, "ENVLIGHT_ERR_PANIC"},
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        const char *n = envlight_status_name(names[i].code);
        CHECK(n && strcmp(n, names[i].name) == 0, "status_name(%d) = %s", (int)names[i].code, n ? n : "(null)");
    }
    const int32_t unknown[] = {2, -16, 1000, INT32_MIN, INT32_MAX};
    for (size_t i = 0; i < 5; i++)
        CHECK(strcmp(envlight_status_name(unknown[i]), "ENVLIGHT_UNKNOWN_STATUS") == 0, "status_name(%d)",
              (int)unknown[i]);
    CHECK(ENVLIGHT_SH_FLOATS == 27, "ENVLIGHT_SH_FLOATS");

    /* last error: empty after success, message after error, stable across the info calls */
    float out[27];
    float in[27] = {0};
    EXPECT(ENVLIGHT_OK, envlight_sh_to_unity(in, out));
    CHECK(last_error_empty(), "last error after success: '%s'", envlight_last_error_message());
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_to_unity(NULL, out));
    const char *m = envlight_last_error_message();
    CHECK(strstr(m, "in27") != NULL, "null-pointer message names the argument: '%s'", m);
    (void)envlight_version();
    (void)envlight_status_name(0);
    CHECK(envlight_last_error_message() == m && strstr(m, "in27") != NULL,
          "version/status_name must not disturb the last error");
    EXPECT(ENVLIGHT_OK, envlight_sh_to_unity(in, out));
    CHECK(last_error_empty(), "success clears the last error");
}

/* ------------------------------------------------------------------------------------------ */
/* SH functions                                                                                */

static void test_sh_rotate(void) {
    float in[27], out[27], back[27];
    /* 90 degrees about +y: q = (0, sin45, 0, cos45). A light at +x moves to q*(+x) = -z. */
    const double s = sqrt(0.5);
    const float q90y[4] = {0.0f, (float)s, 0.0f, (float)s};
    double px[3] = {1, 0, 0}, mz[3] = {0, 0, -1}, col[3] = {1.0, 0.5, 0.25};
    float expect[27];
    sh_directional(px, col, in);
    sh_directional(mz, col, expect);
    EXPECT(ENVLIGHT_OK, envlight_sh_rotate(in, q90y, out));
    CHECK(max_abs_diff(out, expect, 27) < 1e-5, "rot90y(+x light) = -z light, max err %.3g", max_abs_diff(out, expect, 27));
    /* +z about +x by 90 -> -y */
    const float q90x[4] = {(float)s, 0, 0, (float)s};
    double pz[3] = {0, 0, 1}, my[3] = {0, -1, 0};
    sh_directional(pz, col, in);
    sh_directional(my, col, expect);
    EXPECT(ENVLIGHT_OK, envlight_sh_rotate(in, q90x, out));
    CHECK(max_abs_diff(out, expect, 27) < 1e-5, "rot90x(+z light) = -y light, max err %.3g", max_abs_diff(out, expect, 27));

    /* random SH and rotations: rotated(w) == f(q^-1 w), evaluated at random directions */
    double worst = 0, worst_rt = 0, worst_norm = 0;
    for (int t = 0; t < 200; t++) {
        random_sh(in);
        double q[4] = {2 * urand() - 1, 2 * urand() - 1, 2 * urand() - 1, 2 * urand() - 1};
        double ql = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int i = 0; i < 4; i++) q[i] /= ql;
        float qf[4] = {(float)q[0], (float)q[1], (float)q[2], (float)q[3]};
        EXPECT(ENVLIGHT_OK, envlight_sh_rotate(in, qf, out));
        double qinv[4] = {-q[0], -q[1], -q[2], q[3]};
        for (int k = 0; k < 8; k++) {
            double w[3], u[3];
            random_dir(w);
            quat_rotate(qinv, w, u);
            for (int c = 0; c < 3; c++) {
                double e = fabs(sh_eval(out, c, w) - sh_eval(in, c, u));
                if (e > worst) worst = e;
            }
        }
        /* round trip by q^-1 */
        float qi[4] = {-qf[0], -qf[1], -qf[2], qf[3]};
        EXPECT(ENVLIGHT_OK, envlight_sh_rotate(out, qi, back));
        double rt = max_abs_diff(back, in, 27) / (max_abs(in, 27) + 1e-30);
        if (rt > worst_rt) worst_rt = rt;
        /* a non-unit quaternion (scaled by 3.7) gives the same rotation */
        float q37[4] = {qf[0] * 3.7f, qf[1] * 3.7f, qf[2] * 3.7f, qf[3] * 3.7f};
        EXPECT(ENVLIGHT_OK, envlight_sh_rotate(in, q37, back));
        double dn = max_abs_diff(back, out, 27);
        if (dn > worst_norm) worst_norm = dn;
    }
    CHECK(worst < 1e-5, "rotation vs f(q^-1 w): max err %.3g", worst);
    CHECK(worst_rt < 1e-5, "rotate by q then q^-1: max rel err %.3g", worst_rt);
    CHECK(worst_norm < 1e-5, "quaternion normalisation: max err %.3g", worst_norm);
    printf("  sh_rotate: 200 random rotations, max |rot(w) - f(q^-1 w)| = %.3g, round-trip rel %.3g\n", worst, worst_rt);

    /* in and out may be the same buffer */
    random_sh(in);
    memcpy(back, in, sizeof in);
    EXPECT(ENVLIGHT_OK, envlight_sh_rotate(in, q90y, out));
    EXPECT(ENVLIGHT_OK, envlight_sh_rotate(back, q90y, back));
    CHECK(memcmp(back, out, sizeof out) == 0, "in-place rotation equals out-of-place");

    /* errors leave the output untouched */
    const float qid[4] = {0, 0, 0, 1};
    fill(out, 27, SENTINEL);
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_rotate(NULL, qid, out));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_rotate(in, NULL, out));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_rotate(in, qid, NULL));
    const float qzero[4] = {0, 0, 0, 0};
    EXPECT(ENVLIGHT_ERR_INVALID_ARGUMENT, envlight_sh_rotate(in, qzero, out));
    const float qnan[4] = {0, NAN, 0, 1}, qinf[4] = {INFINITY, 0, 0, 1};
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_rotate(in, qnan, out));
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_rotate(in, qinf, out));
    for (int i = 0; i < 27; i += 13) {
        float bad[27];
        memcpy(bad, in, sizeof bad);
        bad[i] = (i % 2) ? -INFINITY : NAN;
        EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_rotate(bad, qid, out));
    }
    CHECK(all_eq(out, 27, SENTINEL), "rotate: output untouched on every error");
    /* tiny and huge quaternion components are fine (normalised in double) */
    const float qtiny[4] = {0, 1e-30f, 0, 1e-30f}, qhuge[4] = {0, 3e38f, 0, 3e38f};
    float o1[27], o2[27];
    sh_directional(px, col, in);
    EXPECT(ENVLIGHT_OK, envlight_sh_rotate(in, qtiny, o1));
    EXPECT(ENVLIGHT_OK, envlight_sh_rotate(in, qhuge, o2));
    sh_directional(mz, col, expect);
    CHECK(max_abs_diff(o1, expect, 27) < 1e-5 && max_abs_diff(o2, expect, 27) < 1e-5, "tiny/huge quaternions");
    /* huge finite SH: either a finite result or NON_FINITE with the output untouched */
    float huge[27];
    fill(huge, 27, 3.0e38f);
    fill(out, 27, SENTINEL);
    int32_t st = envlight_sh_rotate(huge, q90y, out);
    CHECK((st == ENVLIGHT_OK && all_finite(out, 27)) || (st == ENVLIGHT_ERR_NON_FINITE && all_eq(out, 27, SENTINEL)),
          "huge SH rotate -> %s", envlight_status_name(st));
}

static void test_sh_unity(void) {
    static const double K[9] = {0.282095, 0.325735, 0.325735, 0.325735, 0.273137,
                                0.273137, 0.078848, 0.273137, 0.136569};
    float in[27], out[27], back[27];
    double worst = 0, worst_rt = 0;
    for (int t = 0; t < 100; t++) {
        random_sh(in);
        EXPECT(ENVLIGHT_OK, envlight_sh_to_unity(in, out));
        for (int c = 0; c < 3; c++)
            for (int i = 0; i < 9; i++) {
                double e = fabs(out[c * 9 + i] - in[c * 9 + i] * K[i]);
                if (e > worst) worst = e;
            }
        EXPECT(ENVLIGHT_OK, envlight_sh_from_unity(out, back));
        double r = max_abs_diff(back, in, 27);
        if (r > worst_rt) worst_rt = r;
    }
    CHECK(worst < 1e-6, "to_unity = c_i * K_i: max err %.3g", worst);
    CHECK(worst_rt < 1e-5, "from_unity(to_unity(x)) = x: max err %.3g", worst_rt);
    /* aliasing */
    random_sh(in);
    EXPECT(ENVLIGHT_OK, envlight_sh_to_unity(in, out));
    memcpy(back, in, sizeof in);
    EXPECT(ENVLIGHT_OK, envlight_sh_to_unity(back, back));
    CHECK(memcmp(back, out, sizeof out) == 0, "in-place to_unity");
    /* errors */
    fill(out, 27, SENTINEL);
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_to_unity(NULL, out));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_to_unity(in, NULL));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_from_unity(NULL, out));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_from_unity(in, NULL));
    in[26] = NAN;
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_to_unity(in, out));
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_from_unity(in, out));
    in[26] = INFINITY;
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_to_unity(in, out));
    CHECK(all_eq(out, 27, SENTINEL), "unity conversions: output untouched on error");
    /* from_unity of huge values divides by K < 1: must overflow to NON_FINITE, not inf */
    float huge[27];
    fill(huge, 27, 3.0e38f);
    fill(out, 27, SENTINEL);
    int32_t st = envlight_sh_from_unity(huge, out);
    CHECK(st == ENVLIGHT_ERR_NON_FINITE && all_eq(out, 27, SENTINEL), "huge from_unity -> %s", envlight_status_name(st));
}

static void test_sh_irradiance(void) {
    float sh[27], rgb[3];
    /* uniform environment of radiance L: c0 = L * 2 sqrt(pi), E = pi L for every normal */
    const double L[3] = {0.5, 1.0, 2.0};
    memset(sh, 0, sizeof sh);
    for (int c = 0; c < 3; c++) sh[c * 9] = (float)(L[c] * 2 * sqrt(PI));
    double worst_u = 0;
    for (int t = 0; t < 50; t++) {
        double n[3];
        random_dir(n);
        float nf[3] = {(float)n[0], (float)n[1], (float)n[2]};
        EXPECT(ENVLIGHT_OK, envlight_sh_irradiance(sh, nf, rgb));
        for (int c = 0; c < 3; c++) {
            double e = fabs(rgb[c] - PI * L[c]) / (PI * L[c]);
            if (e > worst_u) worst_u = e;
        }
    }
    CHECK(worst_u < 1e-5, "uniform environment: E = pi L, max rel err %.3g", worst_u);
    /* random SH against the reference formula; the normal is normalised (scaled by 4.2 here) */
    double worst = 0;
    for (int t = 0; t < 200; t++) {
        random_sh(sh);
        double n[3];
        random_dir(n);
        float nf[3] = {(float)(4.2 * n[0]), (float)(4.2 * n[1]), (float)(4.2 * n[2])};
        double nn[3] = {nf[0], nf[1], nf[2]};
        normalize3(nn);
        EXPECT(ENVLIGHT_OK, envlight_sh_irradiance(sh, nf, rgb));
        for (int c = 0; c < 3; c++) {
            double e = fabs(rgb[c] - irradiance_ref(sh, c, nn));
            if (e > worst) worst = e;
        }
    }
    CHECK(worst < 1e-5, "irradiance vs sum A_l c_i Y_i(n): max err %.3g", worst);
    /* a directional light of colour C from d: E(d) = C * sum_l A_l * sum_m Y_lm(d)^2
       = C * (pi/(4pi) + (2pi/3) 3/(4pi) + (pi/4) 5/(4pi)) = C * (1/4 + 1/2 + 5/16) */
    double d[3] = {0.3, 0.8, -0.5}, col[3] = {1, 2, 3};
    normalize3(d);
    sh_directional(d, col, sh);
    float df[3] = {(float)d[0], (float)d[1], (float)d[2]};
    EXPECT(ENVLIGHT_OK, envlight_sh_irradiance(sh, df, rgb));
    double k = 0.25 + 0.5 + 5.0 / 16.0;
    CHECK(fabs(rgb[0] - k) < 1e-4 && fabs(rgb[1] - 2 * k) < 1e-4 && fabs(rgb[2] - 3 * k) < 2e-4,
          "directional light facing: E = C * 17/16, got %g %g %g", rgb[0], rgb[1], rgb[2]);
    /* errors */
    float n0[3] = {0, 0, 0}, nnan[3] = {0, NAN, 1}, ninf[3] = {0, 0, -INFINITY}, nz[3] = {0, 0, 1};
    fill(rgb, 3, SENTINEL);
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_irradiance(NULL, nz, rgb));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_irradiance(sh, NULL, rgb));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_irradiance(sh, nz, NULL));
    EXPECT(ENVLIGHT_ERR_INVALID_ARGUMENT, envlight_sh_irradiance(sh, n0, rgb));
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_irradiance(sh, nnan, rgb));
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_irradiance(sh, ninf, rgb));
    sh[5] = NAN;
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_irradiance(sh, nz, rgb));
    CHECK(all_eq(rgb, 3, SENTINEL), "irradiance: output untouched on error");
    float huge[27];
    fill(huge, 27, 3.0e38f);
    int32_t st = envlight_sh_irradiance(huge, nz, rgb);
    CHECK(st == ENVLIGHT_ERR_NON_FINITE && all_eq(rgb, 3, SENTINEL), "huge SH irradiance -> %s",
          envlight_status_name(st));
}

static double min_irradiance_sampled(const float *sh) {
    double m = INFINITY;
    for (int t = 0; t < 2000; t++) {
        double n[3];
        random_dir(n);
        for (int c = 0; c < 3; c++) {
            double e = irradiance_ref(sh, c, n);
            if (e < m) m = e;
        }
    }
    return m;
}

static void test_sh_dering_and_dominant(void) {
    float in[27], out[27];
    /* strongly ringing SH: small DC, big band 2 */
    memset(in, 0, sizeof in);
    for (int c = 0; c < 3; c++) in[c * 9] = 0.3f, in[c * 9 + 6] = 3.0f, in[c * 9 + 2] = 0.4f;
    CHECK(min_irradiance_sampled(in) < -0.1, "test input rings (negative irradiance)");
    EXPECT(ENVLIGHT_OK, envlight_sh_dering(in, out));
    double m = min_irradiance_sampled(out);
    CHECK(m > -1e-4 * 0.3 * 2 * sqrt(PI) * PI, "deringed irradiance >= 0: min %.3g", m);
    CHECK(fabs(out[0] - in[0]) < 1e-6, "deringing keeps the DC term");
    /* a non-negative environment is left alone */
    double d[3] = {0, 1, 0}, col[3] = {1, 1, 1};
    sh_directional(d, col, in);
    for (int c = 0; c < 3; c++) in[c * 9] += 1.0f;
    EXPECT(ENVLIGHT_OK, envlight_sh_dering(in, out));
    CHECK(max_abs_diff(in, out, 27) < 1e-6, "non-ringing SH unchanged by deringing");
    EXPECT(ENVLIGHT_OK, envlight_sh_dering(in, in));
    CHECK(max_abs_diff(in, out, 27) < 1e-6, "in-place deringing");
    fill(out, 27, SENTINEL);
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_dering(NULL, out));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_dering(in, NULL));
    in[1] = -INFINITY;
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_dering(in, out));
    CHECK(all_eq(out, 27, SENTINEL), "dering: output untouched on error");

    /* dominant light of a delta light plus a uniform ambient */
    double ld[3] = {-0.4, 0.7, 0.2}, lc[3] = {3.0, 2.0, 1.0};
    normalize3(ld);
    sh_directional(ld, lc, in);
    for (int c = 0; c < 3; c++) in[c * 9] += 0.5f;
    float dir[3], color[3], amb[27];
    EXPECT(ENVLIGHT_OK, envlight_sh_dominant_light(in, dir, color, amb));
    double derr = fabs(dir[0] - ld[0]) + fabs(dir[1] - ld[1]) + fabs(dir[2] - ld[2]);
    CHECK(derr < 1e-4, "dominant direction: err %.3g", derr);
    CHECK(fabs(color[0] - 3) < 1e-3 && fabs(color[1] - 2) < 1e-3 && fabs(color[2] - 1) < 1e-3,
          "dominant colour %g %g %g (expected 3 2 1)", color[0], color[1], color[2]);
    float amb_expect[27] = {0};
    for (int c = 0; c < 3; c++) amb_expect[c * 9] = 0.5f;
    CHECK(max_abs_diff(amb, amb_expect, 27) < 1e-3, "ambient remainder = uniform 0.5: err %.3g",
          max_abs_diff(amb, amb_expect, 27));
    float dir2[3], color2[3];
    EXPECT(ENVLIGHT_OK, envlight_sh_dominant_light(in, dir2, color2, NULL));
    CHECK(memcmp(dir, dir2, sizeof dir) == 0 && memcmp(color, color2, sizeof color) == 0, "ambient may be NULL");
    fill(dir, 3, SENTINEL), fill(color, 3, SENTINEL), fill(amb, 27, SENTINEL);
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_dominant_light(NULL, dir, color, amb));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_dominant_light(in, NULL, color, amb));
    EXPECT(ENVLIGHT_ERR_NULL_POINTER, envlight_sh_dominant_light(in, dir, NULL, amb));
    in[20] = NAN;
    EXPECT(ENVLIGHT_ERR_NON_FINITE, envlight_sh_dominant_light(in, dir, color, amb));
    CHECK(all_eq(dir, 3, SENTINEL) && all_eq(color, 3, SENTINEL) && all_eq(amb, 27, SENTINEL),
          "dominant_light: outputs untouched on error");
}

/* ------------------------------------------------------------------------------------------ */
/* envlight_estimate_sh                                                                        */

static void test_estimate_sh(void) {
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

static void test_config_and_new(void) {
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

static void test_ort_path(void) {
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

static void test_estimate_errors(void) {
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

static void test_layouts(envlight_estimator *e, const char *label) {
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

static void test_classical_closed_forms(void) {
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
static void test_world_probe(void) {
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
static void test_reflections(void) {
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

#define NTHREADS 8
#define NITER 12
#define NIMG 3
static uint8_t *t_imgs[NIMG];
static float t_expect_handle[NIMG][27], t_expect_one[NIMG][27];
static envlight_estimator *t_shared;
static int32_t t_status_one;

typedef struct { int id; int mismatches; int errors; int msg_ok; } thread_arg;

static void *worker(void *p) {
    thread_arg *a = p;
    for (int it = 0; it < NITER; it++) {
        int k = (a->id + it) % NIMG;
        envlight_frame f = frame_of(t_imgs[k], 96 * 72 * 4, 96, 72, 0, 0, 0, 0);
        envlight_result r = ENVLIGHT_RESULT_INIT;
        float out[27];
        if (envlight_estimate(t_shared, &f, NULL, NAN, &r) != ENVLIGHT_OK) a->errors++;
        else if (memcmp(r.sh_camera, t_expect_handle[k], sizeof out) != 0) a->mismatches++;
        if (envlight_estimate_sh(t_imgs[k], 96, 72, out) != t_status_one) a->errors++;
        else if (memcmp(out, t_expect_one[k], sizeof out) != 0) a->mismatches++;
        /* the last error is per thread */
        if (envlight_estimate_sh(t_imgs[k], 15 + (uint32_t)a->id % 2 * 8179, 72, out) != ENVLIGHT_ERR_INVALID_SIZE)
            a->errors++;
        char expect[64];
        snprintf(expect, sizeof expect, "width %u", 15 + (unsigned)a->id % 2 * 8179);
        if (strstr(envlight_last_error_message(), expect) != NULL) a->msg_ok++;
    }
    return NULL;
}

static void test_threads(void) {
    t_shared = new_classical();
    for (int k = 0; k < NIMG; k++) {
        uint8_t *rgb = make_rgb(96, 72, (unsigned)k + 5);
        size_t len;
        t_imgs[k] = layout(rgb, 96, 72, ENVLIGHT_FORMAT_RGBA8, 96 * 4, ENVLIGHT_ORIGIN_TOP_LEFT, &len);
        free(rgb);
        envlight_frame f = frame_of(t_imgs[k], len, 96, 72, 0, 0, 0, 0);
        envlight_result r = ENVLIGHT_RESULT_INIT;
        EXPECT(ENVLIGHT_OK, envlight_estimate(t_shared, &f, NULL, NAN, &r));
        memcpy(t_expect_handle[k], r.sh_camera, sizeof r.sh_camera);
        t_status_one = envlight_estimate_sh(t_imgs[k], 96, 72, t_expect_one[k]);
        CHECK(t_status_one >= 0, "single-threaded estimate_sh");
    }
    pthread_t th[NTHREADS];
    thread_arg args[NTHREADS];
    for (int i = 0; i < NTHREADS; i++) {
        args[i] = (thread_arg){i, 0, 0, 0};
        CHECK(pthread_create(&th[i], NULL, worker, &args[i]) == 0, "pthread_create");
    }
    int mism = 0, errs = 0, msgs = 0;
    for (int i = 0; i < NTHREADS; i++) {
        pthread_join(th[i], NULL);
        mism += args[i].mismatches, errs += args[i].errors, msgs += args[i].msg_ok;
    }
    CHECK(errs == 0, "threads: %d unexpected statuses", errs);
    CHECK(mism == 0, "threads: %d results differ from single-threaded", mism);
    CHECK(msgs == NTHREADS * NITER, "threads: %d/%d thread-local messages correct", msgs, NTHREADS * NITER);
    printf("  threads: %d threads x %d iterations x 2 APIs on one shared handle + the global estimator: %d mismatches\n",
           NTHREADS, NITER, mism);
    EXPECT(ENVLIGHT_OK, envlight_estimator_free(t_shared));
    for (int k = 0; k < NIMG; k++) free(t_imgs[k]);
}

static void test_create_free_cycles(void) {
    int ok = 0;
    uint8_t *img = make_uniform_rgba(16, 16, 90, 120, 150);
    envlight_frame f = frame_of(img, 16 * 16 * 4, 16, 16, 0, 0, 0, 0);
    for (int i = 0; i < 1000; i++) {
        envlight_config c = ENVLIGHT_CONFIG_INIT;
        envlight_config_default(&c);
        c.method = ENVLIGHT_METHOD_CLASSICAL;
        c.smoothing_half_life_s = (float)(i % 3);
        envlight_estimator *e = NULL;
        envlight_result r = ENVLIGHT_RESULT_INIT;
        if (envlight_estimator_new(&c, &e) == ENVLIGHT_OK && envlight_estimate(e, &f, NULL, (double)i, &r) == ENVLIGHT_OK &&
            envlight_estimator_free(e) == ENVLIGHT_OK)
            ok++;
    }
    CHECK(ok == 1000, "1000 create/estimate/free cycles: %d ok", ok);
    if (g_have_ort) {
        int okc = 0;
        envlight_config c = ENVLIGHT_CONFIG_INIT;
        envlight_config_default(&c);
        c.method = ENVLIGHT_METHOD_CNN;
        c.model_path = g_fixture;
        c.fallback_to_classical = 0;
        for (int i = 0; i < 50; i++) {
            envlight_estimator *e = NULL;
            envlight_result r = ENVLIGHT_RESULT_INIT;
            if (envlight_estimator_new(&c, &e) == ENVLIGHT_OK && envlight_estimate(e, &f, NULL, NAN, &r) == ENVLIGHT_OK &&
                envlight_estimator_free(e) == ENVLIGHT_OK)
                okc++;
        }
        CHECK(okc == 50, "50 CNN (fixture) create/estimate/free cycles: %d ok", okc);
    }
    free(img);
}

/* ------------------------------------------------------------------------------------------ */
/* Hardening: resource bounds a host may hit by mistake, answered promptly with a status.      */

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* envlight_estimator_new(cfg) with fallback 0 and 1: both `expected`, within `limit_s`. */
static void expect_new_refused(envlight_config cfg, int32_t expected, double limit_s, const char *what) {
    for (uint32_t fb = 0; fb <= 1; fb++) {
        cfg.fallback_to_classical = fb;
        envlight_estimator *const SENT = (envlight_estimator *)(uintptr_t)0x1234;
        envlight_estimator *e = SENT;
        double t0 = now_s();
        int32_t st = envlight_estimator_new(&cfg, &e);
        double dt = now_s() - t0;
        CHECK(st == expected && e == SENT && dt < limit_s,
              "%s (fallback %u) -> %s in %.3f s (expected %s within %.1f s), handle %s; last error: %s", what, fb,
              envlight_status_name(st), dt, envlight_status_name(expected), limit_s,
              e == SENT ? "untouched" : "WRITTEN", envlight_last_error_message());
        if (e != SENT) envlight_estimator_free(e);
    }
}

static int32_t t_stack_new = 99, t_stack_est = 99;
static void *small_stack_worker(void *p) {
    (void)p;
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&c);
    c.method = ENVLIGHT_METHOD_CNN; /* the embedded model: the deepest path */
    c.fallback_to_classical = 0;
    envlight_estimator *e = NULL;
    t_stack_new = envlight_estimator_new(&c, &e);
    if (t_stack_new != ENVLIGHT_OK) return NULL;
    uint8_t *img = make_uniform_rgba(320, 240, 90, 120, 150);
    envlight_frame f = frame_of(img, 320 * 240 * 4, 320, 240, 0, ENVLIGHT_FORMAT_RGBA8, ENVLIGHT_ORIGIN_TOP_LEFT,
                                ENVLIGHT_ENCODING_SRGB);
    envlight_result r = ENVLIGHT_RESULT_INIT;
    t_stack_est = envlight_estimate(e, &f, NULL, 0.0, &r);
    free(img);
    envlight_estimator_free(e);
    return NULL;
}

static void test_hardening(void) {
    envlight_config cnn = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&cnn);
    cnn.method = ENVLIGHT_METHOD_CNN;
    cnn.model_path = g_fixture;

    /* intra_op_threads beyond the bound: refused before ONNX Runtime sees it (the audit's 100000
     * crashed inside session creation, 1000 stalled for 55 s). */
    uint32_t threads[] = {0, 65, 1000, 100000, UINT32_MAX};
    for (size_t i = 0; i < sizeof threads / sizeof threads[0]; i++) {
        envlight_config c = cnn;
        c.intra_op_threads = threads[i];
        char what[64];
        snprintf(what, sizeof what, "CNN, intra_op_threads = %u", threads[i]);
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 1.0, what);
        c.model_path = NULL; /* the embedded model */
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 1.0, what);
    }

    /* Special files as model_path: never read (a FIFO without a writer would block forever). */
    char dir[4096];
#ifdef _WIN32
    temp_path(dir, sizeof dir, "envlight_harness_dir");
    if (_mkdir(dir) == 0 || errno == EEXIST) {
        envlight_config c = cnn;
        c.model_path = dir;
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 3.0, "model_path = a directory");
        c.model_path = "NUL"; /* the null device */
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 3.0, "model_path = NUL");
        _rmdir(dir);
    }
#else
    temp_path(dir, sizeof dir, "envlight_harness_dir_XXXXXX");
    if (mkdtemp(dir)) {
        char fifo[sizeof dir + 16];
        snprintf(fifo, sizeof fifo, "%s/model.fifo", dir);
        CHECK(mkfifo(fifo, 0600) == 0, "mkfifo %s", fifo);
        envlight_config c = cnn;
        c.model_path = fifo;
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 3.0, "model_path = a FIFO");
        c.model_path = "/dev/zero";
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 3.0, "model_path = /dev/zero");
        c.model_path = dir;
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 3.0, "model_path = a directory");
        unlink(fifo);
        rmdir(dir);
    }
#endif

    if (!g_have_ort) {
        printf("  hardening: ORT not available -> model-bound, second-runtime and stack checks skipped\n");
        return;
    }
    /* Model bounds (tests/c/models, made by make_bound_models.py). */
    if (g_bound_models) {
        char path[4096];
        envlight_config c = cnn;
        c.model_path = path;
        snprintf(path, sizeof path, "%s/input_1025.onnx", g_bound_models);
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 30.0, "model input 1025x1025");
        snprintf(path, sizeof path, "%s/input_8192.onnx", g_bound_models);
        expect_new_refused(c, ENVLIGHT_ERR_INVALID_ARGUMENT, 30.0, "model input 8192x8192");
        snprintf(path, sizeof path, "%s/external_data.onnx", g_bound_models);
        c.fallback_to_classical = 0;
        envlight_estimator *e = NULL;
        EXPECT(ENVLIGHT_ERR_MODEL_INVALID, envlight_estimator_new(&c, &e));
        snprintf(path, sizeof path, "%s/input_1024.onnx", g_bound_models);
        e = NULL;
        EXPECT(ENVLIGHT_OK, envlight_estimator_new(&c, &e));
        envlight_estimator_free(e);
    }
    /* One runtime per process: a second, different ONNX Runtime file is refused, never loaded. */
    if (g_ort_copy) {
        envlight_config c = cnn;
        c.runtime_path = g_ort_copy;
        c.fallback_to_classical = 0;
        envlight_estimator *e = NULL;
        EXPECT(ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE, envlight_estimator_new(&c, &e));
        CHECK(e == NULL, "no handle for a second runtime");
        c.fallback_to_classical = 1;
        EXPECT(ENVLIGHT_OK_FALLBACK, envlight_estimator_new(&c, &e));
        envlight_estimator_free(e);
    }
    /* The documented minimum stack: a CNN estimator made and used on a thread with exactly it. */
    pthread_attr_t a;
    pthread_attr_init(&a);
    CHECK(pthread_attr_setstacksize(&a, ENVLIGHT_MIN_THREAD_STACK_BYTES) == 0, "setstacksize %u",
          (unsigned)ENVLIGHT_MIN_THREAD_STACK_BYTES);
    pthread_t t;
    if (pthread_create(&t, &a, small_stack_worker, NULL) == 0) {
        pthread_join(t, NULL);
        CHECK(t_stack_new == ENVLIGHT_OK && t_stack_est == ENVLIGHT_OK,
              "CNN on a %u-byte stack: new %s, estimate %s", (unsigned)ENVLIGHT_MIN_THREAD_STACK_BYTES,
              envlight_status_name(t_stack_new), envlight_status_name(t_stack_est));
    } else {
        CHECK(0, "pthread_create with a %u-byte stack", (unsigned)ENVLIGHT_MIN_THREAD_STACK_BYTES);
    }
    pthread_attr_destroy(&a);
}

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
