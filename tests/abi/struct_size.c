/*
 * The struct_size rule, as an application sees it (README "C ABI: compatibility").
 *
 * Compiled twice by tests/abi/run.sh and run against the current libenvlight:
 *   - against tests/abi/1.0/envlight.h, the header of release 1.0, kept unchanged: an application
 *     built last release. Once the current header has grown past 1.0, its structs are smaller
 *     than the library's, and this is the old caller the library must serve;
 *   - against include/envlight.h: a current application.
 * Either way it names only the fields of 1.0, and besides the header's own sizeof it passes every
 * older caller's size (each 1.0 field boundary from the documented 1.0 minimum on), sizes below
 * the minimum (0 included), and one larger than the header's (a newer caller).
 *
 * Every struct is placed twice: so that it ends at a page the process may not touch (mprotect
 * PROT_NONE: reading or writing one byte past struct_size is a SIGSEGV, reported by the handler
 * below), and followed by guard bytes (writes past struct_size are seen; for inputs, guard bytes
 * that would be invalid values if read: 0x80808080 is a negative float and an invalid flag).
 * The copy at a page end is usually misaligned, which the library must also accept.
 *
 * Last line: "N passed, N failed"; exit status 0 only when nothing failed.
 */
#define _DEFAULT_SOURCE
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "envlight.h"

static int g_passed, g_failed;
static const char *volatile g_case = "setup";

#define CHECK(cond, ...)                                                                     \
    do {                                                                                     \
        if (cond) {                                                                          \
            g_passed++;                                                                      \
        } else {                                                                             \
            g_failed++;                                                                      \
            printf("FAIL %s:%d [%s]: ", __FILE__, __LINE__, g_case);                        \
            printf(__VA_ARGS__);                                                             \
            printf(" (last error: %s)\n", envlight_last_error_message());                   \
        }                                                                                    \
    } while (0)

static void on_segv(int sig) {
    (void)sig;
    static const char msg[] = "FAIL: SIGSEGV: the library touched memory past struct_size in case: ";
    (void)!write(1, msg, sizeof msg - 1);
    (void)!write(1, g_case, strlen(g_case));
    (void)!write(1, "\n", 1);
    _exit(3);
}

/* The documented 1.0 minimum of each struct: the end of its last required field. */
#define CONFIG_MIN offsetof(envlight_config, world_probe)
#define FRAME_MIN offsetof(envlight_frame, exposure)
#define RESULT_MIN offsetof(envlight_result, coverage)

/* Sizes an application may pass: every 1.0 field boundary from the minimum up, the header's
 * sizeof, one larger (a newer application), and some below the minimum. */
static const size_t CONFIG_ENDS[] = {offsetof(envlight_config, world_probe),
                                     offsetof(envlight_config, runtime_search_system),
                                     offsetof(envlight_config, runtime_search_system) + 4, sizeof(envlight_config),
                                     sizeof(envlight_config) + 8};
static const size_t FRAME_ENDS[] = {offsetof(envlight_frame, exposure), offsetof(envlight_frame, exposure) + 4,
                                    sizeof(envlight_frame), sizeof(envlight_frame) + 8};
static const size_t RESULT_ENDS[] = {offsetof(envlight_result, coverage), offsetof(envlight_result, frames_fused),
                                     offsetof(envlight_result, frames_fused) + 4, sizeof(envlight_result),
                                     sizeof(envlight_result) + 8};
#define N(a) (sizeof a / sizeof a[0])

/* ------------------------------------------------------------------------------------------ */
/* Placement: a struct of `size` bytes (at least its 4-byte struct_size) ending at a PROT_NONE  */
/* page, or followed by GUARD bytes.                                                            */

#define GUARD 64
typedef struct {
    uint8_t *map;
    size_t map_len;
    uint8_t *at;   /* where the struct begins */
    size_t bytes;  /* bytes the struct occupies: max(size, 4) */
    int page_end;  /* 1: ends at a protected page; 0: followed by GUARD bytes */
} placed;

static size_t page_size(void) { return (size_t)sysconf(_SC_PAGESIZE); }

/* Places the first `size` bytes of `image` (a struct of the header's layout) as described above;
 * bytes past `size` in the guard placement are `guard`. */
