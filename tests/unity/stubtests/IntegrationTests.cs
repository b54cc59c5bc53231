// The ARLightEstimationData adapter, the Android model copy and the sample, against the stand-in engine.
using System;
using System.IO;
using EnvLight;
using NUnit.Framework;
using UnityEngine;
using UnityEngine.Rendering;
using UnityEngine.XR.ARFoundation;

namespace EnvLight.StubTests
{
    [TestFixture]
    public class IntegrationTests : StubFixture
    {
        const int W = 320, H = 240;

        [Test]
        public void TheEstimateIsPresentedAsArLightEstimationData()
        {
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H), StubScene.DirectionalLight(Color.white, 1f));
            var adapter = new GameObject("adapter").AddComponent<ARLightEstimationAdapter>();
            ARLightEstimationData? seen = null;
            adapter.lightEstimationUpdated += d => seen = d;
            Assert.IsTrue(StubControl.StepUntil(() => seen.HasValue));
            var e = m.currentEstimate.Value;
            var a = seen.Value;
            Assert.AreEqual(e.ambientSphericalHarmonics, a.ambientSphericalHarmonics);
            Assert.IsTrue(e.mainLightDirection.Value == a.mainLightDirection.Value, "same convention: the direction the light travels");
            Assert.AreEqual(1000f * e.mainLightIntensity.Value, a.mainLightIntensityLumens.Value, 1e-2f, "lumens / 1000 = Unity intensity");
            Assert.AreEqual(LightEncoding.LinearToSrgb(e.averageBrightness.Value), a.averageBrightness.Value, 1e-5f, "gamma-space brightness like ARCore's");
            Assert.AreEqual(1000f * e.averageBrightness.Value, a.averageIntensityInLumens.Value, 1e-2f);
            Assert.Greater(a.averageColorTemperature.Value, 5500f, "a grey room is near D65");
            Assert.Less(a.averageColorTemperature.Value, 7500f);
            Assert.AreEqual(e.colorCorrection, a.colorCorrection);
            var shaped = EnvLightLightEstimation.From(e);
            Assert.AreEqual(a.averageBrightness, shaped.averageBrightness, "the Unity-only struct carries the same values");
        }

        [Test]
        public void AnAndroidModelIsCopiedOutOfTheApkBeforeTheEstimatorLoadsIt()
        {
            var fixture = Environment.GetEnvironmentVariable("ENVLIGHT_TEST_MODEL");
            if (string.IsNullOrEmpty(fixture)) Assert.Ignore("ENVLIGHT_TEST_MODEL not set");
            var cache = Path.Combine(Path.GetTempPath(), "envlight-stub-cache-" + Guid.NewGuid().ToString("N"));
            try
            {
                StubControl.platform = RuntimePlatform.Android;
                StubControl.streamingAssetsPath = "jar:file:///data/app/com.example/base.apk!/assets";
                StubControl.temporaryCachePath = cache;
                StubControl.ArchiveFiles["jar:file:///data/app/com.example/base.apk!/assets/models/room.onnx"] = File.ReadAllBytes(fixture);
                StubScene.MainCamera();
                var m = StubScene.InactiveManager(StubScene.Texture(StubScene.CeilingFrame(W, H, H), W, H));
                m.method = EnvLightManager.EstimatorMethod.Cnn;
                m.modelFile = "models/room.onnx";
                m.gameObject.SetActive(true);
                Assert.IsTrue(StubScene.RunUntilEstimate(m), m.status);
                var copy = Path.Combine(Path.Combine(cache, "envlight"), Path.Combine("models", "room.onnx"));
                Assert.IsTrue(File.Exists(copy), "copied to the cache folder");
                CollectionAssert.AreEqual(File.ReadAllBytes(fixture), File.ReadAllBytes(copy));
                Assert.IsFalse(m.isUsingClassicalFallback, "the copied model runs (no silent classical fallback)");
                Assert.AreEqual(0, StubControl.CountLogs(LogType.Error, null), "no errors");
                Assert.AreEqual(2, Directory.GetFileSystemEntries(Path.Combine(cache, "envlight"), "*", SearchOption.AllDirectories).Length, "one folder, one file: nothing else is written");
            }
            finally { if (Directory.Exists(cache)) Directory.Delete(cache, true); }
        }

        [Test]
        public void AModelThatCannotBeCopiedIsReportedAndTheEmbeddedModelRuns()
        {
            StubControl.streamingAssetsPath = "jar:file:///data/app/com.example/base.apk!/assets";
            StubControl.temporaryCachePath = Path.Combine(Path.GetTempPath(), "envlight-unused-" + Guid.NewGuid().ToString("N"));
            StubScene.MainCamera();
            var m = StubScene.InactiveManager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            m.modelFile = "missing.onnx";
            m.gameObject.SetActive(true);
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Error, "could not copy the model"));
            Assert.IsFalse(Directory.Exists(StubControl.temporaryCachePath), "nothing written on failure");
        }

        sealed class FakeUrp : RenderPipelineAsset
        {
            readonly Material m_Lit = new Material(Shader.Find("Universal Render Pipeline/Lit"));
            public override Material defaultMaterial { get { return m_Lit; } }
        }

        [Test]
        public void TheSampleUsesThePipelinesOwnLitMaterialSoNothingIsPink()
        {
            StubControl.renderPipeline = new FakeUrp();
            var mat = EnvLightDemo.CreateLitMaterial(Color.red);
            Assert.AreEqual("Universal Render Pipeline/Lit", mat.shader.name);
            Assert.AreEqual(Color.red, mat.color);
            StubControl.renderPipeline = null;
            Assert.AreEqual("Standard", EnvLightDemo.CreateLitMaterial(Color.white).shader.name, "Built-in RP");
        }

        [Test]
        public void TheSampleBuildsItsObjectsAndTheOverlayReportsTheState()
        {
            StubControl.renderPipeline = new FakeUrp();
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            var demo = new GameObject("demo").AddComponent<EnvLightDemo>();
            StubControl.Step();
            var renderers = UnityEngine.Object.FindObjectsOfType<MeshRenderer>();
            Assert.GreaterOrEqual(renderers.Length, 2);
            foreach (var r in renderers) Assert.AreEqual("Universal Render Pipeline/Lit", r.sharedMaterial.shader.name, r.name);
            Assert.IsNotNull(UnityEngine.Object.FindObjectOfType<EnvLightProbeTarget>(), "the cube has its own SH");
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            var text = EnvLightDebugOverlay.Describe(m);
            StringAssert.Contains("world probe coverage  ", text);
            StringAssert.Contains("frames fused ", text, "the native world probe reports coverage and frames fused");
            Assert.IsTrue(m.worldProbeCoverage.HasValue && m.worldProbeCoverage.Value > 0f && m.worldProbeCoverage.Value <= 1f, "coverage " + m.worldProbeCoverage);
            Assert.GreaterOrEqual(m.worldProbeFramesFused ?? 0, 1L);
            StringAssert.Contains("estimates/s", text);
            StringAssert.Contains("as configured", text);
            Assert.IsNotNull(demo);
        }
    
        [Test]
        public void TheSampleSceneUsesNoBuiltInStandardMaterial()
        {
            var pkg = Environment.GetEnvironmentVariable("ENVLIGHT_PACKAGE_DIR");
            if (string.IsNullOrEmpty(pkg)) Assert.Ignore("ENVLIGHT_PACKAGE_DIR not set");
            var scene = File.ReadAllText(Path.Combine(pkg, "Samples~/Demo/EnvLightDemo.unity"));
            StringAssert.DoesNotContain("fileID: 10303", scene, "Default-Material (Standard) renders pink in URP");
            StringAssert.DoesNotContain("MeshRenderer:", scene, "renderers are built at Play time with the pipeline's material");
            foreach (var script in new[] { "Samples~/Demo/EnvLightDemo.cs", "Samples~/Demo/EnvLightDebugOverlay.cs", "Runtime/EnvLightManager.cs" })
            {
                var meta = File.ReadAllText(Path.Combine(pkg, script + ".meta"));
                var guid = System.Text.RegularExpressions.Regex.Match(meta, "guid: ([0-9a-f]{32})").Groups[1].Value;
                StringAssert.Contains("guid: " + guid, scene, script + " is in the scene");
            }
        }

        [Test]
        public void ADesktopModelFileThatDoesNotExistIsReportedNotSilentlyReplaced()
        {
            StubControl.streamingAssetsPath = Path.Combine(Path.GetTempPath(), "envlight-no-such-dir-" + Guid.NewGuid().ToString("N"));
            StubScene.MainCamera();
            var m = StubScene.InactiveManager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            m.modelFile = "room.onnx";
            m.gameObject.SetActive(true);
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Error, "model file not found"));
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
        }
    }
}
