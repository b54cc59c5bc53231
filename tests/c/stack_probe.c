/*
 * Measures the smallest thread stack the CNN path needs: runs envlight_estimator_new (default
 * configuration: the embedded model through ONNX Runtime, no fallback), envlight_estimate and
 * envlight_estimate_sh, then envlight_estimator_free, on one pthread created with exactly
 * STACK_BYTES of stack (pthread_attr_setstacksize; with glibc the thread's static TLS comes out
 * of the same mapping, as for any host thread). The first use of ONNX Runtime in the process
 * happens on that thread. Prints the statuses; a stack overflow kills the process (SIGSEGV).
 *   stack_probe STACK_BYTES
 * Used to choose ENVLIGHT_MIN_THREAD_STACK_BYTES (docs/robustness.md); not part of the tests.
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "envlight.h"

static int32_t st_new = 99, st_est = 99, st_sh = 99;

static void *body(void *arg) {
    (void)arg;
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&c);
    c.method = ENVLIGHT_METHOD_CNN;
    c.fallback_to_classical = 0;
    envlight_estimator *e = NULL;
    st_new = envlight_estimator_new(&c, &e);
    if (st_new != ENVLIGHT_OK) return NULL;
    static uint8_t px[256 * 192 * 4];
    for (size_t i = 0; i < sizeof px; i++) px[i] = (uint8_t)(i * 7 % 251);
    envlight_frame f = ENVLIGHT_FRAME_INIT;
    f.data = px, f.data_len = sizeof px, f.width = 256, f.height = 192; /* RGBA8, top-left, sRGB: 0 */
    envlight_result r = ENVLIGHT_RESULT_INIT;
    st_est = envlight_estimate(e, &f, NULL, 0.0, &r);
    float sh[27];
    st_sh = envlight_estimate_sh(px, 256, 192, sh);
    envlight_estimator_free(e);
    return NULL;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s STACK_BYTES\n", argv[0]);
        return 2;
    }
    size_t stack = (size_t)strtoull(argv[1], NULL, 0);
    pthread_attr_t a;
    pthread_attr_init(&a);
    int rc = pthread_attr_setstacksize(&a, stack);
    if (rc != 0) {
        fprintf(stderr, "pthread_attr_setstacksize(%zu): %s\n", stack, strerror(rc));
        return 2;
    }
    pthread_t t;
    rc = pthread_create(&t, &a, body, NULL);
    if (rc != 0) {
        fprintf(stderr, "pthread_create: %s\n", strerror(rc));
        return 2;
    }
    pthread_join(t, NULL);
    printf("stack %zu: new %s, estimate %s, estimate_sh %s\n", stack, envlight_status_name(st_new),
           envlight_status_name(st_est), envlight_status_name(st_sh));
    return st_new == ENVLIGHT_OK && st_est == ENVLIGHT_OK && st_sh == ENVLIGHT_OK ? 0 : 1;
}
