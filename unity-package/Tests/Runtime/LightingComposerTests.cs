using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class LightingComposerTests
    {
        static float[] Vector(float ambient, float[] color, float[] toward)
        {
            var v = new float[LightingComposer.VectorLength];
            v[0] = ambient; v[9] = ambient; v[18] = ambient;
            Array.Copy(color, 0, v, LightingComposer.ColorOffset, 3);
            Array.Copy(toward, 0, v, LightingComposer.DirectionOffset, 3);
            return v;
        }

        [Test]
        public void MainLightUsesUnityUnitsAndTravelDirection()
        {
            // Irradiance (pi, pi, pi/2) at normal incidence from straight above -> a Unity directional light of
            // intensity 1 (Unity's Lambert has no 1/pi), colour (1, 1, 0.5), pointing down.
            var c = LightingComposer.Compose(Vector(0.2f, new[] { (float)Math.PI, (float)Math.PI, (float)Math.PI / 2 }, new[] { 0f, 2f, 0f }), 1f, null, 0f);
            Assert.IsTrue(c.HasMainLight);
            Assert.AreEqual(1f, c.MainLightIntensity, 1e-6f);
            Assert.AreEqual(1f, c.MainLightColor[0], 1e-6f); Assert.AreEqual(0.5f, c.MainLightColor[2], 1e-6f);
            Assert.AreEqual(0f, c.MainLightTravelDirection[0], 1e-6f);
            Assert.AreEqual(-1f, c.MainLightTravelDirection[1], 1e-6f, "travels downward, normalised");
        }

        [Test]
        public void MultiplierScalesAmbientAndLight()
        {
            var c = LightingComposer.Compose(Vector(0.2f, new[] { (float)Math.PI, 0f, 0f }, new[] { 1f, 0f, 0f }), 2.5f, null, 0f);
            Assert.AreEqual(0.5f, c.AmbientUnitySh[0], 1e-6f);
            Assert.AreEqual(2.5f, c.MainLightIntensity, 1e-5f);
            Assert.AreEqual(0.5f, c.AverageBrightness, 1e-5f, "grey ambient: luminance = value");
            Assert.AreEqual(1f, c.ColorCorrection[1], 1e-5f);
        }

        [Test]
        public void BlendOneGivesTheAuthoredProbe()
        {
            var authored = new float[27];
            for (int i = 0; i < 27; i++) authored[i] = 0.01f * i;
            var c = LightingComposer.Compose(Vector(3f, new float[3], new float[3]), 1f, authored, 1f);
            for (int i = 0; i < 27; i++) Assert.AreEqual(authored[i], c.AmbientUnitySh[i], 1e-6f);
            var half = LightingComposer.Compose(Vector(3f, new float[3], new float[3]), 1f, authored, 0.5f);
            Assert.AreEqual(0.5f * 3f + 0.5f * authored[0], half.AmbientUnitySh[0], 1e-6f);
        }

        [Test]
        public void NoLightWhenColourOrDirectionIsZero()
        {
            Assert.IsFalse(LightingComposer.Compose(Vector(0.2f, new float[3], new[] { 0f, 1f, 0f }), 1f, null, 0f).HasMainLight);
            Assert.IsFalse(LightingComposer.Compose(Vector(0.2f, new[] { 1f, 1f, 1f }, new float[3]), 1f, null, 0f).HasMainLight);
        }

        [Test]
        public void ColourCorrectionHasUnitLuminance()
        {
            var v = Vector(0f, new float[3], new float[3]);
            v[0] = 0.8f; v[9] = 0.5f; v[18] = 0.2f;
            var c = LightingComposer.Compose(v, 1f, null, 0f);
            float lum = 0.2126f * c.ColorCorrection[0] + 0.7152f * c.ColorCorrection[1] + 0.0722f * c.ColorCorrection[2];
            Assert.AreEqual(1f, lum, 1e-5f);
            Assert.Greater(c.ColorCorrection[0], c.ColorCorrection[2], "warm room");
        }
    
        [Test]
        public void ProbeTargetsGetTheAmbientOnlyShWhenAMainLightIsDriven()
        {
            // The driven Light lights the target already: its SH must not contain the dominant light again.
            var o = new EstimationOutput();
            for (int i = 0; i < 27; i++) { o.UnityShWorld[i] = 1f + i; o.UnityAmbientWorld[i] = 0.5f + i; }
            var into = new float[27];
            LightingComposer.TargetSh(o, true, 2f, null, 0f, into);
            for (int i = 0; i < 27; i++) Assert.AreEqual(2f * (0.5f + i), into[i], 1e-6f, "ambient only, scaled");
            LightingComposer.TargetSh(o, false, 1f, null, 0f, into);
            for (int i = 0; i < 27; i++) Assert.AreEqual(1f + i, into[i], 1e-6f, "no driven light: the full SH");
            var authored = new float[27];
            LightingComposer.TargetSh(o, true, 1f, authored, 1f, into);
            for (int i = 0; i < 27; i++) Assert.AreEqual(0f, into[i], 1e-6f, "blend 1: the authored probe");
        }
    }
}