static placed place(const void *image, size_t image_len, size_t size, int page_end, uint8_t guard) {
    placed p;
    size_t ps = page_size();
    p.bytes = size < 4 ? 4 : size;
    p.page_end = page_end;
    p.map_len = ((p.bytes + GUARD) / ps + 2) * ps;
    p.map = mmap(NULL, p.map_len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p.map == MAP_FAILED) {
        perror("mmap");
        exit(2);
    }
    uint8_t *fence = p.map + p.map_len - ps;
    if (mprotect(fence, ps, PROT_NONE) != 0) {
        perror("mprotect");
        exit(2);
    }
    p.at = page_end ? fence - p.bytes : fence - p.bytes - GUARD;
    memset(p.at, guard, page_end ? p.bytes : p.bytes + GUARD);
    memcpy(p.at, image, p.bytes < image_len ? p.bytes : image_len);
    uint32_t s = (uint32_t)size;
    memcpy(p.at, &s, 4);
    return p;
}

static int guard_intact(const placed *p, uint8_t guard) {
    if (p->page_end) return 1; /* the protected page is its own guard */
    for (size_t i = 0; i < GUARD; i++)
        if (p->at[p->bytes + i] != guard) return 0;
    return 1;
}

static void unplace(placed *p) { munmap(p->map, p->map_len); }

/* ------------------------------------------------------------------------------------------ */

static uint8_t g_pixels[64 * 48 * 4];

static envlight_frame good_frame(void) {
    envlight_frame f = ENVLIGHT_FRAME_INIT;
    f.data = g_pixels, f.data_len = sizeof g_pixels, f.width = 64, f.height = 48;
    f.format = ENVLIGHT_FORMAT_RGBA8, f.origin = ENVLIGHT_ORIGIN_TOP_LEFT, f.encoding = ENVLIGHT_ENCODING_SRGB;
    f.exposure = 0.0f;
    return f;
}

static envlight_config classical_config(void) {
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    if (envlight_config_default(&c) != ENVLIGHT_OK) {
        printf("FAIL: envlight_config_default with the header's own size: %s\n", envlight_last_error_message());
        exit(2);
    }
    c.method = ENVLIGHT_METHOD_CLASSICAL;
    return c;
}

/* envlight_config_default into a config of `size` bytes. */
static void test_config_default(void) {
    envlight_config full = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&full);
    const size_t too_small[] = {0, 1, 4, CONFIG_MIN - 4, CONFIG_MIN - 1};
    for (int pe = 0; pe <= 1; pe++) {
        for (size_t i = 0; i < N(too_small); i++) {
            g_case = pe ? "config_default, size below the minimum, page end" : "config_default, size below the minimum";
            envlight_config junk;
            memset(&junk, 0x5C, sizeof junk);
            placed p = place(&junk, sizeof junk, too_small[i], pe, 0xA5);
            CHECK(envlight_config_default((envlight_config *)(void *)p.at) == ENVLIGHT_ERR_INVALID_ARGUMENT,
                  "struct_size %zu accepted", too_small[i]);
            int untouched = memcmp(p.at + 4, (uint8_t *)&junk + 4, p.bytes - 4) == 0 && guard_intact(&p, 0xA5);
            CHECK(untouched, "struct_size %zu: bytes written", too_small[i]);
            CHECK(strstr(envlight_last_error_message(), "ENVLIGHT_CONFIG_INIT") != NULL, "message names the macro");
            unplace(&p);
        }
        for (size_t i = 0; i < N(CONFIG_ENDS); i++) {
            size_t size = CONFIG_ENDS[i];
            g_case = pe ? "config_default, page end" : "config_default, guard bytes";
            envlight_config junk;
            memset(&junk, 0x5C, sizeof junk);
            placed p = place(&junk, sizeof junk, size, pe, 0xA5);
            CHECK(envlight_config_default((envlight_config *)(void *)p.at) == ENVLIGHT_OK, "struct_size %zu", size);
            CHECK(guard_intact(&p, 0xA5), "struct_size %zu: written past it", size);
            envlight_config got;
            memset(&got, 0x5C, sizeof got);
            memcpy(&got, p.at, size < sizeof got ? size : sizeof got);
            uint32_t s;
            memcpy(&s, p.at, 4);
            CHECK(s == size, "struct_size rewritten to %u", s);
            size_t cmp = size < sizeof got ? size : sizeof got;
            /* Compare only whole fields: padding bytes may hold anything. */
            CHECK(got.method == full.method && got.model_path == NULL && got.runtime_path == NULL &&
                      got.intra_op_threads == 1 && got.hfov_deg == full.hfov_deg && got.dering == 1 &&
                      got.fallback_to_classical == 1 && got.hysteresis_enter == 0 && got.hysteresis_exit == 0,
                  "struct_size %zu: defaults of the required fields", size);
            if (cmp >= offsetof(envlight_config, world_probe) + 4)
                CHECK(got.world_probe == 1, "size %zu: world_probe default %u", size, got.world_probe);
            unplace(&p);
        }
    }
}

