/* Stress test of the C ABI (issue 6): T threads x N estimates, alternating between one shared
 * estimator handle, the process-wide envlight_estimate_sh and a per-thread handle. Every result
 * must be bitwise identical to a single-threaded reference for the same frame (inference is
 * deterministic), finite, and every call must succeed. Peak RSS is sampled after warm-up and at
 * the end; it must not grow. Prints `REPORT ...` lines and `N passed, N failed`.
 *
 * usage: stress [threads] [estimates_per_thread] [method: cnn|classical]
 */
#include "envlight.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#define W 256
#define H 192
#define NFRAMES 4

static uint8_t frames[NFRAMES][W * H * 4];
static float reference[NFRAMES][27];
static float reference_global[NFRAMES][27];
static envlight_estimator *shared;
static envlight_config config = ENVLIGHT_CONFIG_INIT;
static long per_thread = 10000;
static int failures;
static pthread_mutex_t fail_lock = PTHREAD_MUTEX_INITIALIZER;
/* Phases: every worker has created its own estimator and warmed up (RSS baseline), every worker
 * has finished its estimates (RSS end, all estimators still alive), then workers free and exit.
 * Comparing the two samples isolates growth proportional to the number of estimates from the
 * per-thread estimators' own memory. */
static pthread_barrier_t warm_barrier, done_barrier, exit_barrier;

static void fail(const char *what, int32_t st) {
    pthread_mutex_lock(&fail_lock);
    if (failures < 10) fprintf(stderr, "FAIL %s: status %d (%s)\n", what, st, envlight_last_error_message());
    failures++;
    pthread_mutex_unlock(&fail_lock);
}

static long rss_kib(void) {
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, resident = 0;
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
        fclose(f);
    }
    return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

