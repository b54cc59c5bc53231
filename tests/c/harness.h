/*
 * Shared by the files of the C harness (tests/c/harness*.c, one program; usage in harness.c):
 * the pass/fail counters and the options, the CHECK and EXPECT macros, the helpers
 * (harness_util.c: test images and an independent C implementation of the SH contract) and the
 * test groups (harness_sh.c, harness_estimate.c, harness_threads.c). Include it first: it sets
 * the POSIX feature level before any system header.
 */
#ifndef ENVLIGHT_HARNESS_H
#define ENVLIGHT_HARNESS_H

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

#define PI 3.14159265358979323846

/* Counters and options (harness_util.c; set by main). */
extern int g_passed, g_failed;
extern const char *g_fixture;
extern const char *g_nonfinite;
extern const char *g_non_ort_lib;  /* absolute path of a real shared library that is not ONNX Runtime */
extern const char *g_bound_models; /* tests/c/models (make_bound_models.py) */
extern const char *g_ort_copy;     /* a second, different file holding ONNX Runtime */
extern int g_uaf;
extern int g_have_ort;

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

/* The value output buffers are filled with before a call that must leave them untouched. */
#define SENTINEL 1234.5f

/* Helpers (harness_util.c). */
void fill(float *p, size_t n, float v);
int all_eq(const float *p, size_t n, float v);
int all_finite(const float *p, size_t n);
double max_abs_diff(const float *a, const float *b, size_t n);
double max_abs(const float *a, size_t n);
double urand(void);
int last_error_nonempty(void);
void temp_path(char *out, size_t n, const char *name);
int last_error_empty(void);
void normalize3(double d[3]);
void random_dir(double d[3]);
double sh_eval(const float *sh27, int c, const double d[3]);
double irradiance_ref(const float *sh27, int c, const double n[3]);
void quat_rotate(const double q[4], const double v[3], double out[3]);
void sh_directional(const double d[3], const double col[3], float out27[27]);
void random_sh(float sh[27]);
double srgb_to_linear(double v);
double linear_to_srgb(double v);
uint8_t *make_rgb(uint32_t w, uint32_t h, unsigned seed);
uint8_t *make_uniform_rgba(uint32_t w, uint32_t h, uint8_t r, uint8_t g, uint8_t b);
uint8_t *layout(const uint8_t *rgb, uint32_t w, uint32_t h, uint32_t format, size_t stride, uint32_t origin, size_t *len_out);
envlight_frame frame_of(const uint8_t *data, size_t len, uint32_t w, uint32_t h, size_t stride, uint32_t format, uint32_t origin, uint32_t encoding);
envlight_estimator *new_classical(void);

/* Test groups: SH maths (harness_sh.c), estimation, configuration, world probe and reflections
   (harness_estimate.c), threads, cycles and hardening (harness_threads.c). */
void test_info(void);
void test_sh_rotate(void);
void test_sh_unity(void);
void test_sh_irradiance(void);
void test_sh_dering_and_dominant(void);
void test_estimate_sh(void);
void test_config_and_new(void);
void test_ort_path(void);
void test_estimate_errors(void);
void test_layouts(envlight_estimator *e, const char *label);
void test_classical_closed_forms(void);
void test_world_probe(void);
void test_reflections(void);
void test_threads(void);
void test_create_free_cycles(void);
void test_hardening(void);

#endif
