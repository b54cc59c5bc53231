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
        public void TheEstimateIsPresentedAsArLightEstimationDataInArFoundationsUnits()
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
            Assert.AreEqual(2000f * a.averageMainLightBrightness.Value, a.mainLightIntensityLumens.Value, 1e-2f, "UnitConversionUtility: lumens = brightness x 2000");
            Assert.AreEqual(e.averageBrightness.Value, a.averageBrightness.Value, 1e-6f, "linear brightness, not gamma-encoded");
            Assert.AreEqual(2000f * e.averageBrightness.Value, a.averageIntensityInLumens.Value, 1e-2f);
            Assert.Greater(a.averageColorTemperature.Value, 5500f, "a grey room is near D65");
            Assert.Less(a.averageColorTemperature.Value, 7500f);
            var cc = e.colorCorrection.Value;
            Assert.AreEqual(LightEncoding.LinearToSrgb(cc.g), a.colorCorrection.Value.g, 1e-5f, "sRGB, as Light.color takes it");
            var shaped = EnvLightLightEstimation.From(e);
            Assert.AreEqual(a.averageMainLightBrightness, shaped.averageMainLightBrightness, "the Unity-only struct carries the same values");
        }

        [TestCase(ColorSpace.Linear, true)]
        [TestCase(ColorSpace.Linear, false)]
        [TestCase(ColorSpace.Gamma, false)]
        public void ArFoundationsHdrSampleCodeLightsTheSceneAsTheManagersOwnLight(ColorSpace space, bool lightsUseLinearIntensity)
        {
            // AR Foundation's HDRLightEstimation sample (arfoundation-samples, Assets/Scripts/Runtime/HDRLightEstimation.cs)
            // applies, in this order: intensity = averageBrightness, color = colorCorrection, rotation =
            // LookRotation(mainLightDirection), color = mainLightColor, intensity = averageMainLightBrightness,
            // ambientProbe = ambientSphericalHarmonics. Code copied from it must render what the manager renders.
            StubControl.colorSpace = space;
            GraphicsSettings.lightsUseLinearIntensity = lightsUseLinearIntensity;
            StubScene.MainCamera();
            var driven = StubScene.DirectionalLight(Color.white, 1f);
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H), driven);
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            var a = m.currentEstimate.Value.ToARLightEstimationData();

            var copied = new GameObject("HDR sample light").AddComponent<Light>();
            if (a.averageBrightness.HasValue) copied.intensity = a.averageBrightness.Value;
            if (a.colorCorrection.HasValue) copied.color = a.colorCorrection.Value;
            if (a.mainLightDirection.HasValue) copied.transform.rotation = Quaternion.LookRotation(a.mainLightDirection.Value);
            if (a.mainLightColor.HasValue) copied.color = a.mainLightColor.Value;
            if (a.mainLightIntensityLumens.HasValue) copied.intensity = a.averageMainLightBrightness.Value;

            var mode = LightEncoding.ModeFor(space == ColorSpace.Linear, lightsUseLinearIntensity);
            var want = StubScene.Rendered(driven, mode);
            var got = StubScene.Rendered(copied, mode);
            for (int c = 0; c < 3; c++) Assert.AreEqual(want[c], got[c], 1e-3f * (1f + want[c]), "rendered channel " + c);
            Assert.Greater(want[0] + want[1] + want[2], 0f, "there is a main light to compare");
            Assert.Less(Quaternion.Angle(driven.transform.rotation, copied.transform.rotation), 0.01f);
            Assert.AreEqual(RenderSettings.ambientProbe, a.ambientSphericalHarmonics.Value, "the probe the manager applied");
        }

        [Test]
        public void TheAdapterLeavesADisabledManagerAndFollowsTheOneThatTakesOver()
        {
            StubScene.MainCamera();
            var tex = StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H);
            var first = StubScene.Manager(tex, name: "first");
            var second = StubScene.Manager(tex, name: "second");   // waits while the first drives the lighting
            var adapter = new GameObject("adapter").AddComponent<ARLightEstimationAdapter>();
            StubControl.Step();
            Assert.AreSame(first, adapter.subscribedManager);
            Assert.AreEqual(1, Subscribers(first));
            first.enabled = false;
            StubControl.Step();                                    // the second takes over in its Update, the adapter follows
            Assert.AreEqual(0, Subscribers(first), "unsubscribed from the disabled manager");
            Assert.AreSame(second, adapter.subscribedManager);
            Assert.AreEqual(1, Subscribers(second));
            int updates = 0;
            adapter.lightEstimationUpdated += d => updates++;
            Assert.IsTrue(StubScene.RunUntilEstimate(second));
            Assert.Greater(updates, 0, "estimates of the new manager arrive");
            adapter.enabled = false;
            Assert.AreEqual(0, Subscribers(second), "and nothing stays subscribed to a disabled adapter");
        }

        static int Subscribers(EnvLightManager m)
        {
            var f = typeof(EnvLightManager).GetField("estimateUpdated", System.Reflection.BindingFlags.Instance | System.Reflection.BindingFlags.NonPublic);
            var d = (Delegate)f.GetValue(m);
            return d == null ? 0 : d.GetInvocationList().Length;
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
            protected override RenderPipeline CreatePipeline() { return null; }
        }

        /// <summary>The sample as the scene has it: EnvLightDemo with the two material assets it references.</summary>
        static EnvLightDemo Demo(out Material builtIn, out Material universal)
        {
            builtIn = new Material(StubControl.CreateShader("Standard", null)) { name = "EnvLightDemoBuiltInLit" };
            universal = new Material(StubControl.CreateShader("Universal Render Pipeline/Lit", null)) { name = "EnvLightDemoUniversalLit" };
            var go = new GameObject("demo");
            go.SetActive(false);
            var demo = go.AddComponent<EnvLightDemo>();
            demo.builtInLitMaterial = builtIn;
            demo.universalLitMaterial = universal;
            go.SetActive(true);
            return demo;
        }

        [Test]
        public void TheSampleUsesTheMaterialTheSceneReferencesForThePipeline()
        {
            Material builtIn, universal;
            var demo = Demo(out builtIn, out universal);
            var authored = builtIn.color;
            StubControl.renderPipeline = new FakeUrp();
            var mat = demo.CreateLitMaterial(Color.red);
            Assert.AreEqual("Universal Render Pipeline/Lit", mat.shader.name);
            Assert.AreEqual(Color.red, mat.color);
            StubControl.renderPipeline = null;
            Assert.AreEqual("Standard", demo.CreateLitMaterial(Color.white).shader.name, "Built-in RP");
            Assert.AreEqual(authored, builtIn.color, "the asset itself is not changed (the demo colours copies)");
            Assert.AreNotSame(builtIn, demo.CreateLitMaterial(Color.white));
        }

        [Test]
        public void WithoutItsMaterialTheSampleSaysSoOnceAndKeepsUnitysDefault()
        {
            var go = new GameObject("demo");
            var demo = go.AddComponent<EnvLightDemo>();
            Assert.IsNull(demo.CreateLitMaterial(Color.red));
            Assert.IsNull(demo.CreateLitMaterial(Color.red));
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Error, "no lit material"));
            StubControl.Step();                        // builds its objects with Unity's default material, no exception
            Assert.AreEqual(0, StubControl.CountLogs(LogType.Exception, null));
        }

        [Test]
        public void TheSampleBuildsItsObjectsAndTheOverlayReportsTheState()
        {
            StubControl.renderPipeline = new FakeUrp();
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            Material builtIn, universal;
            var demo = Demo(out builtIn, out universal);
            StubControl.Step();
            StubControl.Step();
            var renderers = StubControl.Objects<MeshRenderer>();
            Assert.GreaterOrEqual(renderers.Length, 6, "three spheres, cube, arrow shaft and head");
            foreach (var r in renderers) Assert.AreEqual("Universal Render Pipeline/Lit", r.sharedMaterial.shader.name, r.name);
            int chrome = 0, rough = 0;
            foreach (var r in renderers)
            {
                float metallic = r.sharedMaterial.GetFloat(Shader.PropertyToID("_Metallic")), smooth = r.sharedMaterial.GetFloat(Shader.PropertyToID("_Smoothness"));
                if (metallic == 1f && smooth > 0.9f) chrome++;
                if (metallic == 1f && smooth > 0.3f && smooth < 0.6f) rough++;
            }
            Assert.AreEqual(1, chrome, "a mirror-like metal sphere for the reflections");
            Assert.AreEqual(1, rough, "and a rough one");
            Assert.AreEqual(1, StubControl.Objects<EnvLightProbeTarget>().Length, "the cube has its own SH");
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
        public void TheSampleSceneReferencesItsMaterialAssetsAndNothingIsLookedUpByName()
        {
            var pkg = Environment.GetEnvironmentVariable("ENVLIGHT_PACKAGE_DIR");
            if (string.IsNullOrEmpty(pkg)) Assert.Ignore("ENVLIGHT_PACKAGE_DIR not set");
            var scene = File.ReadAllText(Path.Combine(pkg, "Samples~/Demo/EnvLightDemo.unity"));
            StringAssert.DoesNotContain("fileID: 10303", scene, "Default-Material (Standard) renders pink in URP");
            StringAssert.DoesNotContain("MeshRenderer:", scene, "renderers are built at Play time from the referenced materials");
            foreach (var asset in new[] { "Samples~/Demo/EnvLightDemo.cs", "Samples~/Demo/EnvLightDebugOverlay.cs", "Runtime/EnvLightManager.cs",
                                          "Samples~/Demo/EnvLightDemoBuiltInLit.mat", "Samples~/Demo/EnvLightDemoUniversalLit.mat" })
            {
                var meta = File.ReadAllText(Path.Combine(pkg, asset + ".meta"));
                var guid = System.Text.RegularExpressions.Regex.Match(meta, "guid: ([0-9a-f]{32})").Groups[1].Value;
                StringAssert.Contains("guid: " + guid, scene, asset + " is referenced from the scene");
            }
            StringAssert.Contains("m_Shader: {fileID: 46, guid: 0000000000000000f000000000000000, type: 0}",
                File.ReadAllText(Path.Combine(pkg, "Samples~/Demo/EnvLightDemoBuiltInLit.mat")), "the built-in Standard shader");
            StringAssert.Contains("m_Shader: {fileID: 4800000, guid: 933532a4fcc9baf4fa0491de14d08ed7, type: 3}",
                File.ReadAllText(Path.Combine(pkg, "Samples~/Demo/EnvLightDemoUniversalLit.mat")), "URP's Lit.shader");
            foreach (var src in Directory.GetFiles(Path.Combine(pkg, "Samples~"), "*.cs", SearchOption.AllDirectories))
            {
                var code = File.ReadAllText(src);
                StringAssert.DoesNotContain("Shader.Find", code, src + ": finds only shaders that happen to be in the build");
                StringAssert.DoesNotContain("defaultMaterial", code, src + ": editor-only in URP");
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