/* envlight_estimator_new from a config of `size` bytes, and what the absent fields became. */
static void test_estimator_new(void) {
    envlight_config c = classical_config();
    c.world_probe = 0; /* a value that differs from the default, where the caller passes it */
    for (int pe = 0; pe <= 1; pe++) {
        g_case = pe ? "estimator_new, size below the minimum, page end" : "estimator_new, size below the minimum";
        const size_t too_small[] = {0, 4, CONFIG_MIN - 4};
        for (size_t i = 0; i < N(too_small); i++) {
            placed p = place(&c, sizeof c, too_small[i], pe, 0x80);
            envlight_estimator *const SENT = (envlight_estimator *)(uintptr_t)0x1234;
            envlight_estimator *e = SENT;
            CHECK(envlight_estimator_new((const envlight_config *)(void *)p.at, &e) == ENVLIGHT_ERR_INVALID_ARGUMENT &&
                      e == SENT,
                  "struct_size %zu: accepted or handle written", too_small[i]);
            unplace(&p);
        }
        for (size_t i = 0; i < N(CONFIG_ENDS); i++) {
            size_t size = CONFIG_ENDS[i];
            g_case = pe ? "estimator_new, page end" : "estimator_new, guard bytes 0x80 (invalid if read)";
            placed p = place(&c, sizeof c, size, pe, 0x80);
            /* A newer caller's fields past this header's sizeof are its INIT macro's zeros (0 is
             * each appended field's default); 0x80 there would be an invalid value for a library
             * that knows them. */
            if (size > sizeof c) memset(p.at + sizeof c, 0, size - sizeof c);
            envlight_estimator *e = NULL;
            int32_t st = envlight_estimator_new((const envlight_config *)(void *)p.at, &e);
            CHECK(st == ENVLIGHT_OK && e != NULL, "struct_size %zu -> %s", size, envlight_status_name(st));
            unplace(&p);
            if (!e) continue;
            /* world_probe: the caller's 0 when within struct_size, else the default 1 */
            envlight_frame f = good_frame();
            envlight_result r = ENVLIGHT_RESULT_INIT;
            const float q[4] = {0, 0, 0, 1};
            CHECK(envlight_estimate(e, &f, q, 0.0, &r) == ENVLIGHT_OK, "estimate");
            uint32_t expect = size >= offsetof(envlight_config, world_probe) + 4 ? 0u : 1u;
            CHECK(r.frames_fused == expect, "struct_size %zu: frames_fused %u, expected %u (world_probe %s)", size,
                  r.frames_fused, expect, expect ? "default" : "as passed");
            envlight_estimator_free(e);
        }
    }
}

