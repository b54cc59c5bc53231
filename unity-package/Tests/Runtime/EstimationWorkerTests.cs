using System;
using System.Threading;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class EstimationWorkerTests
    {
        [Test]
        public void RunsOnItsOwnThreadAndDeliversResults()
        {
            int mainThread = Thread.CurrentThread.ManagedThreadId;
            int workerThread = -1;
            using (var w = new EstimationWorker(job => { workerThread = Thread.CurrentThread.ManagedThreadId; return new EstimationOutput { Status = 0 }; }))
            {
                var buf = w.RentBuffer(16);
                w.Submit(new FrameJob { Pixels = buf, Width = 2, Height = 2, Timestamp = 3.25, Tag = 7 });
                Assert.IsTrue(w.WaitIdle(5000));
                EstimationOutput o;
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual(7, o.Tag);
                Assert.AreEqual(3.25, o.Timestamp);
                Assert.AreNotEqual(mainThread, workerThread);
                Assert.IsFalse(w.TryTakeResult(out o), "each result is delivered once");
            }
        }

        [Test]
        public void NewerJobReplacesTheWaitingOneAndNeverQueuesUp()
        {
            var gate = new ManualResetEvent(false);
            int processed = 0;
            double lastTimestamp = -1;
            using (var w = new EstimationWorker(job => { gate.WaitOne(); Interlocked.Increment(ref processed); lastTimestamp = job.Timestamp; return new EstimationOutput(); }))
            {
                w.Submit(new FrameJob { Pixels = new byte[4], Timestamp = 0 });   // starts running, blocks on the gate
                Thread.Sleep(100);
                Assert.IsTrue(w.IsBusy(0));
                for (int i = 1; i <= 5; i++) w.Submit(new FrameJob { Pixels = new byte[4], Timestamp = i });  // only #5 survives
                Assert.AreEqual(4, w.DroppedJobs);
                gate.Set();
                Assert.IsTrue(w.WaitIdle(5000));
                Assert.AreEqual(2, processed);
                Assert.AreEqual(5.0, lastTimestamp);
                EstimationOutput o;
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual(5.0, o.Timestamp, "the main thread sees the newest result");
            }
        }

        [Test]
        public void ExceptionsBecomeFailedOutputsAndTheThreadSurvives()
        {
            int n = 0;
            using (var w = new EstimationWorker(job =>
            {
                if (Interlocked.Increment(ref n) == 1) throw new EnvLightException(EnvLightStatus.InvalidSize, "ENVLIGHT_ERR_INVALID_SIZE", "envlight_estimate", "too small");
                return new EstimationOutput { Status = 0 };
            }))
            {
                EstimationOutput o;
                w.Submit(new FrameJob { Pixels = new byte[4] });
                Assert.IsTrue(w.WaitIdle(5000));
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual((int)EnvLightStatus.InvalidSize, o.Status);
                StringAssert.Contains("too small", o.Error);
                w.Submit(new FrameJob { Pixels = new byte[4] });
                Assert.IsTrue(w.WaitIdle(5000));
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual(0, o.Status);
            }
        }

        [Test]
        public void BuffersAreRecycled()
        {
            using (var w = new EstimationWorker(job => new EstimationOutput()))
            {
                var a = w.RentBuffer(1024);
                w.Submit(new FrameJob { Pixels = a });
                Assert.IsTrue(w.WaitIdle(5000));
                var b = w.RentBuffer(512);
                Assert.AreSame(a, b, "the finished job's buffer is reused");
            }
        }

        [Test]
        public void RealNativeEstimatesOnTheWorker()
        {
            const int W = 256, H = 192;   // the size the Unity layer reads back
            using (var h = EstimatorHandle.Create(new EstimatorOptions { Method = EnvLightMethod.Classical }))
            using (var w = new EstimationWorker(job => NativeEstimator.Process(h, job)))
            {
                var px = w.RentBuffer(W * H * 4);
                var src = TestUtil.FlipRows(TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 255, 255 }, new byte[] { 20, 20, 20 }), W, H);
                Buffer.BlockCopy(src, 0, px, 0, src.Length);
                // Camera looking straight down (pitch +90 about x): the bright image top now faces world +z.
                var q = QuaternionMath.AngleAxis(90f, 1, 0, 0);
                w.Submit(new FrameJob { Pixels = px, Width = W, Height = H, Origin = FrameOrigin.BottomLeft, Qx = q[0], Qy = q[1], Qz = q[2], Qw = q[3], Timestamp = 1 });
                Assert.IsTrue(w.WaitIdle(10000));
                EstimationOutput o;
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.IsTrue(o.Succeeded, o.Error);
                Assert.IsTrue(ShPacking.IsFinite(o.UnityShWorld));
                // camera up (0,1,0) rotated by +90 deg about x -> world (0,0,1): the light comes from world +z.
                Assert.Greater(o.LightDirectionWorld[2], 0.5f);
                Assert.Greater(o.UnityShWorld[2], 0f, "z coefficient carries the light");
                Console.WriteLine("native estimate on worker: {0:F2} ms", o.ProcessingMilliseconds);
            }
        }
    }
}

namespace EnvLight.Tests
{
    using System.Threading;
    using NUnit.Framework;

    [TestFixture]
    public class EstimationWorkerInstrumentationTests
    {
        sealed class Counting : IWorkerInstrumentation
        {
            public int start, end, begin, finish;
            public void OnThreadStart() { Interlocked.Increment(ref start); }
            public void OnThreadEnd() { Interlocked.Increment(ref end); }
            public void BeginProcess() { Interlocked.Increment(ref begin); }
            public void EndProcess() { Interlocked.Increment(ref finish); }
        }

        [Test]
        public void HooksBracketTheThreadAndEachJob()
        {
            var c = new Counting();
            var w = new EstimationWorker(job => { throw new System.InvalidOperationException("boom"); }, c);
            w.Submit(new FrameJob { Pixels = new byte[4] });
            Assert.IsTrue(w.WaitIdle(5000));
            w.Dispose();
            Assert.AreEqual(1, c.start);
            Assert.AreEqual(1, c.end, "thread end hook runs on shutdown");
            Assert.AreEqual(1, c.begin);
            Assert.AreEqual(1, c.finish, "end hook runs even when the processor throws");
        }
    }
}
