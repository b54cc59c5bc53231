// Frame sources: what each says about its frames, checked end to end with the native estimator.
using System;
using EnvLight;
using Meta.XR;
using NUnit.Framework;
using UnityEngine;
using UnityEngine.XR.ARFoundation;

namespace EnvLight.StubTests
{
    [TestFixture]
    public class FrameSourceTests : StubFixture
    {
        const int W = 128, H = 96;

        static float[] Xyzw(Quaternion q) { return new[] { q.x, q.y, q.z, q.w }; }

        /// <summary>World light direction for a synthetic top-down frame captured with this frame info (classical estimator).</summary>
        static float[] LightDirection(byte[] topDown, EnvLightFrameInfo info, Quaternion cameraRotation)
        {
            var q = CapturePose.ImageToWorld(info.cameraRotation ?? cameraRotation, info.rotationOffset, info.clockwiseRotationDegrees);
            var px = topDown;
            if (info.flipHorizontally)   // what the downscaler's mirror does to the pixels
            {
                px = (byte[])topDown.Clone();
                for (int y = 0; y < H; y++) for (int x = 0; x < W; x++) Buffer.BlockCopy(topDown, (y * W + x) * 4, px, (y * W + (W - 1 - x)) * 4, 4);
            }
            using (var h = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical }))
                return NativeEstimator.Estimate(h, px, W, H, EnvLightOrigin.TopLeft, EnvLightEncoding.Srgb, Xyzw(q), double.NaN).LightDirection;
        }

        [Test]
        public void AWebcamFacingTheUserPutsALampOnItsRightOnTheUsersLeft()
        {
            // The webcam looks back at the user: a lamp on the right of ITS image is on the user's left, which
            // is -x for the scene camera (identity, looking +z). The 180-degree turn about up says exactly that;
            // mirroring the image as well (the old behaviour) put the lamp on the right.
            var src = new GameObject("webcam").AddComponent<WebCamFrameSource>();
            src.facesUser = true;
            var info = src.FrameInfo(1.0, 0, false);
            Assert.IsFalse(info.flipHorizontally, "no mirroring on top of the rotation");
            Assert.IsTrue(info.rotationOffset.HasValue);
            var lamp = StubScene.LampOnTheRight(W, H);
            var d = LightDirection(lamp, info, Quaternion.identity);
            Assert.Less(d[0], -0.3f, "facing the user: the lamp is on the user's left (world -x), got " + d[0]);

            src.facesUser = false;
            var same = LightDirection(lamp, src.FrameInfo(1.0, 0, false), Quaternion.identity);
            Assert.Greater(same[0], 0.3f, "a webcam looking the same way as the scene camera: lamp on the right");
            Assert.AreEqual(-same[0], d[0], 1e-3f, "facing the user is that light turned 180 degrees about up: x and z flip, y stays");
            Assert.AreEqual(same[1], d[1], 1e-3f);
            Assert.AreEqual(-same[2], d[2], 1e-3f);

            src.facesUser = true;
            src.imageIsMirrored = true;                 // a device that delivers a selfie-style mirrored image
            d = LightDirection(lamp, src.FrameInfo(1.0, 0, false), Quaternion.identity);
            Assert.Greater(d[0], 0.3f, "a mirrored image is un-mirrored first: the lamp was really on the webcam's left");
        }

        [Test]
        public void TheImagesClockwiseRotationIsFoldedIntoTheCaptureOrientation()
        {
            // A frame that must be turned 90 degrees clockwise to be upright (portrait phone, landscape sensor)
            // shows the ceiling on its LEFT; with the rotation folded in the light comes from world +y.
            var px = new byte[W * H * 4];
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++)
                {
                    byte v = (byte)(x < W / 2 ? 255 : 25);
                    int o = (y * W + x) * 4; px[o] = v; px[o + 1] = v; px[o + 2] = v; px[o + 3] = 255;
                }
            var d = LightDirection(px, new EnvLightFrameInfo { clockwiseRotationDegrees = 90 }, Quaternion.identity);
            Assert.Greater(d[1], 0.5f, "light from above after the rotation");
            d = LightDirection(px, new EnvLightFrameInfo(), Quaternion.identity);
            Assert.Less(d[0], -0.5f, "without it: from the image's left (-x)");
        }

        [Test]
        public void QuestBlitsArePairedWithThePoseOfThePreviousImage()
        {
            var go = new GameObject("pca");
            var access = go.AddComponent<PassthroughCameraAccess>();
            var src = go.AddComponent<PassthroughCameraFrameSource>();
            src.cameraAccess = access;
            access.StubSetCamera(new PassthroughCameraAccess.CameraIntrinsics
            {
                FocalLength = new Vector2(870f, 870f), PrincipalPoint = new Vector2(640f, 480f), SensorResolution = new Vector2Int(1280, 1280),
            }, new Vector2Int(1280, 960));
            var tex = StubScene.Texture(StubScene.CeilingFrame(64, 48, 10), 64, 48);
            var t0 = new DateTime(2026, 1, 1, 0, 0, 0, DateTimeKind.Utc);
            var poseA = new Pose(new Vector3(0, 1.6f, 0), Quaternion.Euler(0, 0, 0));
            var poseB = new Pose(new Vector3(0.1f, 1.6f, 0), Quaternion.Euler(0, 30, 0));
            var sink = new CapturingSink();

            access.StubQueueImage(tex, t0, poseA);
            StubControl.Step();                                   // image A arrives (frame 1)
            Assert.IsFalse(src.TryAcquireFrame(sink), "in frame 1 a blit still reads the image before A");
            access.StubQueueImage(tex, t0.AddMilliseconds(33), poseB);
            StubControl.Step();                                   // image B arrives (frame 2); the blit reads A
            Assert.IsTrue(src.TryAcquireFrame(sink));
            var expectedA = (t0 - new DateTime(1970, 1, 1, 0, 0, 0, DateTimeKind.Utc)).TotalSeconds;
            Assert.AreEqual(expectedA, sink.LastInfo.timestamp, 1e-6, "the texture's own timestamp");
            Assert.IsTrue(sink.LastInfo.cameraRotation.Value == poseA.rotation, "A's pose, not the newest (B)");
            Assert.AreEqual(0f, sink.LastInfo.cameraPosition.Value.x, 1e-6f);
            Assert.IsFalse(src.TryAcquireFrame(sink), "A is not offered twice");
            StubControl.Step();
            Assert.IsTrue(src.TryAcquireFrame(sink));
            Assert.IsTrue(sink.LastInfo.cameraRotation.Value == poseB.rotation);
            Assert.IsTrue(sink.LastInfo.intrinsics.HasValue, "the passthrough camera's intrinsics are passed on");
        }

        [Test]
        public void QuestViewportIntrinsicsReproduceMruksWorldToViewportPoint()
        {
            // MRUK's WorldToViewportPoint (PassthroughCameraAccess.cs): sensor point = (x/z fx + cx, y/z fy + cy), then
            // the centred crop of the sensor with CurrentResolution's aspect maps to [0,1]^2.
            var f = new Vector2(880f, 875f); var c = new Vector2(630f, 655f);
            var sensor = new Vector2Int(1280, 1280); var current = new Vector2Int(1280, 960);
            var k = PassthroughCameraFrameSource.ViewportIntrinsics(f, c, sensor, current).ToPinhole();
            float sx = 1f, sy = 960f / 1280f;        // scale factors after MRUK's normalisation
            float cropX = 0f, cropY = 1280f * (1f - sy) * 0.5f, cropW = 1280f, cropH = 1280f * sy;
            var rng = new System.Random(4);
            for (int i = 0; i < 50; i++)
            {
                float x = (float)(rng.NextDouble() - 0.5), y = (float)(rng.NextDouble() - 0.5), z = 1f + (float)rng.NextDouble();
                float mu = (x / z * f.x + c.x - cropX) / cropW, mv = (y / z * f.y + c.y - cropY) / cropH;
                float u, v;
                Assert.IsTrue(k.Project(x, y, z, out u, out v));
                Assert.AreEqual(mu, u, 1e-5f); Assert.AreEqual(mv, v, 1e-5f);
            }
            Assert.AreEqual(1f, sx);
        }

        [Test]
        public void ChangingTheArCameraManagerMovesTheSubscription()
        {
            var a = new GameObject("a").AddComponent<ARCameraManager>();
            var b = new GameObject("b").AddComponent<ARCameraManager>();
            var src = new GameObject("src").AddComponent<ARFoundationFrameSource>();
            src.cameraManager = a;
            Assert.AreEqual(1, a.StubRaiseFrameReceived(new ARCameraFrameEventArgs { timestampNs = 5 }));
            src.cameraManager = b;                        // the finding: the setter did not re-subscribe
            Assert.AreEqual(0, a.StubRaiseFrameReceived(new ARCameraFrameEventArgs()), "unsubscribed from the old manager");
            Assert.AreEqual(1, b.StubRaiseFrameReceived(new ARCameraFrameEventArgs()), "subscribed to the new one");
            src.enabled = false;
            Assert.AreEqual(0, b.StubRaiseFrameReceived(new ARCameraFrameEventArgs()));
            src.enabled = true;
            Assert.AreEqual(1, b.StubRaiseFrameReceived(new ARCameraFrameEventArgs()), "and again after re-enabling, once");
        }

        [Test]
        public void ArExposureDurationIsPassedOnlyWhenAskedFor()
        {
            var cam = new GameObject("cam").AddComponent<ARCameraManager>();
            var src = new GameObject("src").AddComponent<ARFoundationFrameSource>();
            src.cameraManager = cam;
            cam.StubRaiseFrameReceived(new ARCameraFrameEventArgs { timestampNs = 5, exposureDuration = 1.0 / 120.0, exposureOffset = 0.5f });
            Assert.IsFalse(src.useExposureDuration, "off by default: AR Foundation reports no gain (ISO)");
            Assert.AreEqual(0f, src.frameExposure, "0 = unknown: the world probe measures exposure ratios itself");
            src.useExposureDuration = true;
            Assert.AreEqual(1f / 120f, src.frameExposure, 1e-9f, "the duration, the offset is not used");
            cam.StubRaiseFrameReceived(new ARCameraFrameEventArgs { timestampNs = 6 });
            Assert.AreEqual(0f, src.frameExposure, "a platform without the duration (ARCore) passes 0");
        }

        [Test]
        public void ArIntrinsicsAreConvertedFromTopLeftPixels()
        {
            var k = ARFoundationFrameSource.IntrinsicsFromTopLeft(new Vector2(500, 500), new Vector2(320, 100), new Vector2Int(640, 480));
            Assert.AreEqual(500f / 640f, k.fu, 1e-6f);
            Assert.AreEqual(0.5f, k.cu, 1e-6f);
            Assert.AreEqual(1f - 100f / 480f, k.cv, 1e-6f, "v grows upward");
        }
    }
}
