/* Threads sharing one estimator while others reset it: the ThreadSanitizer client
 * (tests/stress/tsan.sh builds it and the library with -fsanitize=thread / -Zsanitizer=thread).
 *
 * T threads share one CNN estimator with smoothing on: each estimates frames with an orientation
 * (through the world probe and the smoothing filter) and without, calls envlight_estimate_sh (the
 * process-wide estimator), and every few frames resets the shared estimator, so that resets of the
 * probe and the filter run concurrently with estimates that use them. The results depend on the
 * interleaving, so the checks are the ABI's: every status is a success, every output is finite.
 * ThreadSanitizer's reports are the real result (tsan.sh fails on any).
 *
 * usage: reset_race [threads] [iterations_per_thread] [cnn|classical]
 * Last line: "N passed, N failed".
 */
#include "envlight.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 64
#define H 48

static uint8_t frames[3][W * H * 4];
static envlight_estimator *shared;
static long iterations = 200;
static int failures;
static pthread_mutex_t fail_lock = PTHREAD_MUTEX_INITIALIZER;

static void fail(const char *what, int32_t st) {
    pthread_mutex_lock(&fail_lock);
    if (failures < 10) fprintf(stderr, "FAIL %s: status %d (%s)\n", what, st, envlight_last_error_message());
    failures++;
    pthread_mutex_unlock(&fail_lock);
}

static int finite(const float *v, int n) {
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static void *worker(void *arg) {
    long id = (long)arg;
    for (long i = 0; i < iterations; i++) {
        int k = (int)((i + id) % 3);
        envlight_frame f = ENVLIGHT_FRAME_INIT;
        f.data = frames[k], f.data_len = sizeof frames[k], f.width = W, f.height = H;
        envlight_result r = ENVLIGHT_RESULT_INIT;
        /* A head turn: yaw grows with i, one thread a little ahead of the next. */
        float yaw = 0.05f * (float)(i + 7 * id);
        const float q[4] = {0.0f, sinf(yaw / 2), 0.0f, cosf(yaw / 2)};
        int32_t st = envlight_estimate(shared, &f, (i % 4 == 3) ? NULL : q, 0.033 * (double)i, &r);
        if (st < 0 || !finite(r.sh_camera, 27) || !finite(r.sh_world, 27) || !finite(r.ambient_world, 27))
            fail("envlight_estimate", st);
        if (i % 5 == (id % 5)) {
            st = envlight_estimator_reset(shared);
            if (st != ENVLIGHT_OK) fail("envlight_estimator_reset", st);
        }
        if (i % 7 == 0) {
            float sh[27];
            st = envlight_estimate_sh(frames[k], W, H, sh);
            if (st < 0 || !finite(sh, 27)) fail("envlight_estimate_sh", st);
        }
    }
    return NULL;
}

int main(int argc, char **argv) {
    int threads = argc > 1 ? atoi(argv[1]) : 8;
    iterations = argc > 2 ? atol(argv[2]) : 200;
    int classical = argc > 3 && strcmp(argv[3], "classical") == 0;
    if (threads < 1 || threads > 64 || iterations < 1) {
        fprintf(stderr, "bad arguments\n");
        return 2;
    }
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < W * H; i++) {
            uint8_t *p = &frames[k][i * 4];
            p[0] = (uint8_t)(i * (k + 3)), p[1] = (uint8_t)(i / W * 5), p[2] = (uint8_t)(k * 80 + 40), p[3] = 255;
            if (k == 1 && i % W > W / 2 && i / W < H / 3) p[0] = p[1] = p[2] = 255; /* a clipped window */
        }
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&c);
    if (classical) c.method = ENVLIGHT_METHOD_CLASSICAL;
    c.smoothing_half_life_s = 0.5f;
    c.hysteresis_enter = 0.04f;
    c.hysteresis_exit = 0.01f;
    int32_t st = envlight_estimator_new(&c, &shared);
    if (st < 0) {
        fprintf(stderr, "estimator_new: %d %s\n", st, envlight_last_error_message());
        printf("0 passed, 1 failed\n");
        return 1;
    }
    pthread_t tid[64];
    for (long t = 0; t < threads; t++) pthread_create(&tid[t], NULL, worker, (void *)t);
    for (int t = 0; t < threads; t++) pthread_join(tid[t], NULL);
    envlight_estimator_free(shared);
    printf("reset_race: %s (status %s), %d threads x %ld iterations, %d failures\n",
           classical ? "classical" : "default method", envlight_status_name(st), threads, iterations, failures);
    printf("%d passed, %d failed\n", failures == 0, failures != 0);
    return failures ? 1 : 0;
}
