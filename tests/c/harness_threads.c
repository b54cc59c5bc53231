/* The C harness: threads, create/free cycles and hardening (bounded resources, small stacks). */
#include "harness.h"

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

void test_threads(void) {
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

void test_create_free_cycles(void) {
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

void test_hardening(void) {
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
