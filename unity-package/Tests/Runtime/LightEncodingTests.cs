// Main light colour space: Unity treats Light.color as sRGB; the estimate is linear.
using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class LightEncodingTests
    {
        /// <summary>What Unity renders for a Light (the documented model, written independently of LightEncoding).</summary>
        static float[] Rendered(float[] color, float intensity, LightIntensityMode mode)
        {
            Func<float, float> lin = v => v <= 0.04045f ? v / 12.92f : (float)Math.Pow((v + 0.055) / 1.055, 2.4);
            var r = new float[3];
            for (int c = 0; c < 3; c++)
                r[c] = mode == LightIntensityMode.LinearColorLinearIntensity ? lin(color[c]) * intensity : lin(color[c] * intensity);
            return r;
        }

        [Test]
        public void SrgbCurveMatchesUnityReferenceValues()
        {
            // Mathf.GammaToLinearSpace(0.5) = 0.214041, LinearToGammaSpace(0.18) = 0.461356 (IEC 61966-2-1).
            Assert.AreEqual(0.214041f, LightEncoding.SrgbToLinear(0.5f), 1e-5f);
            Assert.AreEqual(0.461356f, LightEncoding.LinearToSrgb(0.18f), 1e-5f);
            for (float v = 0f; v <= 1f; v += 0.01f) Assert.AreEqual(v, LightEncoding.LinearToSrgb(LightEncoding.SrgbToLinear(v)), 1e-5f);
        }

        [TestCase(LightIntensityMode.LinearColorLinearIntensity)]
        [TestCase(LightIntensityMode.LinearColorGammaIntensity)]
        [TestCase(LightIntensityMode.GammaColorSpace)]
        public void UnityRendersTheWantedLinearLight(LightIntensityMode mode)
        {
            var rng = new Random((int)mode + 1);
            var color = new float[3];
            for (int t = 0; t < 200; t++)
            {
                var wanted = new[] { (float)rng.NextDouble(), (float)rng.NextDouble(), (float)rng.NextDouble() };
                float k = (float)(rng.NextDouble() * 3);
                float intensity;
                LightEncoding.Encode(wanted, k, mode, color, out intensity);
                Assert.LessOrEqual(Math.Max(color[0], Math.Max(color[1], color[2])), 1f + 1e-6f, "Light.color stays in 0..1");
                var r = Rendered(color, intensity, mode);
                for (int c = 0; c < 3; c++) Assert.AreEqual(wanted[c] * k, r[c], 2e-4f * (1 + wanted[c] * k), mode + " channel " + c);
            }
        }

        [Test]
        public void ALinearColourIsNotWrittenAsIs()
        {
            // The bug: linear (1, 0.2, 0) written to Light.color renders as (1, 0.033, 0) in Linear projects.
            var color = new float[3];
            float intensity;
            LightEncoding.Encode(new[] { 1f, 0.2f, 0f }, 1f, LightIntensityMode.LinearColorLinearIntensity, color, out intensity);
            Assert.AreEqual(LightEncoding.LinearToSrgb(0.2f), color[1], 1e-6f);
            Assert.AreEqual(0.484529f, color[1], 1e-4f);
            Assert.AreEqual(1f, intensity, 1e-6f);
            // Built-in default (gamma intensity): a dim white light of 0.25 needs intensity LinearToSrgb(0.25) = 0.537.
            LightEncoding.Encode(new[] { 1f, 1f, 1f }, 0.25f, LightIntensityMode.LinearColorGammaIntensity, color, out intensity);
            Assert.AreEqual(0.537099f, intensity, 1e-4f);
            Assert.AreEqual(1f, color[0], 1e-6f);
        }

        [TestCase(LightIntensityMode.LinearColorLinearIntensity)]
        [TestCase(LightIntensityMode.LinearColorGammaIntensity)]
        public void AuthoredBlendIsLinearAndEndsExactlyAtTheAuthoredLight(LightIntensityMode mode)
        {
            var c = LightingComposer.Compose(new float[33] { 0.2f, 0, 0, 0, 0, 0, 0, 0, 0, 0.2f, 0, 0, 0, 0, 0, 0, 0, 0, 0.2f, 0, 0, 0, 0, 0, 0, 0, 0,
                (float)Math.PI * 2f, (float)Math.PI, 0f, 0f, 1f, 0f }, 1f, null, 0f);
            var authored = new[] { 0.2f, 0.4f, 1f };
            var color = new float[3]; var scratch = new float[3];
            float intensity;
            LightingComposer.UnityMainLight(c, authored, 1.5f, 1f, mode, scratch, color, out intensity);
            var back = Rendered(color, intensity, mode);
            var want = Rendered(authored, 1.5f, mode);
            for (int i = 0; i < 3; i++) Assert.AreEqual(want[i], back[i], 1e-4f, "blend 1 renders the authored light");
            LightingComposer.UnityMainLight(c, authored, 1.5f, 0f, mode, scratch, color, out intensity);
            back = Rendered(color, intensity, mode);
            Assert.AreEqual(2f, back[0], 1e-3f, "blend 0: the estimate (irradiance 2 pi / pi)");
            Assert.AreEqual(1f, back[1], 1e-3f);
            LightingComposer.UnityMainLight(c, authored, 1.5f, 0.5f, mode, scratch, color, out intensity);
            back = Rendered(color, intensity, mode);
            for (int i = 0; i < 3; i++)
            {
                float est = i == 0 ? 2f : i == 1 ? 1f : 0f;
                Assert.AreEqual(0.5f * est + 0.5f * want[i], back[i], 1e-3f, "half way in linear light");
            }
        }
    }
}
