// RateMeter (debug overlay), the ARLightEstimationData mapping and the plugin layout.
using System;
using System.IO;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class RateMeterTests
    {
        [Test]
        public void CountsEventsPerSecondInTheWindow()
        {
            var m = new RateMeter(2.0);
            Assert.AreEqual(0f, m.PerSecond(0));
            for (int i = 0; i <= 30; i++) m.Record(i * 0.1);
            Assert.AreEqual(10f, m.PerSecond(3.0), 0.01f);
            Assert.AreEqual(0f, m.PerSecond(10.0), "old events expire");
        }
    }

    [TestFixture]
    public class ArLightEstimationMappingTests
    {
        [Test]
        public void ColourTemperatureOfWhiteAndWarmLight()
        {
            Assert.AreEqual(6504f, ArLightEstimationMapping.ColorTemperatureKelvin(1f, 1f, 1f).Value, 30f, "Rec.709 white is D65");
            float warm = ArLightEstimationMapping.ColorTemperatureKelvin(1f, 0.55f, 0.25f).Value;
            Assert.Less(warm, 3500f, "incandescent-like light");
            Assert.Greater(ArLightEstimationMapping.ColorTemperatureKelvin(0.6f, 0.8f, 1f).Value, 8000f, "sky-like light");
            Assert.IsNull(ArLightEstimationMapping.ColorTemperatureKelvin(0, 0, 0));
            Assert.IsNull(ArLightEstimationMapping.ColorTemperatureKelvin(float.NaN, 1, 1));
        }

        [Test]
        public void LumensAreArFoundationsBrightnessTimes2000()
        {
            // AR Foundation's UnitConversionUtility: k_MaxLuminosity = 2000, lumens = brightness x 2000.
            Assert.AreEqual(2000f, ArLightEstimationMapping.LumensPerBrightness);
            Assert.AreEqual(2000f, ArLightEstimationMapping.Lumens(1f));
            Assert.AreEqual(1000f, ArLightEstimationMapping.Lumens(0.5f));
            Assert.AreEqual(6000f, ArLightEstimationMapping.Lumens(3f), "a brightness above 1 is kept (both fields are set, AR Foundation then converts nothing)");
            Assert.AreEqual(0f, ArLightEstimationMapping.Lumens(-2f));
        }

        [TestCase(LightIntensityMode.LinearColorLinearIntensity)]
        [TestCase(LightIntensityMode.LinearColorGammaIntensity)]
        [TestCase(LightIntensityMode.GammaColorSpace)]
        public void MainLightColourAndBrightnessAreWhatALightNeedsToRenderTheEstimate(LightIntensityMode mode)
        {
            // light.color = mainLightColor; light.intensity = averageMainLightBrightness (AR Foundation's HDR sample)
            // must render the estimated linear light, in every light encoding Unity has.
            var linear = new[] { 1f, 0.8f, 0.5f };
            var color = new float[3];
            float brightness;
            ArLightEstimationMapping.MainLight(linear, 2.5f, mode, color, out brightness);
            var rendered = new float[3];
            LightEncoding.Decode(color, brightness, mode, rendered);
            for (int c = 0; c < 3; c++) Assert.AreEqual(linear[c] * 2.5f, rendered[c], 1e-3f * 2.5f, "channel " + c);
            Assert.AreEqual(1f, Math.Max(color[0], Math.Max(color[1], color[2])), 1e-6f, "a colour, max component 1");
            if (mode == LightIntensityMode.LinearColorLinearIntensity) Assert.AreEqual(2.5f, brightness, 1e-5f, "linear brightness, not gamma-encoded");
        }

        [Test]
        public void ColourCorrectionIsAnSrgbColour()
        {
            var srgb = new float[3];
            ArLightEstimationMapping.ColorCorrection(new[] { 1.2f, 1f, 0.18f }, srgb);
            Assert.AreEqual(LightEncoding.LinearToSrgb(1.2f), srgb[0], 1e-6f);
            Assert.AreEqual(1f, srgb[1], 1e-6f);
            Assert.AreEqual(0.461356f, srgb[2], 1e-5f, "Light.color is sRGB: 0.18 linear is 0.46");
        }
    }

    [TestFixture]
    public class PluginLayoutTests
    {
        [Test]
        public void EveryPluginSlotHasACommittedMeta()
        {
            var pkg = TestUtil.EnvOrIgnore("ENVLIGHT_PACKAGE_DIR", "run tests/unity/run.sh");
            int n = 0;
            foreach (PluginPlatform p in Enum.GetValues(typeof(PluginPlatform)))
                foreach (var f in PluginLayout.FilesFor(p))
                {
                    Assert.IsTrue(File.Exists(Path.Combine(pkg, f.Path + ".meta")), f.Path + ".meta");
                    StringAssert.Contains("PluginImporter:", File.ReadAllText(Path.Combine(pkg, f.Path + ".meta")));
                    n++;
                }
            Assert.AreEqual(7, n);
        }

        [Test]
        public void AMissingIosLibraryStopsTheBuildOthersOnlyWarn()
        {
            bool fatal;
            Assert.IsNull(PluginLayout.Check(PluginPlatform.IOS, path => true, out fatal));
            Assert.IsFalse(fatal);
            var msg = PluginLayout.Check(PluginPlatform.IOS, path => false, out fatal);
            Assert.IsTrue(fatal, "without libenvlight.a Xcode fails to link the __Internal symbols");
            StringAssert.Contains("Runtime/Plugins/iOS/libenvlight.a", msg);
            msg = PluginLayout.Check(PluginPlatform.AndroidArm64, path => !path.EndsWith("libonnxruntime.so"), out fatal);
            Assert.IsFalse(fatal);
            StringAssert.Contains("classical estimator", msg);
            msg = PluginLayout.Check(PluginPlatform.WindowsX64, path => false, out fatal);
            Assert.IsFalse(fatal);
            StringAssert.Contains("estimation will be off", msg);
        }
    }

    [TestFixture]
    public class ThirdPartyNoticesTests
    {
        [Test]
        public void NoticesNameTheBundledOnnxRuntimeAndOnlyCratesThatAreInCargoLock()
        {
            var pkg = TestUtil.EnvOrIgnore("ENVLIGHT_PACKAGE_DIR", "run tests/unity/run.sh");
            var root = Path.GetDirectoryName(Path.GetFullPath(pkg.TrimEnd('/')));
            var notices = File.ReadAllText(Path.Combine(pkg, "Third Party Notices.md"));
            var fetch = File.ReadAllText(Path.Combine(root, "scripts/fetch_onnxruntime.sh"));
            var build = File.ReadAllText(Path.Combine(root, "scripts/build_unity_plugins.sh"));
            var ort = System.Text.RegularExpressions.Regex.Match(fetch, "ORT_VERSION=\"([0-9.]+)\"").Groups[1].Value;
            Assert.IsNotEmpty(ort);
            // The plugin build takes ONNX Runtime from fetch_onnxruntime.sh (one pinned version for both).
            StringAssert.Contains("/scripts/fetch_onnxruntime.sh\" --print-path", build, "the plugin build ships fetch_onnxruntime.sh's ONNX Runtime");
            StringAssert.DoesNotContain("ORT_VERSION=", build, "no second pinned ONNX Runtime version");
            StringAssert.Contains("ONNX Runtime " + ort, notices);
            StringAssert.Contains("Copyright (c) Microsoft Corporation", notices);
            var lockText = File.ReadAllText(Path.Combine(root, "Cargo.lock"));
            int rows = 0;
            foreach (System.Text.RegularExpressions.Match m in System.Text.RegularExpressions.Regex.Matches(notices, @"^\| ([a-z0-9_-]+) \| ([0-9][^ |]*) \| ", System.Text.RegularExpressions.RegexOptions.Multiline))
            {
                StringAssert.Contains("name = \"" + m.Groups[1].Value + "\"\nversion = \"" + m.Groups[2].Value + "\"", lockText, "notices list " + m.Groups[1].Value + " " + m.Groups[2].Value);
                rows++;
            }
            Assert.Greater(rows, 50, "the crate table was parsed");
        }
    }

    [TestFixture]
    public class CameraExposureTests
    {
        [Test]
        public void ADurationIsARelativeExposureAndAnythingElseIsUnknown()
        {
            Assert.AreEqual(1f / 60f, CameraExposure.FromExposureDuration(1.0 / 60.0), 1e-9f);
            Assert.AreEqual(0f, CameraExposure.FromExposureDuration(null));
            Assert.AreEqual(0f, CameraExposure.FromExposureDuration(0.0));
            Assert.AreEqual(0f, CameraExposure.FromExposureDuration(-0.01));
            Assert.AreEqual(0f, CameraExposure.FromExposureDuration(double.NaN));
            Assert.AreEqual(0f, CameraExposure.FromExposureDuration(double.PositiveInfinity));
            Assert.AreEqual(0f, CameraExposure.FromExposureDuration(1e300), "beyond float: unknown, never inf");
            Assert.AreEqual(0f, CameraExposure.FromExposureDuration(1e-300), "underflows to 0: unknown");
        }
    }
}
