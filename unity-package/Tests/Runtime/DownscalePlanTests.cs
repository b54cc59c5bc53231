// The GPU downscale plan: aspect kept, sRGB flag from the source, and no aliasing of small lamps.
using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class DownscalePlanTests
    {
        [Test]
        public void ReadbackKeepsTheSourceAspect()
        {
            var s = DownscalePlan.ReadbackSize(1920, 1080, 256);
            Assert.AreEqual(256, s.Width); Assert.AreEqual(144, s.Height, "16:9 stays 16:9 (the old code read back 256x192)");
            s = DownscalePlan.ReadbackSize(1280, 960, 256);
            Assert.AreEqual(256, s.Width); Assert.AreEqual(192, s.Height);
            s = DownscalePlan.ReadbackSize(720, 1280, 256);
            Assert.AreEqual(144, s.Width); Assert.AreEqual(256, s.Height, "portrait");
            s = DownscalePlan.ReadbackSize(100, 60, 256);
            Assert.AreEqual(100, s.Width); Assert.AreEqual(60, s.Height, "never upscaled");
            s = DownscalePlan.ReadbackSize(4000, 100, 256);
            Assert.AreEqual(16, s.Height, "at least the native minimum of 16");
        }

        [Test]
        public void ChainHalvesUntilTheLastStepIsAtMostTwoX()
        {
            foreach (var src in new[] { new[] { 1920f, 1080f }, new[] { 1280f, 960f }, new[] { 300f, 200f }, new[] { 5000f, 3000f } })
            {
                var target = DownscalePlan.ReadbackSize(src[0], src[1], 256);
                var chain = DownscalePlan.Chain(src[0], src[1], target);
                Assert.AreEqual(target.Width, chain[chain.Length - 1].Width);
                Assert.AreEqual(target.Height, chain[chain.Length - 1].Height);
                float w = src[0], h = src[1];
                foreach (var step in chain)
                {
                    Assert.LessOrEqual(w / step.Width, 2.0001f, "x ratio per pass (" + src[0] + "x" + src[1] + ")");
                    Assert.LessOrEqual(h / step.Height, 2.0001f, "y ratio per pass");
                    w = step.Width; h = step.Height;
                }
            }
            Assert.AreEqual(1, DownscalePlan.Chain(256, 192, new BlitSize(256, 192)).Length);
            var c1080 = DownscalePlan.Chain(1920, 1080, new BlitSize(256, 144));
            Assert.AreEqual(3, c1080.Length, "1024x576 (1.875x), 512x288, 256x144");
            Assert.AreEqual(1024, c1080[0].Width); Assert.AreEqual(576, c1080[0].Height);
        }

        [Test]
        public void TargetSrgbFollowsTheSource()
        {
            Assert.IsTrue(DownscalePlan.TargetIsSrgb(true, false), "sRGB texture: sampled linear, re-encoded on write");
            Assert.IsFalse(DownscalePlan.TargetIsSrgb(false, false), "linear 8-bit texture holding camera bytes: copied as is");
            Assert.IsTrue(DownscalePlan.TargetIsSrgb(false, true), "HDR float source: encoded on write");
        }

        [Test]
        public void TheShaderDecodesExactlyWhenTheSamplerDoesNot()
        {
            // Unity's sampler decodes sRGB-format textures in the Linear colour space only.
            Assert.IsFalse(DownscalePlan.DecodeInShader(true, false, true), "sRGB texture, Linear space: the sampler decoded it");
            Assert.IsTrue(DownscalePlan.DecodeInShader(true, false, false), "sRGB texture, Gamma space: sampled as bytes");
            Assert.IsTrue(DownscalePlan.DecodeInShader(false, false, true), "UNorm texture (WebCamTexture) holding camera bytes");
            Assert.IsTrue(DownscalePlan.DecodeInShader(false, false, false));
            Assert.IsFalse(DownscalePlan.DecodeInShader(false, true, true), "float texture: linear values");
            Assert.IsFalse(DownscalePlan.DecodeInShader(false, true, false));
        }

        [Test]
        public void TheFirstPassFootprintIsBelowTwoTexelsAndTheFallbackIsTheRegion()
        {
            foreach (var src in new[] { new[] { 1920f, 1080f }, new[] { 1280f, 960f }, new[] { 700f, 333f }, new[] { 257f, 256f } })
            {
                var target = DownscalePlan.ReadbackSize(src[0], src[1], 256);
                var chain = DownscalePlan.Chain(src[0], src[1], target);
                float fx, fy;
                DownscalePlan.Footprint(src[0], src[1], chain[0], out fx, out fy);
                Assert.That(fx, Is.InRange(1f, 2f - 1e-6f), "x footprint of " + src[0]);
                Assert.That(fy, Is.InRange(1f, 2f - 1e-6f), "y footprint of " + src[1]);
            }
            BlitSize s;
            Assert.IsTrue(DownscalePlan.FallbackSize(1280.2f, 720f, out s));
            Assert.AreEqual(1280, s.Width); Assert.AreEqual(720, s.Height);
            Assert.IsFalse(DownscalePlan.FallbackSize(9000f, 100f, out s), "larger than the native library accepts");
        }

        // ---- a CPU model of what the GPU does in a bilinear Graphics.Blit (texel centres at (i+0.5)/n, clamp)

        static float[] Blit(float[] src, int sw, int sh, int dw, int dh)
        {
            var dst = new float[dw * dh];
            for (int y = 0; y < dh; y++)
                for (int x = 0; x < dw; x++)
                {
                    double u = (x + 0.5) / dw * sw - 0.5, v = (y + 0.5) / dh * sh - 0.5;
                    int x0 = (int)Math.Floor(u), y0 = (int)Math.Floor(v);
                    double fx = u - x0, fy = v - y0;
                    Func<int, int, float> at = (i, j) => src[Math.Min(sh - 1, Math.Max(0, j)) * sw + Math.Min(sw - 1, Math.Max(0, i))];
                    dst[y * dw + x] = (float)((at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) + (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy);
                }
            return dst;
        }

        static double Energy(float[] img) { double e = 0; foreach (var v in img) e += v; return e; }

        [Test]
        public void HalvingChainKeepsASmallLampsEnergyAsItMovesWhileOneBlitFlickers()
        {
            // A 3x3-pixel lamp in a 1280x720 frame drifting by sub-pixel steps. Its share of the 256x144 readback
            // should not depend on where it sits; with one 5x bilinear blit it jumps between 0 and almost 3x its
            // mean (the main-light flicker). With the plan (a 1.25x bilinear pass, then exact halvings) the
            // measured spread is 0.334..0.391, i.e. +-8 % around the true 0.36, from the first pass alone.
            const int SW = 1280, SH = 720;
            var target = DownscalePlan.ReadbackSize(SW, SH, 256);
            var chain = DownscalePlan.Chain(SW, SH, target);
            double minOne = double.MaxValue, maxOne = 0, minChain = double.MaxValue, maxChain = 0;
            for (int shift = 0; shift < 10; shift++)
            {
                var img = new float[SW * SH];
                int cx = 600 + shift, cy = 300 + shift / 2;
                for (int y = cy; y < cy + 3; y++) for (int x = cx; x < cx + 3; x++) img[y * SW + x] = 1f;
                double one = Energy(Blit(img, SW, SH, target.Width, target.Height));
                var cur = img; int w = SW, h = SH;
                foreach (var step in chain) { cur = Blit(cur, w, h, step.Width, step.Height); w = step.Width; h = step.Height; }
                double pyr = Energy(cur);
                minOne = Math.Min(minOne, one); maxOne = Math.Max(maxOne, one);
                minChain = Math.Min(minChain, pyr); maxChain = Math.Max(maxChain, pyr);
            }
            Console.WriteLine("lamp energy, one blit: {0:F3}..{1:F3}; plan ({2} passes): {3:F3}..{4:F3}", minOne, maxOne, chain.Length, minChain, maxChain);
            Assert.Greater(maxOne, 2 * minOne + 1e-3, "a single bilinear blit aliases (this is the bug the plan fixes)");
            Assert.Less(maxChain / minChain, 1.2, "the pyramid keeps the lamp's energy stable");
            Assert.AreEqual(9.0 / 25.0, (minChain + maxChain) / 2, 0.03, "and preserves it: 9 px / 25 per output px");
        }
    }
}