/* envlight_estimate with a frame and a result of every size. */
static void test_estimate(void) {
    for (size_t i = 0; i < sizeof g_pixels; i++) g_pixels[i] = (uint8_t)(i * 7 % 251);
    envlight_config c = classical_config();
    envlight_estimator *e = NULL;
    envlight_estimator_new(&c, &e);
    envlight_frame f = good_frame();
    envlight_result ref = ENVLIGHT_RESULT_INIT, alone = ENVLIGHT_RESULT_INIT; /* with / without a pose */
    const float q[4] = {0, 0, 0, 1};
    g_case = "estimate, reference";
    CHECK(envlight_estimate(e, &f, q, NAN, &ref) == ENVLIGHT_OK && ref.frames_fused == 1, "reference estimate");
    CHECK(envlight_estimate(e, &f, NULL, NAN, &alone) == ENVLIGHT_OK, "reference estimate without a pose");
    envlight_estimator_reset(e);

    for (int pe = 0; pe <= 1; pe++) {
        /* frames of every size; the result at full size */
        for (size_t i = 0; i < N(FRAME_ENDS); i++) {
            size_t size = FRAME_ENDS[i];
            g_case = pe ? "estimate, frame at a page end" : "estimate, frame followed by 0x80 (invalid exposure)";
            placed p = place(&f, sizeof f, size, pe, 0x80);
            envlight_result r = ENVLIGHT_RESULT_INIT;
            int32_t st = envlight_estimate(e, (const envlight_frame *)(void *)p.at, NULL, NAN, &r);
            CHECK(st == ENVLIGHT_OK, "frame struct_size %zu -> %s", size, envlight_status_name(st));
            CHECK(memcmp(r.sh_camera, alone.sh_camera, sizeof r.sh_camera) == 0, "frame struct_size %zu: other SH", size);
            unplace(&p);
        }
        /* results of every size */
        for (size_t i = 0; i < N(RESULT_ENDS); i++) {
            size_t size = RESULT_ENDS[i];
            g_case = pe ? "estimate, result at a page end" : "estimate, result followed by guard bytes";
            envlight_result junk;
            memset(&junk, 0x5C, sizeof junk);
            placed p = place(&junk, sizeof junk, size, pe, 0xA5);
            int32_t st = envlight_estimate(e, &f, q, NAN, (envlight_result *)(void *)p.at);
            envlight_estimator_reset(e);
            CHECK(st == ENVLIGHT_OK, "result struct_size %zu -> %s", size, envlight_status_name(st));
            CHECK(guard_intact(&p, 0xA5), "result struct_size %zu: written past it", size);
            envlight_result got;
            memset(&got, 0x5C, sizeof got);
            memcpy(&got, p.at, size < sizeof got ? size : sizeof got);
            CHECK(got.struct_size == size, "struct_size rewritten to %u", got.struct_size);
            CHECK(memcmp(got.sh_camera, ref.sh_camera, sizeof got.sh_camera) == 0 &&
                      memcmp(got.ambient_world, ref.ambient_world, sizeof got.ambient_world) == 0 &&
                      got.used_fallback == ref.used_fallback,
                  "result struct_size %zu: the required fields", size);
            if (size >= offsetof(envlight_result, coverage) + 4)
                CHECK(got.coverage == ref.coverage, "result %zu: coverage %g", size, got.coverage);
            if (size >= offsetof(envlight_result, frames_fused) + 4)
                CHECK(got.frames_fused == 1, "result %zu: frames_fused %u", size, got.frames_fused);
            unplace(&p);
        }
        /* below the minimum: an error, nothing written */
        const size_t too_small[] = {0, 4, RESULT_MIN - 4};
        for (size_t i = 0; i < N(too_small); i++) {
            g_case = "estimate, result below the minimum";
            envlight_result junk;
            memset(&junk, 0x5C, sizeof junk);
            placed p = place(&junk, sizeof junk, too_small[i], pe, 0xA5);
            CHECK(envlight_estimate(e, &f, q, NAN, (envlight_result *)(void *)p.at) == ENVLIGHT_ERR_INVALID_ARGUMENT,
                  "result struct_size %zu accepted", too_small[i]);
            CHECK(memcmp(p.at + 4, (uint8_t *)&junk + 4, p.bytes - 4) == 0 && guard_intact(&p, 0xA5),
                  "result struct_size %zu: written", too_small[i]);
            unplace(&p);
            g_case = "estimate, frame below the minimum";
            const size_t fsmall[] = {0, 4, FRAME_MIN - 4};
            placed fp = place(&f, sizeof f, fsmall[i], pe, 0x80);
            envlight_result r = ENVLIGHT_RESULT_INIT, before = ENVLIGHT_RESULT_INIT;
            CHECK(envlight_estimate(e, (const envlight_frame *)(void *)fp.at, NULL, NAN, &r) ==
                          ENVLIGHT_ERR_INVALID_ARGUMENT &&
                      memcmp(&r, &before, sizeof r) == 0,
                  "frame struct_size %zu accepted, or the result written", fsmall[i]);
            unplace(&fp);
        }
    }
    envlight_estimator_free(e);
}

int main(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_segv;
    sigaction(SIGSEGV, &sa, NULL);
    sigaction(SIGBUS, &sa, NULL);
    printf("envlight %s, struct_size client built against header %d.%d.%d (sizeof config %zu, frame %zu, result "
           "%zu)\n",
           envlight_version(), ENVLIGHT_VERSION_MAJOR, ENVLIGHT_VERSION_MINOR, ENVLIGHT_VERSION_PATCH,
           sizeof(envlight_config), sizeof(envlight_frame), sizeof(envlight_result));
    int major = 0, minor = 0;
    g_case = "version";
    CHECK(sscanf(envlight_version(), "%d.%d", &major, &minor) == 2 && major == ENVLIGHT_VERSION_MAJOR &&
              minor >= ENVLIGHT_VERSION_MINOR,
          "library %s cannot serve header %d.%d", envlight_version(), ENVLIGHT_VERSION_MAJOR, ENVLIGHT_VERSION_MINOR);
    test_config_default();
    test_estimator_new();
    test_estimate();
    printf("%d passed, %d failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
