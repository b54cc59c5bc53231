// GpuFrameDownscaler against the stand-in GPU (bilinear blits with sRGB decode/encode in Linear).
using System;
using EnvLight;
using NUnit.Framework;
using Unity.Collections;
using UnityEngine;
using UnityEngine.Experimental.Rendering;

namespace EnvLight.StubTests
{
    [TestFixture]
    public class ImagePipelineTests : StubFixture
    {
        sealed class Receiver : IReadbackReceiver
        {
            public byte[] Data; public int Width, Height, Calls; public FrameContext Context;
            public void OnReadback(FrameContext context, bool success, NativeArray<byte> data, int width, int height, string error)
            {
                Calls++; Context = context; Width = width; Height = height;
                Data = new byte[width * height * 4];
                if (success) NativeArray<byte>.Copy(data, Data, Data.Length);
            }
        }

        static Receiver Downscale(Texture t, int maxSide = 256, bool flipH = false, Rect? uv = null)
        {
            var d = new GpuFrameDownscaler();
            var r = new Receiver();
            Assert.IsTrue(d.Request(t, uv ?? new Rect(0, 0, 1, 1), flipH, false, maxSide, new FrameContext { tag = 3, timestamp = 1.5 }, r));
            StubControl.CompleteReadbacks();
            Assert.AreEqual(1, r.Calls);
            return r;
        }

        static byte[] Uniform(int w, int h, byte v)
        {
            var px = new byte[w * h * 4];
            for (int i = 0; i < px.Length; i++) px[i] = (i & 3) == 3 ? (byte)255 : v;
            return px;
        }

        [Test]
        public void ALinearFormatSourceHoldingSrgbBytesIsNotEncodedTwice()
        {
            // A WebCamTexture / UNorm render texture holds the camera's sRGB bytes in a linear format. In a
            // Linear project an sRGB target would encode them again: 128 would read back as ~186.
            StubControl.colorSpace = ColorSpace.Linear;
            var linearFormat = StubScene.Texture(Uniform(640, 480, 128), 640, 480, linearFormat: true);
            Assert.AreEqual(GraphicsFormat.R8G8B8A8_UNorm, linearFormat.graphicsFormat);
            var r = Downscale(linearFormat);
            Assert.AreEqual(128, r.Data[0], 1, "bytes read back = the camera's sRGB bytes");
            var srgbFormat = StubScene.Texture(Uniform(640, 480, 128), 640, 480);
            r = Downscale(srgbFormat);
            Assert.AreEqual(128, r.Data[0], 1, "an sRGB source is decoded by sampling and re-encoded by an sRGB target");
            StubControl.colorSpace = ColorSpace.Gamma;
            r = Downscale(linearFormat);
            Assert.AreEqual(128, r.Data[0], 1, "Gamma projects convert nothing");
        }

        [Test]
        public void ReadbackKeepsTheSourceAspectAndReleasesItsRenderTextures()
        {
            var t = StubScene.Texture(Uniform(1280, 720, 90), 1280, 720);
            var r = Downscale(t);
            Assert.AreEqual(256, r.Width);
            Assert.AreEqual(144, r.Height, "16:9 stays 16:9 (the old downscaler read back 256x192)");
            Assert.AreEqual(3, StubControl.blits, "1280x720 -> 1024x576 -> 512x288 -> 256x144");
            Assert.AreEqual(0, StubControl.liveTemporaryRenderTextures);
            Assert.AreEqual(3, r.Context.tag, "the caller's context comes back with the pixels");
            Assert.AreEqual(1.5, r.Context.timestamp);
        }

        [Test]
        public void ASmallLampKeepsItsBrightnessAsItMoves()
        {
            // The main-light flicker: a 3x3 lamp drifting by one pixel must not appear and vanish in the readback.
            double min = double.MaxValue, max = 0;
            for (int shift = 0; shift < 8; shift++)
            {
                var px = Uniform(1280, 720, 0);
                for (int y = 300; y < 303; y++) for (int x = 600 + shift; x < 603 + shift; x++) { int o = (y * 1280 + x) * 4; px[o] = px[o + 1] = px[o + 2] = 255; }
                StubControl.colorSpace = ColorSpace.Gamma;    // measure the filter, not the sRGB curve
                var r = Downscale(StubScene.Texture(px, 1280, 720));
                double sum = 0;
                for (int i = 0; i < r.Data.Length; i += 4) sum += r.Data[i];
                min = Math.Min(min, sum); max = Math.Max(max, sum);
            }
            Console.WriteLine("lamp energy through GpuFrameDownscaler: {0:F0}..{1:F0}", min, max);
            Assert.Greater(min, 0, "never vanishes");
            Assert.Less(max / min, 1.3, "stable brightness (8-bit quantisation adds to the filter's +-8 %)");
        }

        [Test]
        public void AMirroredSourceIsMirroredBackAndCropsKeepTheirAspect()
        {
            var t = StubScene.Texture(StubScene.LampOnTheRight(400, 300), 400, 300);
            var r = Downscale(t, 200, flipH: true);
            Assert.Greater(r.Data[0], 200, "the lamp that was on the right is on the left after un-mirroring");
            Assert.Less(r.Data[(r.Width - 1) * 4], 60);
            var crop = Downscale(t, 64, false, new Rect(0.5f, 0.25f, 0.4f, 0.3f));
            Assert.AreEqual(64, crop.Width);
            Assert.AreEqual(36, crop.Height, "a 160x90-pixel region keeps 16:9");
        }
    }
}
