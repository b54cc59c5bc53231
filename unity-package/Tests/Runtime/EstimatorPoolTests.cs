// The worker-side pool of native estimators: one per stream, created and freed on the worker.
using System;
using System.Threading;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class EstimatorPoolTests
    {
        const int W = 64, H = 48;

        static FrameJob Job(byte[] px, int tag, double t, EstimatorOptions o)
        {
            return new FrameJob { Pixels = px, Width = W, Height = H, Origin = FrameOrigin.TopLeft, Tag = tag, Timestamp = t, Options = o };
        }

        [Test]
        public void StreamsHaveTheirOwnSmoothingSoCropsNeverDisturbTheGlobalEstimate()
        {
            // Single-frame streams (no world probe), so a repeated frame is the filter's fixed point.
            var main = new EstimatorOptions { Method = EnvLightMethod.Classical, SmoothingHalfLifeSeconds = 0.5f, WorldProbe = false };
            var bright = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 255, 255 }, new byte[] { 60, 60, 60 });
            var black = new byte[W * H * 4];
            var pool = new EstimatorPool();
            var o = new EstimationOutput();
            pool.Process(Job(bright, 0, 0.0, main), o);
            float dc0 = o.UnityShWorld[0];
            // a target's (black) crops on their own stream...
            for (int i = 1; i <= 5; i++) pool.Process(Job(black, 17, 0.1 * i, main), o);
            // ...leave the global stream's filter where it was
            pool.Process(Job(bright, 0, 0.6, main), o);
            Assert.AreEqual(dc0, o.UnityShWorld[0], 1e-5f);
            Assert.AreEqual(2, pool.LiveStreams);
            pool.ReleaseTag(17);
            Assert.AreEqual(1, pool.LiveStreams);
            pool.Shutdown();
            Assert.AreEqual(2, pool.HandlesCreated);
            Assert.AreEqual(2, pool.HandlesFreed);
        }

        [Test]
        public void ChangedOptionsRecreateTheEstimatorSameOptionsReuseIt()
        {
            int created = 0;
            var pool = new EstimatorPool(opt => { created++; return EstimatorHandle.Create(opt); });
            var px = TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 200, 200, 200 }, new byte[] { 50, 50, 50 });
            var o = new EstimationOutput();
            var a = new EstimatorOptions { Method = EnvLightMethod.Classical, HorizontalFovDegrees = 60f };
            pool.Process(Job(px, 0, 1, a), o);
            pool.Process(Job(px, 0, 2, a.Clone()), o);             // equal config, other instance
            Assert.AreEqual(1, created);
            pool.Process(Job(px, 0, 3, new EstimatorOptions { Method = EnvLightMethod.Classical, HorizontalFovDegrees = 90f }), o);
            Assert.AreEqual(2, created, "a new field of view (e.g. from the camera intrinsics) recreates the estimator");
            Assert.IsTrue(o.Succeeded);
            pool.Shutdown();
        }

        [Test]
        public void CreationFailureIsFatalForTheGlobalStreamAndNotRetriedEveryFrame()
        {
            int created = 0;
            var pool = new EstimatorPool(opt => { created++; return EstimatorHandle.Create(opt); });
            var px = new byte[W * H * 4];
            var o = new EstimationOutput();
            var bad = new EstimatorOptions { IntraOpThreads = 0 };
            pool.Process(Job(px, 0, 1, bad), o);
            Assert.IsTrue(o.Fatal);
            StringAssert.Contains("could not be created", o.Error);
            o = new EstimationOutput();
            pool.Process(Job(px, 5, 1, bad), o);
            Assert.IsFalse(o.Fatal, "a failing target stream does not stop the global estimate");
            Assert.IsFalse(o.Succeeded);
            pool.Process(Job(px, 0, 2, bad), new EstimationOutput());
            Assert.AreEqual(2, created, "one attempt per stream and configuration");
            pool.Shutdown();
        }

        [Test]
        public void OnTheWorkerHandlesLiveAndDieOnTheWorkerThread()
        {
            int createThread = -1;
            var pool = new EstimatorPool(opt => { createThread = Thread.CurrentThread.ManagedThreadId; return EstimatorHandle.Create(opt); });
            var w = new EstimationWorker(pool);
            var job = w.RentJob(W * H * 4);
            job.Width = W; job.Height = H; job.Timestamp = 1; job.Options = new EstimatorOptions { Method = EnvLightMethod.Classical };
            w.Submit(job);
            Assert.IsTrue(w.WaitIdle(10000));
            Assert.AreEqual(w.ManagedThreadId, createThread);
            Assert.AreNotEqual(Thread.CurrentThread.ManagedThreadId, createThread);
            w.Dispose();
            Assert.IsTrue(w.WaitForExit(10000));
            Assert.AreEqual(pool.HandlesCreated, pool.HandlesFreed, "every handle freed, by the worker, at exit");
        }
    }
}
