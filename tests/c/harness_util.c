/* The C harness's counters, options and helpers (harness.h). */
#include "harness.h"

int g_passed = 0, g_failed = 0;
const char *g_fixture = "tests/fixtures/mean_color.onnx";
const char *g_nonfinite = "tests/c/nonfinite.onnx";
const char *g_non_ort_lib = NULL;
const char *g_bound_models = NULL;
const char *g_ort_copy = NULL;
int g_uaf = 1;
int g_have_ort = 0;

void fill(float *p, size_t n, float v) {
    for (size_t i = 0; i < n; i++) p[i] = v;
}
int all_eq(const float *p, size_t n, float v) {
    for (size_t i = 0; i < n; i++)
        if (p[i] != v) return 0;
    return 1;
}
int all_finite(const float *p, size_t n) {
    for (size_t i = 0; i < n; i++)
        if (!isfinite(p[i])) return 0;
    return 1;
}
double max_abs_diff(const float *a, const float *b, size_t n) {
    double m = 0;
    for (size_t i = 0; i < n; i++) {
        double d = fabs((double)a[i] - (double)b[i]);
        if (!(d <= m)) m = d; /* NaN propagates as "large" */
    }
    return m;
}
double max_abs(const float *a, size_t n) {
    double m = 0;
    for (size_t i = 0; i < n; i++)
        if (fabs(a[i]) > m) m = fabs(a[i]);
    return m;
}
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
double urand(void) { /* xorshift64*, uniform in [0, 1) */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}
int last_error_nonempty(void) { return envlight_last_error_message()[0] != '\0'; }
/* `name` in the system's temporary directory (TMPDIR, TEMP or TMP, else /tmp). */
void temp_path(char *out, size_t n, const char *name) {
    const char *dirs[] = {getenv("TMPDIR"), getenv("TEMP"), getenv("TMP")};
    const char *dir = "/tmp";
    for (size_t i = 0; i < 3; i++)
        if (dirs[i] && dirs[i][0]) {
            dir = dirs[i];
            break;
        }
    snprintf(out, n, "%s" PATH_SEP "%s", dir, name);
}
int last_error_empty(void) { return envlight_last_error_message()[0] == '\0'; }

/* ------------------------------------------------------------------------------------------ */
/* Independent implementation of the SH contract (double precision)                           */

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
void normalize3(double d[3]) {
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    d[0] /= l, d[1] /= l, d[2] /= l;
}
void random_dir(double d[3]) {
    double z = 2 * urand() - 1, phi = 2 * PI * urand(), r = sqrt(1 - z * z);
    d[0] = r * cos(phi), d[1] = r * sin(phi), d[2] = z;
}
/* f(d) for channel c */
double sh_eval(const float *sh27, int c, const double d[3]) {
    double y[9], s = 0;
    basis(d, y);
    for (int i = 0; i < 9; i++) s += sh27[c * 9 + i] * y[i];
    return s;
}
double irradiance_ref(const float *sh27, int c, const double n[3]) {
    static const double A[9] = {PI, 2 * PI / 3, 2 * PI / 3, 2 * PI / 3, PI / 4, PI / 4, PI / 4, PI / 4, PI / 4};
    double y[9], s = 0;
    basis(n, y);
    for (int i = 0; i < 9; i++) s += A[i] * sh27[c * 9 + i] * y[i];
    return s;
}
/* v' = q v q^-1 for unit q (x, y, z, w) */
void quat_rotate(const double q[4], const double v[3], double out[3]) {
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
    out[0] = v[0] + w * tx + (y * tz - z * ty);
    out[1] = v[1] + w * ty + (z * tx - x * tz);
    out[2] = v[2] + w * tz + (x * ty - y * tx);
}
/* SH of a delta light of colour col from direction d: c_i = col * Y_i(d) */
void sh_directional(const double d[3], const double col[3], float out27[27]) {
    double y[9];
    basis(d, y);
    for (int c = 0; c < 3; c++)
        for (int i = 0; i < 9; i++) out27[c * 9 + i] = (float)(col[c] * y[i]);
}
void random_sh(float sh[27]) {
    for (int i = 0; i < 27; i++) sh[i] = (float)(2 * urand() - 1);
}
double srgb_to_linear(double v) { return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4); }
double linear_to_srgb(double v) { return v <= 0.0031308 ? v * 12.92 : 1.055 * pow(v, 1 / 2.4) - 0.055; }

/* ------------------------------------------------------------------------------------------ */
/* Images                                                                                      */

/* A deterministic, non-uniform RGB test image (top row first, tight RGB8). */
uint8_t *make_rgb(uint32_t w, uint32_t h, unsigned seed) {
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
uint8_t *make_uniform_rgba(uint32_t w, uint32_t h, uint8_t r, uint8_t g, uint8_t b) {
    uint8_t *p = malloc((size_t)w * h * 4);
    for (size_t i = 0; i < (size_t)w * h; i++) p[i * 4] = r, p[i * 4 + 1] = g, p[i * 4 + 2] = b, p[i * 4 + 3] = 255;
    return p;
}
/* Lays out an RGB8 top-first image in the given format/stride/origin. */
uint8_t *layout(const uint8_t *rgb, uint32_t w, uint32_t h, uint32_t format, size_t stride, uint32_t origin,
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
envlight_frame frame_of(const uint8_t *data, size_t len, uint32_t w, uint32_t h, size_t stride,
                               uint32_t format, uint32_t origin, uint32_t encoding) {
    envlight_frame f = ENVLIGHT_FRAME_INIT;
    f.data = data, f.data_len = len, f.width = w, f.height = h, f.stride_bytes = stride;
    f.format = format, f.origin = origin, f.encoding = encoding;
    return f;
}

envlight_estimator *new_classical(void) {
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
