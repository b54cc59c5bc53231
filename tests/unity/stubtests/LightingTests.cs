// What the manager writes into Lights and probe targets, against the stand-in engine.
using System;
using EnvLight;
using NUnit.Framework;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight.StubTests
{
    [TestFixture]
    public class LightingTests : StubFixture
    {
        const int W = 320, H = 240;

        static byte[] WarmCeiling()
        {
            var px = StubScene.CeilingFrame(W, H, H / 4, 255, 40);
            for (int i = 0; i < px.Length; i += 4) { px[i + 1] = (byte)(px[i + 1] * 0.75f); px[i + 2] = (byte)(px[i + 2] * 0.45f); }
            return px;
        }

        [TestCase(true, TestName = "LightColourIsEncoded(URP: linear intensity)")]
        [TestCase(false, TestName = "LightColourIsEncoded(Built-in default: gamma intensity)")]
        public void TheDrivenLightRendersTheLinearEstimate(bool lightsUseLinearIntensity)
        {
            StubScene.MainCamera();
            GraphicsSettings.lightsUseLinearIntensity = lightsUseLinearIntensity;
            var light = StubScene.DirectionalLight(Color.white, 1f);
            var m = StubScene.Manager(StubScene.Texture(WarmCeiling(), W, H), light);
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            var e = m.currentEstimate.Value;
            Assert.IsTrue(e.mainLightColor.HasValue);
            var wanted = new[] { e.mainLightColor.Value.r * e.mainLightIntensity.Value, e.mainLightColor.Value.g * e.mainLightIntensity.Value, e.mainLightColor.Value.b * e.mainLightIntensity.Value };
            var mode = LightEncoding.ModeFor(true, lightsUseLinearIntensity);
            var rendered = StubScene.Rendered(light, mode);
            for (int c = 0; c < 3; c++) Assert.AreEqual(wanted[c], rendered[c], 1e-3f * (1 + wanted[c]), "channel " + c);
            Assert.Less(e.mainLightColor.Value.b, e.mainLightColor.Value.r, "warm light");
            Assert.Greater(light.color.b, e.mainLightColor.Value.b, "Light.color holds the sRGB encoding, brighter than the linear value");
        }

        [Test]
        public void ProbeTargetsAreLitByTheirCropAndGivenBackOnDisable()
        {
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            var cube = GameObject.CreatePrimitive(PrimitiveType.Cube);
            cube.transform.position = new Vector3(0.1f, 0f, 2f);
            cube.transform.localScale = Vector3.one * 0.3f;
            var r = cube.GetComponent<Renderer>();
            var authored = new MaterialPropertyBlock();
            authored.SetVector(Shader.PropertyToID("_AppTint"), new Vector4(1, 2, 3, 4));
            r.SetPropertyBlock(authored);
            var target = cube.AddComponent<EnvLightProbeTarget>();
            Assert.IsTrue(StubControl.StepUntil(() => target.isOverriding), m.status);
            Assert.AreEqual(LightProbeUsage.CustomProvided, r.lightProbeUsage);
            var block = new MaterialPropertyBlock();
            r.GetPropertyBlock(block);
            var shar = block.GetVector(Shader.PropertyToID("unity_SHAr"));
            Assert.Greater(shar.w, 0f, "the target's own SH constants are set");
            Assert.Greater(shar.y, 0f, "light from the ceiling in the crop: positive y term");
            Assert.AreEqual(2f, block.GetVector(Shader.PropertyToID("_AppTint")).y, "the app's own properties survive");
            // The target's own stream: no world probe (crops are estimated alone), the manager's hysteresis.
            var opts = (EstimatorOptions)typeof(EnvLightProbeTarget).GetField("streamOptions", System.Reflection.BindingFlags.NonPublic | System.Reflection.BindingFlags.Instance).GetValue(target);
            Assert.IsFalse(opts.WorldProbe, "per-target streams do not fuse a world probe");
            Assert.AreEqual(0.04f, opts.HysteresisEnter);
            Assert.AreEqual(0.01f, opts.HysteresisExit);
            Assert.AreEqual(m.cropFieldOfView, opts.HorizontalFovDegrees);

            m.enabled = false;                              // the finding: targets stayed CustomProvided with frozen SH
            Assert.IsFalse(target.isOverriding);
            Assert.AreEqual(LightProbeUsage.BlendProbes, r.lightProbeUsage);
            r.GetPropertyBlock(block);
            Assert.AreEqual(0f, block.GetVector(Shader.PropertyToID("unity_SHAr")).w, "our SH constants are gone");
            Assert.AreEqual(2f, block.GetVector(Shader.PropertyToID("_AppTint")).y, "the authored block is given back");
        }

        [Test]
        public void TheManagersHysteresisIsTheNativeOneWithExitClampedToEnter()
        {
            // One hysteresis rule, the native one: the manager's thresholds reach envlight_config (an exit above
            // enter would make envlight_estimator_new fail, so it is clamped), and a small change of the room is
            // held back by the library: the applied ambient stays bit-identical.
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3, 255, 30), W, H));
            m.hysteresisEnter = 0.5f;
            m.hysteresisExit = 0.9f;
            Assert.IsTrue(StubScene.RunUntilEstimate(m), m.status);
            Assert.AreEqual("running", m.status);
            var before = m.currentUnitySh;
            ((TextureFrameSource)m.frameSource).texture = StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3, 240, 34), W, H);
            for (int i = 0; i < 3; i++) Assert.IsTrue(StubScene.RunUntilEstimate(m), m.status);
            CollectionAssert.AreEqual(before, m.currentUnitySh, "held still by the native hysteresis");
            Assert.AreEqual(0, StubControl.CountLogs(LogType.Error, null), "no errors (exit clamped to enter)");
            Assert.IsTrue(m.worldProbeCoverage > 0f, "the main stream fuses a world probe");
        }

        static float TargetDirectionality(bool drive)
        {
            StubControl.Reset();
            typeof(EnvLightManager).GetMethod("ResetStatics", System.Reflection.BindingFlags.NonPublic | System.Reflection.BindingFlags.Static).Invoke(null, null);
            StubScene.MainCamera();
            var light = drive ? StubScene.DirectionalLight(Color.white, 1f) : null;
            StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3, 255, 10), W, H), light);
            var cube = GameObject.CreatePrimitive(PrimitiveType.Cube);
            cube.transform.position = new Vector3(0f, 0.38f, 2f);     // the crop straddles the ceiling's edge
            cube.transform.localScale = Vector3.one * 0.3f;
            var target = cube.AddComponent<EnvLightProbeTarget>();
            Assert.IsTrue(StubControl.StepUntil(() => target.isOverriding));
            var sh = target.currentUnitySh;
            return Math.Abs(sh[1]) / sh[0];
        }

        [Test]
        public void ATargetCountsTheDrivenLightOnce()
        {
            // Same scene with and without a driven Light: with it, the target gets the ambient-only SH,
            // whose directional (band-1 y) term is much smaller.
            float full = TargetDirectionality(false), ambient = TargetDirectionality(true);
            Console.WriteLine("target |y|/dc: full SH {0:F3}, ambient-only {1:F3}", full, ambient);
            Assert.Less(ambient, 0.5f * full);
        }
    }
}
