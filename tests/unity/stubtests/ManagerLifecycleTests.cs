// EnvLightManager's lifecycle rules, run against the stand-in engine with the real native library.
using System;
using EnvLight;
using NUnit.Framework;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight.StubTests
{
    [TestFixture]
    public class ManagerLifecycleTests : StubFixture
    {
        const int W = 320, H = 240;

        [Test]
        public void DisablingRestoresTheAuthoredAmbientAndLight()
        {
            StubScene.MainCamera();
            var authoredProbe = StubScene.AuthoredAmbient(AmbientMode.Flat, 0.3f);
            var light = StubScene.DirectionalLight(new Color(1f, 0f, 0f, 1f), 2f);
            var authoredRotation = light.transform.rotation;
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H), light);
            Assert.IsTrue(StubScene.RunUntilEstimate(m), m.status);
            Assert.AreEqual(AmbientMode.Skybox, RenderSettings.ambientMode);
            Assert.AreNotEqual(authoredProbe, RenderSettings.ambientProbe, "the estimate was applied");
            Assert.AreNotEqual(new Color(1f, 0f, 0f, 1f), light.color, "the light is driven");
            Assert.IsFalse(light.useColorTemperature, "a colour temperature would tint the estimate again");
            Assert.Less(light.transform.forward.y, -0.5f, "light from the ceiling travels down");

            m.enabled = false;
            Assert.AreEqual(AmbientMode.Flat, RenderSettings.ambientMode);
            Assert.AreEqual(authoredProbe, RenderSettings.ambientProbe);
            Assert.AreEqual(new Color(1f, 0f, 0f, 1f), light.color);
            Assert.AreEqual(2f, light.intensity);
            Assert.IsTrue(light.useColorTemperature);
            Assert.IsTrue(light.transform.rotation == authoredRotation);
            Assert.AreEqual("disabled", m.status);
        }

        [Test]
        public void SwitchingApplyAmbientOffAtRunTimeRestoresTheAmbientAtOnce()
        {
            StubScene.MainCamera();
            var authoredProbe = StubScene.AuthoredAmbient(AmbientMode.Trilight, 0.7f);
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.AreEqual(AmbientMode.Skybox, RenderSettings.ambientMode);
            m.applyAmbient = false;
            Assert.AreEqual(AmbientMode.Trilight, RenderSettings.ambientMode, "restored by the setter, not at disable");
            Assert.AreEqual(authoredProbe, RenderSettings.ambientProbe);
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.AreEqual(authoredProbe, RenderSettings.ambientProbe, "later estimates leave the ambient alone");
            // The inspector writes the serialized field directly: the next Update restores too.
            m.applyAmbient = true;
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.AreEqual(AmbientMode.Skybox, RenderSettings.ambientMode);
            typeof(EnvLightManager).GetField("m_ApplyAmbient", System.Reflection.BindingFlags.NonPublic | System.Reflection.BindingFlags.Instance).SetValue(m, false);
            StubControl.Step();
            Assert.AreEqual(AmbientMode.Trilight, RenderSettings.ambientMode);
        }

        [Test]
        public void WhatTheAppChangedWhileEnvLightWasNotWritingIsWhatGetsRestored()
        {
            StubScene.MainCamera();
            RenderSettings.ambientMode = AmbientMode.Flat;
            var light = StubScene.DirectionalLight(new Color(1f, 0f, 0f, 1f), 2f);
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H), light);
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            m.applyAmbient = false;                      // ambient back to Flat...
            RenderSettings.ambientMode = AmbientMode.Trilight;   // ...then the app changes it
            m.applyAmbient = true;
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            m.enabled = false;
            Assert.AreEqual(AmbientMode.Trilight, RenderSettings.ambientMode, "the ambient the app set last, not the first capture");
            light.color = new Color(0f, 0f, 1f, 1f);      // changed while the manager is off
            m.enabled = true;
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            m.enabled = false;
            Assert.AreEqual(new Color(0f, 0f, 1f, 1f), light.color, "re-enabling captures the light afresh");
        }

        [Test]
        public void ALightAssignedAtRunTimeIsGivenBackItsOwnAuthoredState()
        {
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            var blue = StubScene.DirectionalLight(new Color(0.2f, 0.3f, 1f, 1f), 0.7f);
            m.mainLight = blue;                           // captured here, not black at restore
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.AreNotEqual(0.7f, blue.intensity, "driven");
            var green = StubScene.DirectionalLight(new Color(0f, 1f, 0f, 1f), 3f);
            m.mainLight = green;
            Assert.AreEqual(new Color(0.2f, 0.3f, 1f, 1f), blue.color, "the previous light is given back when replaced");
            Assert.AreEqual(0.7f, blue.intensity);
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            m.enabled = false;
            Assert.AreEqual(new Color(0f, 1f, 0f, 1f), green.color);
            Assert.AreEqual(3f, green.intensity);
            Assert.AreEqual(new Color(0.2f, 0.3f, 1f, 1f), blue.color);
        }

        [Test]
        public void OnlyOneManagerDrivesTheLightingAndTheOtherTakesOverLater()
        {
            StubScene.MainCamera();
            Assert.IsTrue(Attribute.IsDefined(typeof(EnvLightManager), typeof(DisallowMultipleComponent)));
            var tex = StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H);
            RenderSettings.ambientMode = AmbientMode.Flat;
            var first = StubScene.Manager(tex, null, "first");
            Assert.IsNull(first.gameObject.AddComponent<EnvLightManager>(), "a second manager on the same object is refused (DisallowMultipleComponent)");
            var second = StubScene.Manager(tex, null, "second");
            Assert.AreSame(first, EnvLightManager.active);
            Assert.IsFalse(second.isActiveManager);
            StringAssert.StartsWith("inactive", second.status);
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Error, "more than one EnvLightManager"));
            Assert.IsTrue(StubScene.RunUntilEstimate(first));
            Assert.IsFalse(second.currentEstimate.HasValue, "the waiting manager applies nothing");
            for (int i = 0; i < 10; i++) StubControl.Step();
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Error, "more than one EnvLightManager"), "logged once");

            first.enabled = false;                        // restores Flat
            Assert.AreEqual(AmbientMode.Flat, RenderSettings.ambientMode);
            Assert.IsTrue(StubScene.RunUntilEstimate(second));
            Assert.AreSame(second, EnvLightManager.active);
            second.enabled = false;
            Assert.AreEqual(AmbientMode.Flat, RenderSettings.ambientMode, "the second captured the authored state after the first restored it");
        }

        [Test]
        public void AFrameSourceThatThrowsDoesNotStopEstimation()
        {
            StubScene.MainCamera();
            var tex = StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H);
            var go = new GameObject("EnvLight");
            go.SetActive(false);
            var src = go.AddComponent<ThrowingOnceSource>();
            src.texture = tex;
            var m = go.AddComponent<EnvLightManager>();
            m.frameSource = src;
            m.method = EnvLightManager.EstimatorMethod.Classical;
            go.SetActive(true);
            Assert.IsTrue(StubScene.RunUntilEstimate(m), "the capture after the exception works (the in-flight flag was cleared)");
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Warning, "InvalidOperationException"));
            Assert.GreaterOrEqual(src.Calls, 2);
        }

        [Test]
        public void ALostReadbackIsAbandonedAfterTheTimeout()
        {
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            StubControl.Step();                           // first capture: a readback is requested...
            Assert.Greater(StubControl.pendingReadbacks, 0);
            StubControl.DropReadbacks();                  // ...and its callback never comes
            for (int i = 0; i < 30; i++) StubControl.Step(0.05f);
            Assert.AreEqual(0, StubControl.pendingReadbacks, "no new capture while one is (presumed) in flight");
            StubControl.Step(1.0f);                       // > 2 s since the capture started
            StubControl.Step(0.05f);
            Assert.Greater(StubControl.pendingReadbacks, 0, "capturing again after the timeout");
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Warning, "did not complete"));
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
        }

        [Test]
        public void AFailedReadbackIsLoggedOnceAndTheNextFrameIsEstimated()
        {
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            StubControl.Step();
            Assert.AreEqual(1, StubControl.FailReadbacks());
            Assert.IsTrue(StubScene.RunUntilEstimate(m));
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Warning, "AsyncGPUReadback failed"));
            Assert.AreEqual(0, StubControl.liveTemporaryRenderTextures, "every temporary render texture went back to the pool");
        }

        [Test]
        public void SubmittingCpuFramesAllocatesNothingInSteadyState()
        {
            // The CPU path of a frame (AR Foundation): copy into a pooled job and hand it to the worker.
            StubScene.MainCamera();
            var m = StubScene.Manager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            var px = new Unity.Collections.NativeArray<byte>(StubScene.CeilingFrame(W, H, H / 3), Unity.Collections.Allocator.None);
            var sink = (IEnvLightFrameSink)m;
            var info = new EnvLightFrameInfo { cameraRotation = Quaternion.identity, timestamp = 1 };
            // Warm-up reaches the pool's largest steady state (one job estimating, one pending, one being
            // filled): bursts after a pause, so the worker is busy while later frames arrive, however the
            // worker thread happens to be scheduled on a loaded machine.
            for (int r = 0; r < 6; r++)
            {
                System.Threading.Thread.Sleep(10);
                for (int i = 0; i < 4; i++) { info.timestamp += 1; sink.SubmitPixels(px, W, H, false, info); }
            }
            // The warm-up cannot force that state: it needs a burst to arrive while the worker is inside
            // an estimate, which the machine's scheduling decides (CI once saw the third job allocated
            // inside the measured frames: 307,320 bytes, one 320x240 RGBA buffer and its job). So the
            // claim is measured as what it is: a per-frame allocation would show in every round of 50
            // frames, the pool's growth to its bound (at most 3 jobs for one stream) in at most 2 rounds,
            // each time a whole frame buffer.
            long frameBytes = (long)W * H * 4;
            int allocatingRounds = 0;
            var rounds = new System.Collections.Generic.List<long>();
            for (int round = 0; round < 10; round++)
            {
                long before = GC.GetAllocatedBytesForCurrentThread();
                for (int i = 0; i < 50; i++) { info.timestamp += 1; sink.SubmitPixels(px, W, H, false, info); }
                long bytes = GC.GetAllocatedBytesForCurrentThread() - before;
                rounds.Add(bytes);
                if (bytes == 0) continue;
                allocatingRounds++;
                Assert.GreaterOrEqual(bytes, frameBytes, "managed bytes for 50 submitted frames: only a pooled frame buffer may be allocated (rounds: " + string.Join(", ", rounds) + ")");
            }
            Assert.LessOrEqual(allocatingRounds, 2, "managed bytes per round of 50 submitted frames: " + string.Join(", ", rounds));
        }

        [Test]
        public void NoFrameSourceOrMissingNativeLibraryKeepTheAuthoredLighting()
        {
            StubScene.MainCamera();
            RenderSettings.ambientMode = AmbientMode.Flat;
            var go = new GameObject("EnvLight");
            var m = go.AddComponent<EnvLightManager>();
            for (int i = 0; i < 5; i++) StubControl.Step();
            Assert.AreEqual("no frame source", m.status);
            Assert.AreEqual(1, StubControl.CountLogs(LogType.Warning, "no frame source"));
            Assert.AreEqual(AmbientMode.Flat, RenderSettings.ambientMode);
        }
    }

    /// <summary>A texture source whose first acquisition throws (a buggy custom source).</summary>
    public class ThrowingOnceSource : MonoBehaviour, IEnvLightFrameSource
    {
        public Texture texture;
        public int Calls;
        public bool isAvailable { get { return true; } }
        public string unavailableReason { get { return null; } }
        public bool TryAcquireFrame(IEnvLightFrameSink sink)
        {
            if (++Calls == 1) throw new InvalidOperationException("camera not ready");
            sink.SubmitTexture(texture, new EnvLightFrameInfo { timestamp = Time.realtimeSinceStartupAsDouble });
            return true;
        }
    }
}
