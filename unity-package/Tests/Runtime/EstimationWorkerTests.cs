using System;
using System.Diagnostics;
using System.Threading;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class EstimationWorkerTests
    {
        /// <summary>A processor that records which thread does what, and can be held inside Process.</summary>
        sealed class Recording : IEstimationProcessor
        {
            public readonly ManualResetEvent Gate = new ManualResetEvent(true);
            public readonly ManualResetEvent Entered = new ManualResetEvent(false);
            public int ProcessThread = -1, ShutdownThread = -1, ReleaseThread = -1, Released = int.MinValue;
            public int Inside, Overlaps, Processed;
            public volatile bool ShutdownDone;
            public void Process(FrameJob job, EstimationOutput output)
            {
                if (Interlocked.Increment(ref Inside) > 1) Interlocked.Increment(ref Overlaps);
                ProcessThread = Thread.CurrentThread.ManagedThreadId;
                Entered.Set();
                Gate.WaitOne();
                output.Status = 0;
                output.UnityShWorld[0] = job.Timestamp > 0 ? (float)job.Timestamp : 1f;
                Interlocked.Increment(ref Processed);
                Interlocked.Decrement(ref Inside);
            }
            public void ReleaseTag(int tag) { Released = tag; ReleaseThread = Thread.CurrentThread.ManagedThreadId; }
            public void Shutdown()
            {
                if (Volatile.Read(ref Inside) != 0) Interlocked.Increment(ref Overlaps);   // must never overlap a Process call
                ShutdownThread = Thread.CurrentThread.ManagedThreadId;
                ShutdownDone = true;
            }
        }

        static FrameJob Job(EstimationWorker w, double t, int tag = 0)
        {
            var j = w.RentJob(16);
            j.Width = 2; j.Height = 2; j.Timestamp = t; j.Tag = tag;
            return j;
        }

        /// <summary>Runs <paramref name="body"/> with a worker over <paramref name="processor"/>, then disposes the worker.</summary>
        static void WithWorker(IEstimationProcessor processor, Action<EstimationWorker> body)
        {
            var w = new EstimationWorker(processor);
            try { body(w); }
            finally { w.Dispose(); }
        }

        /// <summary>Submits one job (<paramref name="t"/>, <paramref name="tag"/>) to a worker over a fresh Recording, waits until it is idle, then runs <paramref name="check"/>.</summary>
        static void AfterOneJob(double t, int tag, Action<Recording, EstimationWorker> check)
        {
            var p = new Recording();
            WithWorker(p, w =>
            {
                w.Submit(Job(w, t, tag));
                Assert.IsTrue(w.WaitIdle(5000));
                check(p, w);
            });
        }

        [Test]
        public void RunsOnItsOwnThreadAndDeliversResultsOnce()
        {
            AfterOneJob(3.25, 7, (p, w) =>
            {
                EstimationOutput o;
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual(7, o.Tag);
                Assert.AreEqual(3.25, o.Timestamp);
                Assert.AreNotEqual(Thread.CurrentThread.ManagedThreadId, p.ProcessThread);
                Assert.AreEqual(w.ManagedThreadId, p.ProcessThread);
                Assert.IsFalse(w.TryTakeResult(out o), "each result is delivered once");
            });
        }

        [Test]
        public void NewerJobReplacesTheWaitingOneAndNeverQueuesUp()
        {
            var p = new Recording();
            p.Gate.Reset();
            WithWorker(p, w =>
            {
                w.Submit(Job(w, 1));                       // starts running, blocks on the gate
                Assert.IsTrue(p.Entered.WaitOne(5000));
                Assert.IsTrue(w.IsBusy(0));
                for (int i = 2; i <= 6; i++) w.Submit(Job(w, i));  // only #6 survives
                Assert.AreEqual(4, w.DroppedJobs);
                p.Gate.Set();
                Assert.IsTrue(w.WaitIdle(5000));
                Assert.AreEqual(2, p.Processed);
                EstimationOutput o;
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual(6.0, o.Timestamp, "the main thread sees the newest result");
            });
        }

        [Test]
        public void DisposeNeverBlocksTheCallerAndShutdownRunsOnTheWorkerAfterTheLastJob()
        {
            // The old worker joined the thread for up to 2 s on the main thread. Now Dispose returns at
            // once even while a (slow) native call is running, and the processor frees its handles on
            // the worker, after that call, never concurrently with it.
            var p = new Recording();
            p.Gate.Reset();
            var w = new EstimationWorker(p);
            w.Submit(Job(w, 1));
            Assert.IsTrue(p.Entered.WaitOne(5000));
            var sw = Stopwatch.StartNew();
            w.Dispose();
            long disposeMs = sw.ElapsedMilliseconds;
            Assert.Less(disposeMs, 50, "Dispose must not wait for the running job");
            Assert.IsFalse(p.ShutdownDone, "no shutdown while the job is still inside the native call");
            Thread.Sleep(50);
            Assert.IsFalse(p.ShutdownDone);
            p.Gate.Set();
            Assert.IsTrue(w.WaitForExit(5000));
            Assert.IsTrue(p.ShutdownDone);
            Assert.IsTrue(w.HasExited);
            Assert.AreEqual(p.ProcessThread, p.ShutdownThread, "Shutdown runs on the worker thread");
            Assert.AreEqual(0, p.Overlaps);
            Assert.Throws<ObjectDisposedException>(() => w.Submit(new FrameJob { Pixels = new byte[4] }));
        }

        [Test]
        public void ReleasedTagsReachTheProcessorOnTheWorker()
        {
            AfterOneJob(1, 42, (p, w) =>
            {
                w.ReleaseTag(42);
                Assert.IsTrue(w.WaitIdle(5000));
                Assert.AreEqual(42, p.Released);
                Assert.AreEqual(w.ManagedThreadId, p.ReleaseThread);
            });
        }

        [Test]
        public void ExceptionsBecomeFailedOutputsAndTheThreadSurvives()
        {
            int n = 0;
            var w = new EstimationWorker(job =>
            {
                if (Interlocked.Increment(ref n) == 1) throw new EnvLightException(EnvLightStatus.InvalidSize, "ENVLIGHT_ERR_INVALID_SIZE", "envlight_estimate", "too small");
                return new EstimationOutput { Status = 0 };
            });
            try
            {
                EstimationOutput o;
                w.Submit(Job(w, 1));
                Assert.IsTrue(w.WaitIdle(5000));
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual((int)EnvLightStatus.InvalidSize, o.Status);
                StringAssert.Contains("too small", o.Error);
                w.Recycle(o);
                w.Submit(Job(w, 2));
                Assert.IsTrue(w.WaitIdle(5000));
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual(0, o.Status);
                Assert.IsNull(o.Error, "a recycled output is cleared");
            }
            finally { w.Dispose(); }
        }

        [Test]
        public void JobsBuffersAndOutputsAreRecycled()
        {
            WithWorker(new Recording(), w =>
            {
                var a = w.RentJob(1024);
                var pixels = a.Pixels;
                w.Submit(a);
                Assert.IsTrue(w.WaitIdle(5000));
                EstimationOutput o1;
                Assert.IsTrue(w.TryTakeResult(out o1));
                w.Recycle(o1);
                var b = w.RentJob(512);
                Assert.AreSame(a, b, "the finished job is reused");
                Assert.AreSame(pixels, b.Pixels, "with its buffer");
                w.Submit(b);
                Assert.IsTrue(w.WaitIdle(5000));
                EstimationOutput o2;
                Assert.IsTrue(w.TryTakeResult(out o2));
                Assert.AreSame(o1, o2, "outputs come from a pool");
            });
        }

        [Test]
        public void PooledJobsAreChosenByBufferSize()
        {
            // Full frames and small crops share the pool: each gets back a buffer of its own size.
            WithWorker(new Recording(), w =>
            {
                var big = w.RentJob(100000); var small = w.RentJob(1000);
                w.ReturnJob(big); w.ReturnJob(small);
                Assert.AreSame(small, w.RentJob(800), "the smallest buffer that fits");
                Assert.AreSame(big, w.RentJob(5000));
                w.ReturnJob(small);
                var grown = w.RentJob(200000);
                Assert.AreSame(small, grown, "nothing fits: the largest job is reused, its buffer grown");
                Assert.GreaterOrEqual(grown.Pixels.Length, 200000);
            });
        }

        [Test]
        public void SteadyStateSubmitAndTakeAllocateNothingOnTheMainThread()
        {
            WithWorker(new Recording(), w =>
            {
                EstimationOutput o;
                for (int i = 0; i < 5; i++)                              // warm the pools
                {
                    w.Submit(Job(w, i + 1));
                    Assert.IsTrue(w.WaitIdle(5000));
                    while (w.TryTakeResult(out o)) w.Recycle(o);
                }
                long before = GC.GetAllocatedBytesForCurrentThread();
                for (int i = 0; i < 50; i++)
                {
                    var j = w.RentJob(16); j.Timestamp = 10 + i;
                    w.Submit(j);
                    w.WaitIdle(5000);
                    while (w.TryTakeResult(out o)) w.Recycle(o);
                }
                long perEstimate = (GC.GetAllocatedBytesForCurrentThread() - before) / 50;
                Assert.AreEqual(0, perEstimate, "bytes allocated per estimate on the submitting thread");
            });
        }

        [Test]
        public void RealNativeEstimatesOnTheWorkerInWorldSpace()
        {
            const int W = 256, H = 192;   // a readback size
            var pool = new EstimatorPool();
            var w = new EstimationWorker(pool);
            try
            {
                var job = w.RentJob(W * H * 4);
                var src = TestUtil.FlipRows(TestUtil.TwoToneFrame(W, H, H / 2, new byte[] { 255, 255, 255 }, new byte[] { 20, 20, 20 }), W, H);
                Buffer.BlockCopy(src, 0, job.Pixels, 0, src.Length);
                // Camera looking straight down (pitch +90 about x): the bright image top now faces world +z.
                var q = TestUtil.AngleAxis(90f, 1, 0, 0);
                job.Width = W; job.Height = H; job.Origin = FrameOrigin.BottomLeft;
                job.Qx = q[0]; job.Qy = q[1]; job.Qz = q[2]; job.Qw = q[3]; job.Timestamp = 1;
                job.Options = new EstimatorOptions { Method = EnvLightMethod.Classical, WorldProbe = false };   // the single-frame geometry
                w.Submit(job);
                Assert.IsTrue(w.WaitIdle(10000));
                EstimationOutput o;
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.IsTrue(o.Succeeded, o.Error);
                Assert.IsTrue(ShPacking.IsFinite(o.UnityShWorld));
                // camera up (0,1,0) rotated by +90 deg about x -> world (0,0,1): the light comes from world +z.
                Assert.Greater(o.LightDirectionWorld[2], 0.5f);
                Assert.Greater(o.UnityShWorld[2], 0f, "z coefficient carries the light");
                Console.WriteLine("native estimate on worker: {0:F2} ms", o.ProcessingMilliseconds);
                Assert.IsNull(o.Coverage, "world probe off: no coverage");
                w.Recycle(o);
                // The same frame on a stream with the world probe (the library default): fused, coverage reported.
                var job2 = w.RentJob(W * H * 4);
                Buffer.BlockCopy(src, 0, job2.Pixels, 0, src.Length);
                job2.Width = W; job2.Height = H; job2.Origin = FrameOrigin.BottomLeft;
                job2.Qx = q[0]; job2.Qy = q[1]; job2.Qz = q[2]; job2.Qw = q[3]; job2.Timestamp = 1; job2.Tag = 5;
                job2.Options = new EstimatorOptions { Method = EnvLightMethod.Classical };
                w.Submit(job2);
                Assert.IsTrue(w.WaitIdle(10000));
                EstimationOutput p;
                Assert.IsTrue(w.TryTakeResult(out p));
                Assert.IsTrue(p.Succeeded, p.Error);
                Assert.IsTrue(p.Coverage > 0f && p.Coverage <= 1f, "the native world probe reports its coverage: " + p.Coverage);
                Assert.AreEqual(1L, p.FramesFused, "one frame fused");
                Assert.IsTrue(ShPacking.IsFinite(p.UnityShWorld));
                w.Recycle(p);
            }
            finally
            {
                w.Dispose();
                Assert.IsTrue(w.WaitForExit(10000));
                Assert.AreEqual(2, pool.HandlesCreated);
                Assert.AreEqual(2, pool.HandlesFreed, "the worker frees the handles it created");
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
            Assert.IsTrue(w.WaitForExit(5000));
            Assert.AreEqual(1, c.start);
            Assert.AreEqual(1, c.end, "thread end hook runs on shutdown");
            Assert.AreEqual(1, c.begin);
            Assert.AreEqual(1, c.finish, "end hook runs even when the processor throws");
        }
    }
}
