// Tests of the P/Invoke layer against the real native library (libenvlight.so under mono;
// the package's plugin inside Unity).
using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class NativeTests
    {
        [Test]
        public void VersionIsReported()
        {
            Assert.IsFalse(string.IsNullOrEmpty(Native.Version));
        }

        /// <summary>The C name the header gives a managed status: Ok -> ENVLIGHT_OK, OkFallback -> ENVLIGHT_OK_FALLBACK, InvalidSize -> ENVLIGHT_ERR_INVALID_SIZE.</summary>
        static string CName(EnvLightStatus s)
        {
            var snake = System.Text.RegularExpressions.Regex.Replace(s.ToString(), "(?<=[a-z0-9])([A-Z])", "_$1").ToUpperInvariant();
            return (int)s >= 0 ? "ENVLIGHT_" + snake : "ENVLIGHT_ERR_" + snake;
        }

        [Test]
        public void EveryManagedStatusHasTheNativeNameAndNothingElseIsAStatus()
        {
            // NativeTypes.cs mirrors the C status list by hand; this ties every value AND its name to
            // envlight_status_name, and checks that the library knows no status the C# enum lacks.
            var values = (EnvLightStatus[])Enum.GetValues(typeof(EnvLightStatus));
            foreach (var s in values)
                Assert.AreEqual(CName(s), Native.StatusName((int)s), "EnvLightStatus." + s + " = " + (int)s);
            int unknown = 0;
            for (int code = -200; code <= 200; code++)
            {
                if (Array.IndexOf(values, (EnvLightStatus)code) >= 0) continue;
                Assert.AreEqual("ENVLIGHT_UNKNOWN_STATUS", Native.StatusName(code), "code " + code + " is a native status missing from EnvLightStatus");
                unknown++;
            }
            foreach (int code in new[] { int.MinValue, int.MaxValue, -16, 2 })
                Assert.AreEqual("ENVLIGHT_UNKNOWN_STATUS", Native.StatusName(code), "code " + code);
            Assert.AreEqual(401 - values.Length, unknown);
        }

        [Test]
        public void ErrorsBecomeExceptionsWithTheNativeMessage()
        {
            var sh = new float[27];
            var ex = Assert.Throws<EnvLightException>(() => Native.ShRotate(sh, new float[] { 0, 0, 0, 0 }));
            Assert.AreEqual(EnvLightStatus.InvalidArgument, ex.Status);
            Assert.AreEqual("ENVLIGHT_ERR_INVALID_ARGUMENT", ex.StatusName);
            Assert.IsFalse(string.IsNullOrEmpty(ex.NativeMessage), "envlight_last_error_message should explain the error");
            StringAssert.Contains("envlight_sh_rotate", ex.Message);

            sh[4] = float.NaN;
            var ex2 = Assert.Throws<EnvLightException>(() => Native.ShToUnity(sh));
            Assert.AreEqual(EnvLightStatus.NonFinite, ex2.Status);
        }

        [Test]
        public void OutputsAreUntouchedOnError()
        {
            var out27 = new float[27];
            for (int i = 0; i < 27; i++) out27[i] = 42f;
            var bad = new float[27]; bad[0] = float.PositiveInfinity;
            int st = Native.envlight_sh_to_unity(bad, out27);
            Assert.AreEqual((int)EnvLightStatus.NonFinite, st);
            foreach (var v in out27) Assert.AreEqual(42f, v);
        }

        [Test]
        public void SuccessClearsTheLastError()
        {
            Assert.Throws<EnvLightException>(() => Native.ShRotate(new float[27], new float[4]));
            Native.ShToUnity(new float[27]);
            Assert.AreEqual("", Native.LastErrorMessage);
        }

        [Test]
        public void UnityConversionRoundTripsAndUsesTheContractScale()
        {
            var rng = new Random(5);
            var sh = TestUtil.RandomSh(rng);
            var u = Native.ShToUnity(sh);
            float[] k = { 0.282095f, 0.325735f, 0.325735f, 0.325735f, 0.273137f, 0.273137f, 0.078848f, 0.273137f, 0.136569f };
            for (int c = 0; c < 3; c++)
                for (int i = 0; i < 9; i++)
                    Assert.AreEqual(sh[c * 9 + i] * k[i], u[c * 9 + i], 2e-6f * (1 + Math.Abs(u[c * 9 + i])));
            var back = Native.ShFromUnity(u);
            for (int i = 0; i < 27; i++) Assert.AreEqual(sh[i], back[i], 1e-5f);
        }

        [Test]
        public void RotationMovesLightWithTheQuaternionLikeUnity()
        {
            // result(w) = f(q^-1 w): irradiance of the rotated SH at q*n equals the original's at n,
            // with q*n computed the way UnityEngine.Quaternion * Vector3 does (TestUtil.Rotate, a test oracle).
            var rng = new Random(6);
            for (int s = 0; s < 10; s++)
            {
                var sh = TestUtil.RandomSh(rng);
                var q = TestUtil.RandomQuaternion(rng);
                var rotated = Native.ShRotate(sh, q);
                for (int t = 0; t < 10; t++)
                {
                    var n = TestUtil.RandomUnitVector(rng);
                    var qn = TestUtil.Rotate(q, n);
                    var a = Native.ShIrradiance(sh, n);
                    var b = Native.ShIrradiance(rotated, qn);
                    for (int c = 0; c < 3; c++) Assert.AreEqual(a[c], b[c], 1e-4f * (1 + Math.Abs(a[c])));
                }
            }
        }
    }

    [TestFixture]
    public class NativeEstimatorTests
    {
        const int W = 64, H = 48;

        /// <summary>Classical, every frame estimated alone (no world probe): the single-frame contract.</summary>
        static EstimatorHandle NewClassical()
        {
            return EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical, HorizontalFovDegrees = 75f, WorldProbe = false });
        }

        static EstimationOutput RunJob(EstimatorHandle h, byte[] px, float[] q, double t, float exposure = 0f)
        {
            return NativeEstimator.Process(h, new FrameJob
            {
                Pixels = px, Width = W, Height = H, Origin = FrameOrigin.TopLeft, Qx = q[0], Qy = q[1], Qz = q[2], Qw = q[3], Timestamp = t, Exposure = exposure,
            });
        }

        [Test]
        public void HysteresisThresholdsReachTheNativeConfig()
        {
            // The one hysteresis rule is the native one: the thresholds must arrive in envlight_config.
            // (1) The native validation sees them: exit > enter is rejected by envlight_estimator_new.
            var ex = Assert.Throws<EnvLightException>(() => EstimatorHandle.Create(new EstimatorOptions
            {
                Method = EnvLightMethod.Classical, WorldProbe = false, HysteresisEnter = 0.01f, HysteresisExit = 0.02f,
            }));
            Assert.AreEqual(EnvLightStatus.InvalidArgument, ex.Status);
            StringAssert.Contains("hysteresis", ex.NativeMessage);
            // (2) Behaviour: a small change is held back natively with Enter = 0.5, passes with hysteresis off,
            // and a large change wakes the held estimate.
            var a = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 255, 255 }, new byte[] { 60, 60, 60 });
            var small = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 245, 245, 245 }, new byte[] { 66, 66, 66 });
            var large = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 40, 40, 40 }, new byte[] { 10, 10, 10 });
            var q = TestUtil.AngleAxis(20f, 0, 1, 0);
            using (var held = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical, WorldProbe = false, HysteresisEnter = 0.5f, HysteresisExit = 0.1f }))
            using (var off = NewClassical())
            {
                var first = RunJob(held, a, q, 0.0);
                var afterSmall = RunJob(held, small, q, 0.1);
                var offFirst = RunJob(off, a, q, 0.0);
                var offSmall = RunJob(off, small, q, 0.1);
                for (int i = 0; i < 27; i++)
                {
                    Assert.AreEqual(first.UnityShWorld[i], afterSmall.UnityShWorld[i], "held natively: sh " + i);
                    Assert.AreEqual(first.UnityShWorld[i], offFirst.UnityShWorld[i], 1e-6f * (1 + Math.Abs(first.UnityShWorld[i])), "same first estimate " + i);
                }
                Assert.AreEqual(first.LightColor[0], afterSmall.LightColor[0], "the main light is extracted from the held SH");
                Assert.Greater(Math.Abs(offSmall.UnityShWorld[0] - offFirst.UnityShWorld[0]), 1e-4f, "without hysteresis the small change passes");
                var afterLarge = RunJob(held, large, q, 0.2);
                Assert.Less(afterLarge.UnityShWorld[0], 0.5f * first.UnityShWorld[0], "a large change is followed");
            }
        }

        [Test]
        public void OptionsWithOtherWorldProbeOrHysteresisAreAnotherConfig()
        {
            var o = new EstimatorOptions();
            Assert.IsTrue(o.WorldProbe, "world probe on by default, as in envlight_config_default");
            Assert.AreEqual(0f, o.HysteresisEnter);
            Assert.AreEqual(0f, o.HysteresisExit);
            Assert.IsTrue(o.SameConfig(o.Clone()));
            var p = o.Clone(); p.WorldProbe = false; Assert.IsFalse(o.SameConfig(p), "WorldProbe");
            p = o.Clone(); p.HysteresisEnter = 0.04f; Assert.IsFalse(o.SameConfig(p), "HysteresisEnter");
            p = o.Clone(); p.HysteresisExit = 0.01f; Assert.IsFalse(o.SameConfig(p), "HysteresisExit");
        }

        [Test]
        public void WorldProbeOptionReachesTheNativeConfig()
        {
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 250, 240 }, new byte[] { 50, 50, 50 });
            using (var probe = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical }))
            using (var alone = NewClassical())
            {
                var a = RunJob(probe, px, TestUtil.AngleAxis(0f, 0, 1, 0), 0.0);
                var b = RunJob(probe, px, TestUtil.AngleAxis(60f, 0, 1, 0), 0.1);
                Assert.AreEqual(1L, a.FramesFused);
                Assert.AreEqual(2L, b.FramesFused);
                Assert.IsTrue(a.Coverage > 0f && a.Coverage < 1f, "coverage " + a.Coverage);
                Assert.Greater(b.Coverage.Value, a.Coverage.Value, "turning the camera shows more of the sphere");
                Assert.IsTrue(ShPacking.IsFinite(b.UnityShWorld));
                var c = RunJob(alone, px, TestUtil.AngleAxis(60f, 0, 1, 0), 0.1);
                Assert.IsNull(c.Coverage, "world probe off: not estimated");
                Assert.IsNull(c.FramesFused);
                var raw = NativeEstimator.Estimate(alone, px, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, TestUtil.AngleAxis(60f, 0, 1, 0), 0.2);
                Assert.AreEqual(0f, raw.Coverage);
                Assert.AreEqual(0u, raw.FramesFused);
            }
        }

        /// <summary>IEEE half float bits to float (the cube map's texels).</summary>
        static float Half(byte[] b, int offset)
        {
            int h = b[offset] | (b[offset + 1] << 8);
            int sign = (h >> 15) != 0 ? -1 : 1, exp = (h >> 10) & 31, man = h & 1023;
            if (exp == 0) return sign * man * (float)Math.Pow(2, -24);
            if (exp == 31) return man == 0 ? sign * float.PositiveInfinity : float.NaN;
            return sign * (1f + man / 1024f) * (float)Math.Pow(2, exp - 15);
        }

        [Test]
        public void ReflectionsReadTheWorldProbeAfterItsFirstOrientedFrame()
        {
            // The top half of the frame bright, the bottom dark, seen looking ahead (+z): brighter a little above
            // the horizon than a little below it, in the radiance and in the cube map's +Z face (CubemapFace 4),
            // whose first rows are its top (Unity's orientation).
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 250, 240 }, new byte[] { 40, 40, 40 });
            var dirs = new float[] { 0, 0.3f, 1, 0, -0.3f, 1, 0, 0.2f, 2 };
            var rgb = new float[9];
            int bytes = Native.CubemapSize(16, 0, EnvLightCubemapFormat.Rgba16F);
            Assert.AreEqual(8 * 6 * (256 + 64 + 16 + 4 + 1), bytes, "16, 8, 4, 2, 1 a face, 8 bytes a texel");
            Assert.AreEqual(2 * 262128, Native.CubemapSize(64, 7, EnvLightCubemapFormat.Rgba32F));
            Assert.AreEqual(5, Native.FullMipChain(16));
            var cube = new byte[bytes];
            using (var h = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical }))
            {
                Assert.IsFalse(h.TryRadiance(dirs, 3, rgb), "no oriented frame yet: ENVLIGHT_ERR_NO_PROBE");
                Assert.IsFalse(h.TryCubemap(16, 0, EnvLightCubemapFormat.Rgba16F, cube));
                var o = NativeEstimator.Process(h, new FrameJob
                {
                    Pixels = px, Width = W, Height = H, Origin = FrameOrigin.TopLeft, Qw = 1f, Timestamp = 0.0, CubemapFaceSize = 16,
                });
                Assert.IsTrue(o.HasCubemap && o.CubemapFaceSize == 16 && o.CubemapMipCount == 5 && o.Cubemap.Length == bytes);
                Assert.IsTrue(h.TryRadiance(dirs, 3, rgb));
                foreach (var v in rgb) Assert.IsTrue(v >= 0f && !float.IsNaN(v) && !float.IsInfinity(v), "radiance " + v);
                Assert.Greater(rgb[1], 2f * rgb[4], "above the horizon is brighter than below");
                // Rows 4-5 (17-24 degrees above the horizon) and 10-11 (as far below): both inside the frame's
                // +-30 degrees of view, so both are the frame's pixels, not the prior that fills the face's edges.
                float top = 0f, bottom = 0f;
                for (int t = 0; t < 2 * 16; t++)
                {
                    top += Half(o.Cubemap, 8 * (Native.CubemapFaceOffset(16, 0, 4) + 4 * 16 + t) + 2);
                    bottom += Half(o.Cubemap, 8 * (Native.CubemapFaceOffset(16, 0, 4) + 10 * 16 + t) + 2);
                }
                Assert.Greater(top, 4f * bottom, "+Z face: its top rows come first");
                Assert.AreEqual(1f, Half(o.Cubemap, 8 * Native.CubemapFaceOffset(16, 3, 5) + 6), "alpha 1");
                var ex = Assert.Throws<EnvLightException>(() => h.TryCubemap(48, 0, EnvLightCubemapFormat.Rgba16F, cube));
                Assert.AreEqual(EnvLightStatus.InvalidSize, ex.Status);
                ex = Assert.Throws<EnvLightException>(() => h.TryCubemap(16, 0, EnvLightCubemapFormat.Rgba16F, new byte[bytes - 1]));
                Assert.AreEqual(EnvLightStatus.BufferTooSmall, ex.Status);
                ex = Assert.Throws<EnvLightException>(() => h.TryRadiance(new float[3], 1, rgb));
                Assert.AreEqual(EnvLightStatus.InvalidArgument, ex.Status, "a zero direction");
                h.ResetTemporalState();
                Assert.IsFalse(h.TryRadiance(dirs, 3, rgb), "after a reset");
            }
            using (var alone = NewClassical())
            {
                RunJob(alone, px, TestUtil.AngleAxis(0f, 0, 1, 0), 0.0);
                Assert.IsFalse(alone.TryRadiance(dirs, 3, rgb), "world probe off: ENVLIGHT_ERR_NO_PROBE");
                var o = NativeEstimator.Process(alone, new FrameJob { Pixels = px, Width = W, Height = H, Qw = 1f, CubemapFaceSize = 16 });
                Assert.IsFalse(o.HasCubemap, "nothing to write without the world probe");
            }
        }

        [Test]
        public void FrameExposureReachesTheNativeFrame()
        {
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 255, 255 }, new byte[] { 50, 50, 50 });
            var q = TestUtil.AngleAxis(0f, 0, 1, 0);
            using (var h = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical }))
            {
                // Negative exposure is rejected by envlight_estimate, so the field is the one the library reads.
                var ex = Assert.Throws<EnvLightException>(() => RunJob(h, px, q, 0.0, -1f));
                Assert.AreEqual(EnvLightStatus.InvalidArgument, ex.Status);
                StringAssert.Contains("exposure", ex.NativeMessage);
                Assert.IsTrue(RunJob(h, px, q, 0.1, 0.008f).Succeeded, "a known exposure");
                Assert.IsTrue(RunJob(h, px, q, 0.2, 0f).Succeeded, "0 = unknown");
            }
        }

        [Test]
        public void CreateAndFreeManyTimes()
        {
            for (int i = 0; i < 20; i++)
            {
                using (var h = NewClassical())
                {
                    Assert.IsFalse(h.IsInvalid);
                    Assert.IsTrue(h.CreationStatus == EnvLightStatus.Ok || h.CreationStatus == EnvLightStatus.OkFallback);
                }
            }
        }

        [Test]
        public void InvalidConfigThrowsWithMessage()
        {
            var ex = Assert.Throws<EnvLightException>(() => EstimatorHandle.Create(new EstimatorOptions { IntraOpThreads = 0 }));
            Assert.AreEqual(EnvLightStatus.InvalidArgument, ex.Status);
            Assert.IsFalse(string.IsNullOrEmpty(ex.NativeMessage));
        }

        [Test]
        public void ThreadCountOutsideTheBoundIsRejectedBeforeTheNativeCall()
        {
            var sw = System.Diagnostics.Stopwatch.StartNew();
            foreach (uint n in new uint[] { 0, EstimatorOptions.MaxIntraOpThreads + 1, 100000, uint.MaxValue })
            {
                var ex = Assert.Throws<EnvLightException>(() => EstimatorHandle.Create(
                    new EstimatorOptions { Method = EnvLightMethod.Cnn, IntraOpThreads = n, FallbackToClassical = false }));
                Assert.AreEqual(EnvLightStatus.InvalidArgument, ex.Status, n.ToString());
                Assert.AreEqual("EstimatorHandle.Create", ex.Function, "the managed check, not ONNX Runtime, refused " + n);
                StringAssert.Contains(n.ToString(), ex.NativeMessage);
            }
            Assert.Less(sw.Elapsed.TotalSeconds, 1.0, "rejected promptly");
        }

        [Test]
        public void ManagedThreadBoundIsTheLibrarysAndTheHeaders()
        {
            uint max = EstimatorOptions.MaxIntraOpThreads;
            using (var h = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical, IntraOpThreads = max }))
                Assert.IsFalse(h.IsInvalid);
            // The raw native call, past the managed check: the library's own bound is the same number.
            foreach (uint n in new[] { max, max + 1 })
            {
                var cfg = envlight_config.Sized();
                Native.Check(Native.envlight_config_default(ref cfg), "envlight_config_default");
                cfg.method = (uint)EnvLightMethod.Classical;
                cfg.intra_op_threads = n;
                EstimatorHandle h;
                int status = Native.envlight_estimator_new(ref cfg, out h);
                using (h)
                    Assert.AreEqual(n == max ? (int)EnvLightStatus.Ok : (int)EnvLightStatus.InvalidArgument, status, "native, threads " + n);
            }
            var header = Environment.GetEnvironmentVariable("ENVLIGHT_HEADER");
            if (!string.IsNullOrEmpty(header))
            {
                var m = System.Text.RegularExpressions.Regex.Match(System.IO.File.ReadAllText(header), @"intra-op threads, 1\.\.=(\d+)");
                Assert.IsTrue(m.Success, "the header documents the thread bound");
                Assert.AreEqual(max.ToString(), m.Groups[1].Value, "header bound");
            }
        }

        [Test]
        public void BrightCeilingGivesLightFromAbove()
        {
            // Top half white, bottom half dark grey, top row first: the SH's y (index 1) term must be
            // positive and the dominant light must point up (+y in Unity axes).
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 255, 255 }, new byte[] { 30, 30, 30 });
            using (var h = NewClassical())
            {
                var e = NativeEstimator.Estimate(h, px, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN);
                for (int c = 0; c < 3; c++)
                {
                    Assert.Greater(e.ShCamera[c * 9 + 0], 0f);
                    Assert.Greater(e.ShCamera[c * 9 + 1], 0f, "light from above: positive y coefficient");
                }
                Assert.Greater(e.LightDirection[1], 0f, "dominant light points up");
                Assert.IsTrue(ShPacking.IsFinite(e.ShCamera) && ShPacking.IsFinite(e.AmbientWorld));
            }
        }

        [Test]
        public void BottomLeftOriginIsTheSameImageWithRowsReversed()
        {
            var topFirst = TestUtil.TwoToneFrame(W, H, H / 3, new byte[] { 250, 200, 120 }, new byte[] { 20, 40, 60 });
            var bottomFirst = TestUtil.FlipRows(topFirst, W, H);
            using (var h = NewClassical())
            {
                var a = NativeEstimator.Estimate(h, topFirst, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN);
                var b = NativeEstimator.Estimate(h, bottomFirst, W, H, EnvLightOrigin.BottomLeft, EnvLightEncoding.Srgb, null, double.NaN);
                for (int i = 0; i < 27; i++) Assert.AreEqual(a.ShCamera[i], b.ShCamera[i], 1e-5f * (1 + Math.Abs(a.ShCamera[i])));
                // ...and NOT the same as misreading the bottom-first buffer as top-first.
                var wrong = NativeEstimator.Estimate(h, bottomFirst, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN);
                Assert.Less(wrong.ShCamera[1] * a.ShCamera[1], 0f, "flipping the rows flips the sign of the y term");
            }
        }

        [Test]
        public void ProcessHandsTheCaptureOrientationToTheLibrary()
        {
            // World space has one owner: envlight_estimate, given the orientation. The worker's output must be
            // exactly the native world-space result in Unity form, and that result must be the camera-space
            // estimate rotated by the orientation (envlight_sh_rotate), with the light direction rotated too.
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 240, 200 }, new byte[] { 40, 40, 50 });
            var q = TestUtil.Multiply(TestUtil.AngleAxis(35f, 0, 1, 0), TestUtil.AngleAxis(-20f, 1, 0, 0));
            using (var h = NewClassical())
            {
                var job = new FrameJob { Pixels = px, Width = W, Height = H, Origin = FrameOrigin.TopLeft, Qx = q[0], Qy = q[1], Qz = q[2], Qw = q[3], Timestamp = double.NaN };
                var viaWorker = NativeEstimator.Process(h, job);
                var direct = NativeEstimator.Estimate(h, px, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, q, double.NaN);
                var camera = NativeEstimator.Estimate(h, px, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN);
                var expectedWorld = Native.ShRotate(camera.ShCamera, q);
                var directUnity = Native.ShToUnity(direct.ShWorld);
                for (int i = 0; i < 27; i++)
                {
                    Assert.AreEqual(directUnity[i], viaWorker.UnityShWorld[i], 1e-6f * (1 + Math.Abs(directUnity[i])), "sh " + i);
                    Assert.AreEqual(expectedWorld[i], direct.ShWorld[i], 1e-4f * (1 + Math.Abs(expectedWorld[i])), "world = rotate(camera) " + i);
                }
                var expectedDir = TestUtil.Rotate(q, camera.LightDirection);
                for (int i = 0; i < 3; i++)
                {
                    Assert.AreEqual(expectedDir[i], viaWorker.LightDirectionWorld[i], 2e-3f, "direction " + i);
                    Assert.AreEqual(direct.LightColor[i], viaWorker.LightColor[i], 1e-6f * (1 + Math.Abs(direct.LightColor[i])), "colour " + i);
                }
                Assert.Greater(Math.Abs(viaWorker.UnityShWorld[3] - Native.ShToUnity(camera.ShCamera)[3]), 1e-3f, "the rotation changed the SH");
            }
        }

        [Test]
        public void ProcessPassesTheTimestampSoTheLibrarySmoothsInWorldSpace()
        {
            // Native half-life 0.5 s: a frame turning black is half absorbed after one half-life, in world
            // space (the orientation is given), and the same frame at a new time is a fixed point.
            var bright = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 255, 255 }, new byte[] { 60, 60, 60 });
            var black = new byte[W * H * 4];
            var q = TestUtil.AngleAxis(30f, 0, 1, 0);
            using (var h = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical, SmoothingHalfLifeSeconds = 0.5f, WorldProbe = false }))
            {
                Func<byte[], double, EstimationOutput> run = (px, t) => NativeEstimator.Process(h, new FrameJob
                {
                    Pixels = px, Width = W, Height = H, Origin = FrameOrigin.TopLeft, Qx = q[0], Qy = q[1], Qz = q[2], Qw = q[3], Timestamp = t,
                });
                var first = run(bright, 0.0);
                var again = run(bright, 0.1);
                for (int i = 0; i < 27; i++) Assert.AreEqual(first.UnityShWorld[i], again.UnityShWorld[i], 1e-5f);
                var half = run(black, 0.6);
                Assert.AreEqual(0.5f * first.UnityShWorld[0], half.UnityShWorld[0], 1e-4f, "half-life counted on the capture timestamps");
                var raw = run(black, double.NaN);
                Assert.AreEqual(0f, raw.UnityShWorld[0], 1e-6f, "NaN timestamp: raw estimate, no smoothing step");
            }
        }

        [Test]
        public void EstimateIntoAllocatesNothing()
        {
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 255, 255 }, new byte[] { 30, 30, 30 });
            var q = TestUtil.AngleAxis(10f, 0, 1, 0);
            using (var h = NewClassical())
            {
                var job = new FrameJob { Pixels = px, Width = W, Height = H, Origin = FrameOrigin.TopLeft, Qx = q[0], Qy = q[1], Qz = q[2], Qw = q[3], Timestamp = 1 };
                var output = new EstimationOutput();
                var scratch = new NativeEstimate();
                var orientation = new float[4];
                for (int i = 0; i < 3; i++) NativeEstimator.Process(h, job, output, scratch, orientation);   // JIT, marshalling stubs
                long before = GC.GetAllocatedBytesForCurrentThread();
                for (int i = 0; i < 20; i++) { job.Timestamp = 2 + i; NativeEstimator.Process(h, job, output, scratch, orientation); }
                Assert.AreEqual(0, GC.GetAllocatedBytesForCurrentThread() - before, "managed bytes allocated by 20 estimates");
            }
        }

        [Test]
        public void BadFramesReportStatusesNotCrashes()
        {
            using (var h = NewClassical())
            {
                var tiny = new byte[8 * 8 * 4];
                var ex = Assert.Throws<EnvLightException>(() => NativeEstimator.Estimate(h, tiny, 8, 8, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN));
                Assert.AreEqual(EnvLightStatus.InvalidSize, ex.Status);
                var shortBuf = new byte[W * H * 4 - 1];
                var ex2 = Assert.Throws<EnvLightException>(() => NativeEstimator.Estimate(h, shortBuf, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN));
                Assert.AreEqual(EnvLightStatus.BufferTooSmall, ex2.Status);
                var ex3 = Assert.Throws<EnvLightException>(() => NativeEstimator.Estimate(h, new byte[W * H * 4], W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, new float[] { 0, 0, 0, 0 }, double.NaN));
                Assert.AreEqual(EnvLightStatus.InvalidArgument, ex3.Status);
            }
        }

        [Test]
        public void OneShotEstimateShReturnsFinitePositiveLighting()
        {
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 200, 200, 200 }, new byte[] { 60, 60, 60 });
            EnvLightStatus st;
            var sh = Native.EstimateSh(px, W, H, out st);
            Assert.IsTrue(st == EnvLightStatus.Ok || st == EnvLightStatus.OkFallback);
            Assert.IsTrue(ShPacking.IsFinite(sh));
            for (int c = 0; c < 3; c++) Assert.Greater(sh[c * 9], 0f);
        }
    }
}

