// GpuFrameDownscaler against the stand-in GPU (bilinear blits with Unity's sRGB rules per colour space
// and format, the downscale shader as its C# model LinearDownsampleModel).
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

        static Receiver Downscale(Texture t, int maxSide = 256, bool flipH = false, Rect? uv = null, GpuFrameDownscaler d = null)
        {
            d = d ?? new GpuFrameDownscaler();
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

        /// <summary>A 3x3-pixel white lamp at (x, y) (top-left origin) in a black 1280x720 frame.</summary>
        static byte[] Lamp(int x0, int y0)
        {
            var px = Uniform(1280, 720, 0);
            for (int y = y0; y < y0 + 3; y++) for (int x = x0; x < x0 + 3; x++) { int o = (y * 1280 + x) * 4; px[o] = px[o + 1] = px[o + 2] = 255; }
            return px;
        }

        /// <summary>The linear light of the red channel of a readback of sRGB bytes, in units of one readback pixel.</summary>
        static double LinearEnergy(byte[] rgba)
        {
            double e = 0;
            for (int i = 0; i < rgba.Length; i += 4) e += Mathf.GammaToLinearSpace(rgba[i] / 255f);
            return e;
        }

        [TestCase(ColorSpace.Linear, false)]
        [TestCase(ColorSpace.Linear, true)]
        [TestCase(ColorSpace.Gamma, false)]
        [TestCase(ColorSpace.Gamma, true)]
        public void ASmallLampKeepsItsLinearEnergyWhereverItSits(ColorSpace space, bool unormSource)
        {
            // The finding: box-averaging sRGB bytes (UNorm sources such as WebCamTexture, and every source in a
            // Gamma-space project) kept 0.18..0.28x of a 3x3 lamp's light, depending on its sub-pixel position. In
            // linear light the 1280x720 -> 256x144 readback must hold 9 source pixels / 25 per readback pixel.
            StubControl.colorSpace = space;
            LinearDownsampleModel.Install();
            double min = double.MaxValue, max = 0;
            for (int shift = 0; shift < 10; shift++)
            {
                var t = StubScene.Texture(Lamp(600 + shift, 300 + shift / 2), 1280, 720, linearFormat: unormSource);
                Assert.AreEqual(unormSource ? GraphicsFormat.R8G8B8A8_UNorm : GraphicsFormat.R8G8B8A8_SRGB, t.graphicsFormat);
                var r = Downscale(t);
                Assert.AreEqual(256, r.Width); Assert.AreEqual(144, r.Height);
                double ratio = LinearEnergy(r.Data) / (9.0 / 25.0);
                min = Math.Min(min, ratio); max = Math.Max(max, ratio);
            }
            Console.WriteLine("lamp energy in linear light ({0}, {1} source): {2:F3}..{3:F3} of the true value", space, unormSource ? "UNorm" : "sRGB", min, max);
            Assert.Greater(min, 0.97, "within a few % of the lamp's light");
            Assert.Less(max, 1.03, "within a few % of the lamp's light");
            Assert.Less(max - min, 0.03, "stable as the lamp moves by sub-pixel steps of the readback (no main-light flicker)");
        }

        [Test]
        public void TheModelSeesTheOldLossAveragingEncodedBytes()
        {
            // Control: the same lamp through plain bilinear blits of the encoded bytes (the old chain, here in a Gamma
            // project) loses most of its light in this model, so the test above would catch the old behaviour.
            StubControl.colorSpace = ColorSpace.Gamma;
            var t = StubScene.Texture(Lamp(601, 300), 1280, 720);
            var chain = DownscalePlan.Chain(1280, 720, new BlitSize(256, 144));
            Texture current = t;
            foreach (var step in chain)
            {
                var next = RenderTexture.GetTemporary(new RenderTextureDescriptor(step.Width, step.Height, RenderTextureFormat.ARGB32, 0));
                Graphics.Blit(current, next);
                current = next;
            }
            double ratio = LinearEnergy(StubControl.TexelsBottomUp(current)) / (9.0 / 25.0);
            Console.WriteLine("lamp energy averaging sRGB bytes: {0:F3} of the true value", ratio);
            Assert.Less(ratio, 0.5);
        }

        [TestCase(ColorSpace.Linear)]
        [TestCase(ColorSpace.Gamma)]
        public void UniformColoursReadBackAsTheCamerasBytes(ColorSpace space)
        {
            // Linear-light averaging must not change a flat colour: decode + average + encode gives the bytes back,
            // whether the source's format is sRGB (decoded by the sampler in Linear space) or UNorm (by the shader).
            StubControl.colorSpace = space;
            LinearDownsampleModel.Install();
            foreach (bool unorm in new[] { false, true })
            {
                var r = Downscale(StubScene.Texture(Uniform(640, 480, 128), 640, 480, linearFormat: unorm));
                Assert.AreEqual(128, r.Data[0], 1, (unorm ? "UNorm" : "sRGB") + " source in " + space);
                Assert.AreEqual(128, r.Data[r.Data.Length / 2], 1);
            }
        }

        [Test]
        public void ReadbackKeepsTheSourceAspectAndReleasesItsRenderTextures()
        {
            LinearDownsampleModel.Install();
            var t = StubScene.Texture(Uniform(1280, 720, 90), 1280, 720);
            var r = Downscale(t);
            Assert.AreEqual(256, r.Width);
            Assert.AreEqual(144, r.Height, "16:9 stays 16:9 (the old downscaler read back 256x192)");
            Assert.AreEqual(3, StubControl.blits, "1280x720 -(exact box, decode)-> 1024x576 -> 512x288 -(encode)-> 256x144");
            Assert.AreEqual(0, StubControl.liveTemporaryRenderTextures);
            Assert.AreEqual(3, r.Context.tag, "the caller's context comes back with the pixels");
            Assert.AreEqual(1.5, r.Context.timestamp);
            var small = Downscale(StubScene.Texture(Uniform(200, 150, 90), 200, 150));
            Assert.AreEqual(200, small.Width, "a region smaller than the readback is not upscaled");
            Assert.AreEqual(90, small.Data[0], 1, "and its single first pass is copied through the encode pass");
        }

        [Test]
        public void WithoutTheShaderFramesAreReadBackUnresampledForTheNativeFilter()
        {
            // No linear-light shader: no GPU average of encoded bytes; the region comes back at full size with its bytes.
            StubControl.resources.Clear();
            foreach (var space in new[] { ColorSpace.Linear, ColorSpace.Gamma })
                foreach (bool unorm in new[] { false, true })
                {
                    StubControl.colorSpace = space;
                    var px = Lamp(601, 300);
                    var d = new GpuFrameDownscaler();
                    var r = Downscale(StubScene.Texture(px, 1280, 720, linearFormat: unorm), 256, d: d);
                    Assert.AreEqual(1280, r.Width); Assert.AreEqual(720, r.Height);
                    StringAssert.Contains("not in the build", d.fallbackReason);
                    int o = ((720 - 1 - 301) * 1280 + 602) * 4;         // bottom row first
                    Assert.AreEqual(255, r.Data[o], 1, "the lamp's bytes survive (" + space + ", " + (unorm ? "UNorm" : "sRGB") + ")");
                    Assert.AreEqual(0, r.Data[o + 8], "and its black surround");
                }
            StubControl.colorSpace = ColorSpace.Linear;
            LinearDownsampleModel.Install(supported: false);
            var unsupported = new GpuFrameDownscaler();
            Assert.AreEqual(1280, Downscale(StubScene.Texture(Lamp(0, 0), 1280, 720), 256, d: unsupported).Width);
            StringAssert.Contains("not supported", unsupported.fallbackReason);
            LinearDownsampleModel.Install();
            StubControl.supportsHalfRenderTextures = false;
            var noHalf = new GpuFrameDownscaler();
            Assert.AreEqual(1280, Downscale(StubScene.Texture(Lamp(0, 0), 1280, 720), 256, d: noHalf).Width);
            StringAssert.Contains("half-float", noHalf.fallbackReason);
            Assert.AreEqual(0, StubControl.liveTemporaryRenderTextures);
        }

        [Test]
        public void TheManagerSaysOnceWhenItCannotDownscaleInLinearLight()
        {
            StubControl.resources.Clear();               // the shader is not in this "build"
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(320, 240, 80), 320, 240));
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Warning, "read back at full size"));
        }

        [Test]
        public void AMirroredSourceIsMirroredBackAndCropsKeepTheirAspect()
        {
            LinearDownsampleModel.Install();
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