static int finite27(const float *v) {
    for (int i = 0; i < 27; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static int estimate_handle(envlight_estimator *e, int k, float out[27]) {
    envlight_frame f = ENVLIGHT_FRAME_INIT;
    f.data = frames[k], f.data_len = sizeof frames[k], f.width = W, f.height = H;
    f.format = ENVLIGHT_FORMAT_RGBA8, f.origin = ENVLIGHT_ORIGIN_TOP_LEFT, f.encoding = ENVLIGHT_ENCODING_SRGB;
    envlight_result r = ENVLIGHT_RESULT_INIT;
    int32_t st = envlight_estimate(e, &f, NULL, NAN, &r);
    if (st < 0) return st;
    memcpy(out, r.sh_camera, sizeof r.sh_camera);
    return 0;
}

static void *worker(void *arg) {
    long id = (long)arg;
    envlight_estimator *own = NULL;
    int32_t st = envlight_estimator_new(&config, &own);
    if (st < 0) {
        fail("per-thread estimator_new", st);
        return NULL;
    }
    float out[27];
    for (int i = 0; i < 100; i++) estimate_handle(own, i % NFRAMES, out);
    pthread_barrier_wait(&warm_barrier);
    for (long i = 0; i < per_thread; i++) {
        int k = (int)((i + id) % NFRAMES);
        switch (i % 3) {
        case 0:
            st = estimate_handle(shared, k, out);
            if (st < 0 || memcmp(out, reference[k], sizeof out) != 0 || !finite27(out)) fail("shared handle", st);
            break;
        case 1:
            st = estimate_handle(own, k, out);
            if (st < 0 || memcmp(out, reference[k], sizeof out) != 0 || !finite27(out)) fail("own handle", st);
            break;
        default:
            st = envlight_estimate_sh(frames[k], W, H, out);
            if (st < 0 || memcmp(out, reference_global[k], sizeof out) != 0 || !finite27(out))
                fail("envlight_estimate_sh", st);
        }
    }
    pthread_barrier_wait(&done_barrier);
    pthread_barrier_wait(&exit_barrier);
    envlight_estimator_free(own);
    return NULL;
}

int main(int argc, char **argv) {
    int threads = argc > 1 ? atoi(argv[1]) : 16;
    per_thread = argc > 2 ? atol(argv[2]) : 10000;
    int classical = argc > 3 && strcmp(argv[3], "classical") == 0;
    if (threads < 1 || threads > 256 || per_thread < 1) {
        fprintf(stderr, "bad arguments\n");
        return 2;
    }
    /* Four different frames: gradients, a bright window, noise. */
    uint32_t s = 12345;
    for (int k = 0; k < NFRAMES; k++)
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                uint8_t *p = &frames[k][(y * W + x) * 4];
                s = s * 1664525u + 1013904223u;
                switch (k) {
                case 0: p[0] = (uint8_t)x; p[1] = (uint8_t)y; p[2] = 128; break;
                case 1: p[0] = p[1] = p[2] = (y < H / 3 && x > W / 2) ? 255 : 40; break;
                case 2: p[0] = (uint8_t)(s >> 24); p[1] = (uint8_t)(s >> 16); p[2] = (uint8_t)(s >> 8); break;
                default: p[0] = 200; p[1] = (uint8_t)(255 - y); p[2] = (uint8_t)(x / 2); break;
                }
                p[3] = 255;
            }
    envlight_config_default(&config);
    if (classical) config.method = ENVLIGHT_METHOD_CLASSICAL;
    int32_t st = envlight_estimator_new(&config, &shared);
    if (st < 0) {
        fprintf(stderr, "estimator_new: %d %s\n", st, envlight_last_error_message());
        printf("0 passed, 1 failed\n");
        return 1;
    }
    uint32_t fb = 0;
    envlight_estimator_uses_fallback(shared, &fb);
    for (int k = 0; k < NFRAMES; k++) {
        if (estimate_handle(shared, k, reference[k]) < 0) fail("reference", -1);
        if (envlight_estimate_sh(frames[k], W, H, reference_global[k]) < 0) fail("reference global", -1);
    }
    float out[27];
    for (int i = 0; i < 200; i++) estimate_handle(shared, i % NFRAMES, out);
    pthread_barrier_init(&warm_barrier, NULL, (unsigned)threads + 1);
    pthread_barrier_init(&done_barrier, NULL, (unsigned)threads + 1);
    pthread_barrier_init(&exit_barrier, NULL, (unsigned)threads + 1);
    pthread_t tid[256];
    for (long t = 0; t < threads; t++) pthread_create(&tid[t], NULL, worker, (void *)t);
    pthread_barrier_wait(&warm_barrier);
    long rss_warm = rss_kib();
    pthread_barrier_wait(&done_barrier);
    long rss_end = rss_kib();
    pthread_barrier_wait(&exit_barrier);
    for (int t = 0; t < threads; t++) pthread_join(tid[t], NULL);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    envlight_estimator_free(shared);

    long total = (long)threads * per_thread;
    printf("REPORT stress method=%s fallback=%u threads=%d estimates=%ld failures=%d rss_after_warmup_kib=%ld "
           "rss_end_kib=%ld rss_growth_kib=%ld peak_rss_kib=%ld\n",
           classical ? "classical" : "default", fb, threads, total, failures, rss_warm, rss_end, rss_end - rss_warm,
           ru.ru_maxrss);
    /* Both samples see the same live estimators; allow allocator slack (8 MiB), not growth
     * proportional to the number of estimates. */
    int passed = 0, failed = 0;
    if (failures == 0) passed++; else failed++;
    long allowance = 8192;
    if (getenv("ENVLIGHT_STRESS_UNDER_VALGRIND")) {
        /* Valgrind's own shadow memory dominates RSS there; leaks are its job instead. */
    } else if (rss_end - rss_warm <= allowance) passed++;
    else {
        failed++;
        fprintf(stderr, "FAIL rss grew by %ld KiB (allowance %ld)\n", rss_end - rss_warm, allowance);
    }
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
