/* The C harness: library information and the SH maths against the C implementation of the contract. */
#include "harness.h"

void test_info(void) {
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

void test_sh_rotate(void) {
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

void test_sh_unity(void) {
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

void test_sh_irradiance(void) {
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

void test_sh_dering_and_dominant(void) {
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
