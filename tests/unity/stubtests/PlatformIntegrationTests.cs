// Platform behaviour of the Unity-side classes under the stand-in engine: ONNX Runtime's path on
// Android and a loud fallback, Quest permission checks, probe-target streams, the main-thread sink,
// and the engine modules the package declares.
using System;
using System.IO;
using System.Text.RegularExpressions;
using System.Threading;
using EnvLight;
using Meta.XR;
using NUnit.Framework;
using UnityEngine;

namespace EnvLight.StubTests
{
    [TestFixture]
    public class PlatformIntegrationTests : StubFixture
    {
        const int W = 160, H = 120;

        [Test]
        public void OnAndroidOnnxRuntimeIsLookedForInTheAppsNativeLibraryDirectoryAndAFallbackIsLoud()
        {
            // An APK whose native libraries were not extracted: libonnxruntime.so is not in nativeLibraryDir.
            StubControl.platform = RuntimePlatform.Android;
            StubControl.dataPath = "/data/app/~~envlight-test/com.example-1/base.apk";
            StubScene.MainCamera();
            var m = StubScene.InactiveManager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            m.method = EnvLightManager.EstimatorMethod.LibraryDefault;
            m.gameObject.SetActive(true);
            Assert.AreEqual("/data/app/~~envlight-test/com.example-1/lib/arm64/libonnxruntime.so", m.onnxRuntimePath,
                "an absolute path for envlight_config.runtime_path, not the library's /proc/self/maps guess");
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Warning, "extractNativeLibs"), "said at once, with the fix");
            Assert.IsTrue(StubScene.RunUntilEstimate(m), m.status);
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.IsTrue(m.currentEstimate.Value.usedClassicalFallback, "every estimate carries the fallback flag");
            Assert.IsTrue(m.isUsingClassicalFallback);
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Warning, "using the classical (model-free) estimator"), "warned once");
            StringAssert.Contains("libonnxruntime.so", StubControl.Logs.Find(l => l.Value.Contains("model-free")).Value, "naming the path it tried");
            Assert.AreEqual(0, StubControl.CountLogs(LogType.Error, null));
        }

        [Test]
        public void OffAndroidTheLibraryKeepsItsOwnLookup()
        {
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            Assert.IsNull(m.onnxRuntimePath);
            Assert.AreEqual(0, StubControl.CountLogs(LogType.Warning, "extractNativeLibs"));
        }

        [Test]
        public void TheQuestSourceChecksTheCameraPermissionOnceNotEveryFrame()
        {
            // The finding: two JNI permission checks per frame. Built as for the Quest (UNITY_ANDROID), the source
            // asks once at Start and then follows the request's answer; MRUK only plays once it is granted.
            var go = new GameObject("pca");
            var access = go.AddComponent<PassthroughCameraAccess>();
            var src = go.AddComponent<PassthroughCameraFrameSource>();
            src.cameraAccess = access;
            StubScene.MainCamera();
            var m = new GameObject("EnvLight").AddComponent<EnvLightManager>();
            m.frameSource = src;
            for (int i = 0; i < 100; i++) StubControl.Step();
            Assert.AreEqual(1, StubControl.permissionChecks, "one check in 100 frames");
            Assert.AreEqual(1, StubControl.pendingPermissionRequests, "and one request");
            StringAssert.Contains("waiting for the headset camera permission", src.unavailableReason);
            StubControl.AnswerPermissionRequests(false);
            StringAssert.Contains("denied", src.unavailableReason);
            var tex = StubScene.Texture(StubScene.CeilingFrame(64, 48, 10), 64, 48);
            for (int i = 0; i < 30; i++)
            {
                access.StubQueueImage(tex, new DateTime(2026, 1, 1, 0, 0, 0, DateTimeKind.Utc).AddMilliseconds(33 * i), new Pose(Vector3.zero, Quaternion.identity));
                StubControl.Step();
            }
            Assert.IsTrue(src.isAvailable, "granted later in the settings: MRUK plays, so frames flow");
            Assert.AreEqual(1, StubControl.permissionChecks, "still one check");
        }

        [Test]
        public void ProbeTargetsGetTheirOwnStreamsWithoutGetInstanceId()
        {
            var a = GameObject.CreatePrimitive(PrimitiveType.Cube).AddComponent<EnvLightProbeTarget>();
            var b = GameObject.CreatePrimitive(PrimitiveType.Cube).AddComponent<EnvLightProbeTarget>();
            var tag = typeof(EnvLightProbeTarget).GetProperty("jobTag", System.Reflection.BindingFlags.Instance | System.Reflection.BindingFlags.NonPublic);
            int ta = (int)tag.GetValue(a, null), tb = (int)tag.GetValue(b, null);
            Assert.AreNotEqual(StreamTags.Global, ta);
            Assert.AreNotEqual(StreamTags.Global, tb);
            Assert.AreNotEqual(ta, tb);
            Assert.AreEqual(ta, (int)tag.GetValue(a, null), "stable for the life of the target");
        }

        [Test]
        public void TheSinkRefusesFramesFromAnotherThread()
        {
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            var sink = (IEnvLightFrameSink)m;
            var px = new Unity.Collections.NativeArray<byte>(StubScene.CeilingFrame(W, H, H / 3), Unity.Collections.Allocator.None);
            Exception thrown = null;
            var t = new Thread(() =>
            {
                try { sink.SubmitPixels(px, W, H, false, new EnvLightFrameInfo { timestamp = 1 }); sink.Fail("x"); }
                catch (Exception e) { thrown = e; }
            });
            t.Start(); t.Join();
            Assert.IsNull(thrown, "refused, not thrown into the caller's thread");
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Error, "SubmitPixels was called from a worker thread"));
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Error, "Fail was called from a worker thread"));
            Assert.AreEqual(0, m.droppedFrames);
            Assert.AreEqual(256, sink.maxFrameSide, "the manager's readback size");
        }

        [Test]
        public void PackageJsonDeclaresTheEngineModulesTheCodeUses()
        {
            var pkg = Environment.GetEnvironmentVariable("ENVLIGHT_PACKAGE_DIR");
            if (string.IsNullOrEmpty(pkg)) Assert.Ignore("ENVLIGHT_PACKAGE_DIR not set");
            var manifest = File.ReadAllText(Path.Combine(pkg, "package.json"));
            var code = "";
            foreach (var f in Directory.GetFiles(pkg, "*.cs", SearchOption.AllDirectories)) if (!f.Contains("/Tests/")) code += File.ReadAllText(f);
            // API -> the built-in package of the engine module that holds it (UnityCsReference: Modules/<name>).
            var uses = new[]
            {
                new[] { @"UnityWebRequest", "com.unity.modules.unitywebrequest" },
                new[] { @"UnityEngine\.Android|AndroidJava(Class|Object)", "com.unity.modules.androidjni" },
                new[] { @"WebCamTexture", "com.unity.modules.audio" },
                new[] { @"EditorGUILayout|GUILayout\.", "com.unity.modules.imgui" },
                new[] { @"\bCollider\b", "com.unity.modules.physics" },
            };
            foreach (var u in uses)
            {
                Assert.IsTrue(Regex.IsMatch(code, u[0]), "the package uses " + u[0]);
                StringAssert.Contains("\"" + u[1] + "\": \"1.0.0\"", manifest, "so package.json depends on " + u[1]);
            }
        }
    }
}
