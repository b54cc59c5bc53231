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
        public void VersionAndStatusNamesComeFromTheLibrary()
        {
            Assert.IsFalse(string.IsNullOrEmpty(Native.Version));
            Assert.AreEqual("ENVLIGHT_OK", Native.StatusName(0));
            Assert.AreEqual("ENVLIGHT_ERR_INVALID_SIZE", Native.StatusName(-3));
            // Every managed enum value has the matching C name.
            foreach (EnvLightStatus s in Enum.GetValues(typeof(EnvLightStatus)))
                Assert.AreNotEqual("ENVLIGHT_UNKNOWN_STATUS", Native.StatusName((int)s), s.ToString());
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
            // with q*n computed the way UnityEngine.Quaternion * Vector3 does (QuaternionMath).
            var rng = new Random(6);
            for (int s = 0; s < 10; s++)
            {
                var sh = TestUtil.RandomSh(rng);
                var q = TestUtil.RandomQuaternion(rng);
                var rotated = Native.ShRotate(sh, q);
                for (int t = 0; t < 10; t++)
                {
                    var n = TestUtil.RandomUnitVector(rng);
                    var qn = new float[3];
                    QuaternionMath.Rotate(q, n, qn);
                    var a = Native.ShIrradiance(sh, n);
                    var b = Native.ShIrradiance(rotated, qn);
                    for (int c = 0; c < 3; c++) Assert.AreEqual(a[c], b[c], 1e-4f * (1 + Math.Abs(a[c])));
                }
            }
        }

        [Test]
        public void AngleAxisMatchesUnityConvention()
        {
            // Unity: Quaternion.AngleAxis(90, Vector3.up) * Vector3.forward == Vector3.right.
            var q = QuaternionMath.AngleAxis(90f, 0, 1, 0);
            var v = new float[3];
            QuaternionMath.Rotate(q, new float[] { 0, 0, 1 }, v);
            Assert.AreEqual(1f, v[0], 1e-6f); Assert.AreEqual(0f, v[1], 1e-6f); Assert.AreEqual(0f, v[2], 1e-6f);
        }
    }

    [TestFixture]
    public class NativeEstimatorTests
    {
        const int W = 64, H = 48;

        static EstimatorHandle NewClassical()
        {
            return EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical, HorizontalFovDegrees = 75f });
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
        public void ProcessRotatesToWorldLikeTheNativeOrientation()
        {
            // The worker path (camera-space estimate, envlight_sh_rotate, envlight_sh_to_unity, C# rotation of the
            // light direction) must agree with envlight_estimate given the orientation directly.
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 240, 200 }, new byte[] { 40, 40, 50 });
            var q = QuaternionMath.Multiply(QuaternionMath.AngleAxis(35f, 0, 1, 0), QuaternionMath.AngleAxis(-20f, 1, 0, 0));
            using (var h = NewClassical())
            {
                var job = new FrameJob { Pixels = px, Width = W, Height = H, Origin = FrameOrigin.TopLeft, Qx = q[0], Qy = q[1], Qz = q[2], Qw = q[3], Timestamp = 1.5 };
                var viaWorker = NativeEstimator.Process(h, job);
                var direct = NativeEstimator.Estimate(h, px, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, q, double.NaN);
                var directUnity = Native.ShToUnity(direct.ShWorld);
                var directAmbient = Native.ShToUnity(direct.AmbientWorld);
                for (int i = 0; i < 27; i++)
                {
                    Assert.AreEqual(directUnity[i], viaWorker.UnityShWorld[i], 1e-4f * (1 + Math.Abs(directUnity[i])), "sh " + i);
                    Assert.AreEqual(directAmbient[i], viaWorker.UnityAmbientWorld[i], 1e-3f * (1 + Math.Abs(directAmbient[i])), "ambient " + i);
                }
                for (int i = 0; i < 3; i++)
                {
                    Assert.AreEqual(direct.LightDirection[i], viaWorker.LightDirectionWorld[i], 1e-3f, "direction " + i);
                    Assert.AreEqual(direct.LightColor[i], viaWorker.LightColor[i], 1e-3f * (1 + Math.Abs(direct.LightColor[i])), "colour " + i);
                }
            }
        }

        [Test]
        public void ImageRotationIsFoldedIntoTheCaptureOrientation()
        {
            // A frame that must be turned 90 degrees clockwise to be upright (portrait phone, landscape
            // sensor) shows the ceiling on its LEFT. With ImageToWorld(identity, 90) the light must come
            // from world +y; without the rotation it would come from -x.
            var px = new byte[W * H * 4];
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++)
                {
                    byte v = (byte)(x < W / 2 ? 255 : 25);
                    int o = (y * W + x) * 4; px[o] = v; px[o + 1] = v; px[o + 2] = v; px[o + 3] = 255;
                }
            var q = QuaternionMath.ImageToWorld(new float[] { 0, 0, 0, 1 }, 90);
            using (var h = NewClassical())
            {
                var o = NativeEstimator.Process(h, new FrameJob { Pixels = px, Width = W, Height = H, Origin = FrameOrigin.TopLeft, Qx = q[0], Qy = q[1], Qz = q[2], Qw = q[3] });
                Assert.Greater(o.LightDirectionWorld[1], 0.5f, "light from above after the rotation");
                Assert.Greater(o.UnityShWorld[1], 0f, "positive y coefficient");
                var raw = NativeEstimator.Estimate(h, px, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, null, double.NaN);
                Assert.Less(raw.LightDirection[0], -0.5f, "camera space: light from the image's left (-x)");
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
            var model = Environment.GetEnvironmentVariable("ENVLIGHT_TEST_MODEL");
            if (string.IsNullOrEmpty(model)) Assert.Ignore("ENVLIGHT_TEST_MODEL not set");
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