namespace EnvLight.Tests
{
    /// <summary>
    /// The CNN path through ONNX Runtime, with the analytic fixture model (sh[c*9+0] = mean of the
    /// frame's sRGB/255 values, docs/DESIGN.md). run.sh sets ENVLIGHT_TEST_MODEL to
    /// tests/fixtures/mean_color.onnx; ONNX Runtime is found next to libenvlight.so, as in the
    /// package's Plugins folder. Ignored when the variable is not set (e.g. inside Unity).
    /// </summary>
    [TestFixture]
    public class NativeCnnTests
    {
        [Test]
        public void FixtureModelRunsThroughOnnxRuntimeWithoutFallback()
        {
            var model = TestUtil.EnvOrIgnore("ENVLIGHT_TEST_MODEL");
            using (var h = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Cnn, ModelPath = model, FallbackToClassical = false }))
            {
                Assert.AreEqual(EnvLightStatus.Ok, h.CreationStatus);
                Assert.IsFalse(h.UsesFallback);
                var px = TestUtil.TwoToneFrame(64, 48, 48, new byte[] { 200, 100, 50 }, new byte[] { 0, 0, 0 });  // uniform colour
                var e = NativeEstimator.Estimate(h, px, 64, 48, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN);
                Assert.AreEqual(EnvLightStatus.Ok, e.Status);
                Assert.IsFalse(e.UsedFallback);
                Assert.AreEqual(200f / 255f, e.ShCamera[0], 2e-3f);
                Assert.AreEqual(100f / 255f, e.ShCamera[9], 2e-3f);
                Assert.AreEqual(50f / 255f, e.ShCamera[18], 2e-3f);
            }
        }

        [Test]
        public void MissingModelFileFailsWithAMessageWhenFallbackIsOff()
        {
            var ex = Assert.Throws<EnvLightException>(() => EstimatorHandle.Create(new EstimatorOptions
            {
                Method = EnvLightMethod.Cnn, ModelPath = "/nonexistent/dir/model-\u00e9.onnx", FallbackToClassical = false,
            }));
            Assert.IsTrue(ex.Status == EnvLightStatus.Io || ex.Status == EnvLightStatus.ModelInvalid || ex.Status == EnvLightStatus.RuntimeNotFound, ex.Status.ToString());
            Assert.IsFalse(string.IsNullOrEmpty(ex.NativeMessage));
        }

        [Test]
        public void MissingModelFileFallsBackToClassicalWhenAllowed()
        {
            using (var h = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Cnn, ModelPath = "/nonexistent/model.onnx", FallbackToClassical = true }))
            {
                Assert.AreEqual(EnvLightStatus.OkFallback, h.CreationStatus);
                Assert.IsTrue(h.UsesFallback);
                var px = TestUtil.TwoToneFrame(64, 48, 24, new byte[] { 255, 255, 255 }, new byte[] { 10, 10, 10 });
                var e = NativeEstimator.Estimate(h, px, 64, 48, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN);
                Assert.IsTrue(e.Status == EnvLightStatus.OkFallback || e.UsedFallback);
            }
        }
    }
}
