// Helpers for the tests that run the package's Unity-side classes against the stand-in engine
// (tests/unity/stubs, behaviour documented there). Not part of the package.
using System;
using System.Reflection;
using EnvLight;
using NUnit.Framework;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight.StubTests
{
    public abstract class StubFixture
    {
        [SetUp]
        public void FreshEngine()
        {
            StubControl.Reset();
            // What Unity does at SubsystemRegistration with domain reload off: the manager's statics start clean.
            typeof(EnvLightManager).GetMethod("ResetStatics", BindingFlags.NonPublic | BindingFlags.Static).Invoke(null, null);
            // A player build has the package's Resources: the linear-light downscale shader (as its C# model).
            LinearDownsampleModel.Install();
        }

        [TearDown]
        public void DestroyEverything() { StubControl.Reset(); }
    }

    internal sealed class CapturingSink : IEnvLightFrameSink
    {
        public int Textures, Pixels, Fails;
        public Texture LastTexture;
        public EnvLightFrameInfo LastInfo;
        public int LastWidth, LastHeight, LastThread;
        public byte LastFirstByte;
        public string LastFailure;
        public int MaxSide = 256;
        public int maxFrameSide { get { return MaxSide; } }
        public void SubmitTexture(Texture texture, EnvLightFrameInfo info) { Textures++; LastTexture = texture; LastInfo = info; }
        public void SubmitPixels(Unity.Collections.NativeArray<byte> rgba, int width, int height, bool bottomLeftOrigin, EnvLightFrameInfo info)
        {
            Pixels++; LastInfo = info; LastWidth = width; LastHeight = height; LastFirstByte = rgba[0];
            LastThread = System.Threading.Thread.CurrentThread.ManagedThreadId;
        }
        public void Fail(string reason) { Fails++; LastFailure = reason; }
    }

    internal static class StubScene
    {
        /// <summary>RGBA8, top row first: the top <paramref name="brightRows"/> rows bright (a ceiling light), the rest dim.</summary>
        public static byte[] CeilingFrame(int w, int h, int brightRows, byte bright = 255, byte dim = 30)
        {
            var px = new byte[w * h * 4];
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++)
                {
                    byte v = y < brightRows ? bright : dim;
                    int o = (y * w + x) * 4; px[o] = v; px[o + 1] = v; px[o + 2] = v; px[o + 3] = 255;
                }
            return px;
        }

        /// <summary>RGBA8, top row first: a bright lamp covering the RIGHT <paramref name="fraction"/> of the image.</summary>
        public static byte[] LampOnTheRight(int w, int h, float fraction = 0.25f)
        {
            var px = new byte[w * h * 4];
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++)
                {
                    byte v = x >= w * (1f - fraction) ? (byte)255 : (byte)25;
                    int o = (y * w + x) * 4; px[o] = v; px[o + 1] = v; px[o + 2] = v; px[o + 3] = 255;
                }
            return px;
        }

        public static Texture2D Texture(byte[] topDown, int w, int h, bool linearFormat = false)
        {
            var t = new Texture2D(w, h, TextureFormat.RGBA32, false, linearFormat);
            StubControl.SetTexelsTopDown(t, topDown, w, h);
            return t;
        }

        public static Camera MainCamera()
        {
            var go = new GameObject("Main Camera");
            go.tag = "MainCamera";
            return go.AddComponent<Camera>();
        }

        public static Light DirectionalLight(Color color, float intensity)
        {
            var l = new GameObject("Directional Light").AddComponent<Light>();
            l.color = color;
            l.intensity = intensity;
            l.useColorTemperature = true;
            l.transform.rotation = Quaternion.Euler(50f, -30f, 0f);
            return l;
        }

        /// <summary>
        /// A manager with a TextureFrameSource on <paramref name="texture"/>, classical estimator, on an
        /// INACTIVE GameObject: configure it, then <c>m.gameObject.SetActive(true)</c> (OnEnable), as a scene would.
        /// </summary>
        public static EnvLightManager InactiveManager(Texture texture, string name = "EnvLight")
        {
            var go = new GameObject(name);
            go.SetActive(false);                                   // configure before OnEnable, as a scene would
            var src = go.AddComponent<TextureFrameSource>();
            src.texture = texture;
            var m = go.AddComponent<EnvLightManager>();
            m.frameSource = src;
            m.method = EnvLightManager.EstimatorMethod.Classical;
            return m;
        }

        /// <summary>A manager with a TextureFrameSource on <paramref name="texture"/>, classical estimator, enabled.</summary>
        public static EnvLightManager Manager(Texture texture, Light light = null, string name = "EnvLight")
        {
            var m = InactiveManager(texture, name);
            m.mainLight = light;
            m.smoothingHalfLife = 0f;
            m.gameObject.SetActive(true);
            return m;
        }

        /// <summary>Authored ambient lighting (<paramref name="mode"/>, a probe of DC <paramref name="dc"/>) for a test to restore; returns the probe.</summary>
        public static SphericalHarmonicsL2 AuthoredAmbient(AmbientMode mode, float dc)
        {
            RenderSettings.ambientMode = mode;
            var probe = Probe(dc);
            RenderSettings.ambientProbe = probe;
            return probe;
        }

        public static bool RunUntilEstimate(EnvLightManager m, int timeoutMs = 15000)
        {
            double? before = m.currentEstimate.HasValue ? m.currentEstimate.Value.timestamp : null;
            return StubControl.StepUntil(() => m.currentEstimate.HasValue && m.currentEstimate.Value.timestamp != before, timeoutMs);
        }

        public static SphericalHarmonicsL2 Probe(float dc)
        {
            var sh = new SphericalHarmonicsL2();
            for (int c = 0; c < 3; c++) { sh[c, 0] = dc; sh[c, 2] = 0.1f * (c + 1); }
            return sh;
        }

        public static float[] Rendered(Light l, LightIntensityMode mode)
        {
            var lin = new float[3];
            LightEncoding.Decode(new[] { l.color.r, l.color.g, l.color.b }, l.intensity, mode, lin);
            return lin;
        }
    }
}
