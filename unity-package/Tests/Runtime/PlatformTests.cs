// Platform rules of the Unity layer that are pure logic: where ONNX Runtime is on Android, the worker
// thread's stack, the stream tags of probe targets.
using System;
using System.Collections.Generic;
using System.IO;
using System.Text.RegularExpressions;
using System.Threading;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class OnnxRuntimeLocationTests
    {
        [Test]
        public void TheAndroidRuntimeIsTheFileInTheAppsNativeLibraryDirectory()
        {
            Assert.AreEqual("/data/app/~~q/com.example-x/lib/arm64/libonnxruntime.so",
                OnnxRuntimeLocation.AndroidRuntimePath("/data/app/~~q/com.example-x/lib/arm64"));
            Assert.AreEqual("/data/app/x/lib/arm64/libonnxruntime.so", OnnxRuntimeLocation.AndroidRuntimePath("/data/app/x/lib/arm64/"));
            Assert.IsNull(OnnxRuntimeLocation.AndroidRuntimePath("lib/arm64"), "relative: the native library refuses it, so it is never handed over");
            Assert.IsNull(OnnxRuntimeLocation.AndroidRuntimePath(""));
            Assert.IsNull(OnnxRuntimeLocation.AndroidRuntimePath(null));
        }

        [Test]
        public void WithoutJniTheDirectoryFollowsAndroidsLayoutBesideTheApk()
        {
            Assert.AreEqual("/data/app/~~q/com.example-x/lib/arm64",
                OnnxRuntimeLocation.NativeLibraryDirFromApk("/data/app/~~q/com.example-x/base.apk"));
            Assert.IsNull(OnnxRuntimeLocation.NativeLibraryDirFromApk("jar:file:///data/app/x/base.apk!/assets"), "not a file path");
            Assert.IsNull(OnnxRuntimeLocation.NativeLibraryDirFromApk("/stub/Data"), "not an APK (the Editor, a desktop player)");
            Assert.IsNull(OnnxRuntimeLocation.NativeLibraryDirFromApk(null));
        }

        [Test]
        public void AMissingRuntimeIsExplainedAndAPresentOneIsNot()
        {
            Assert.IsNull(OnnxRuntimeLocation.AndroidMissingRuntimeHint("/data/app/x/lib/arm64/libonnxruntime.so", true));
            var hint = OnnxRuntimeLocation.AndroidMissingRuntimeHint("/data/app/x/lib/arm64/libonnxruntime.so", false);
            StringAssert.Contains("/data/app/x/lib/arm64/libonnxruntime.so", hint);
            StringAssert.Contains("extractNativeLibs", hint, "the fix is named");
            StringAssert.Contains("classical", OnnxRuntimeLocation.AndroidMissingRuntimeHint(null, false));
        }
    }

    [TestFixture]
    public class WorkerStackTests
    {
        sealed class Nothing : IEstimationProcessor
        {
            public void Process(FrameJob job, EstimationOutput output) { }
            public void ReleaseTag(int tag) { }
            public void Shutdown() { }
        }

        [Test]
        public void TheMinimumIsTheHeadersAndTheWorkersStackIsExplicitAndLarger()
        {
            var header = Environment.GetEnvironmentVariable("ENVLIGHT_HEADER");
            if (!string.IsNullOrEmpty(header))
            {
                var m = Regex.Match(File.ReadAllText(header), @"#define ENVLIGHT_MIN_THREAD_STACK_BYTES \((\d+) \* (\d+)\)");
                Assert.IsTrue(m.Success, "the header defines ENVLIGHT_MIN_THREAD_STACK_BYTES");
                Assert.AreEqual(long.Parse(m.Groups[1].Value) * long.Parse(m.Groups[2].Value), Native.MinThreadStackBytes);
            }
            Assert.GreaterOrEqual(EstimationWorker.DefaultStackBytes, Native.MinThreadStackBytes);
            var w = new EstimationWorker(new Nothing());
            try { Assert.AreEqual(EstimationWorker.DefaultStackBytes, w.StackBytes); }
            finally { w.Dispose(); Assert.IsTrue(w.WaitForExit(5000)); }
        }

        [Test]
        public void AStackBelowTheLibrarysMinimumIsRefused()
        {
            var e = Assert.Throws<ArgumentOutOfRangeException>(() => new EstimationWorker(new Nothing(), null, "small", Native.MinThreadStackBytes - 1));
            StringAssert.Contains("ENVLIGHT_MIN_THREAD_STACK_BYTES", e.Message);
        }

        [Test]
        public void TheCnnRunsOnAWorkerWithExactlyTheMinimumStack()
        {
            var model = TestUtil.EnvOrIgnore("ENVLIGHT_TEST_MODEL", "needs the ONNX test model");
            var pool = new EstimatorPool();
            var w = new EstimationWorker(pool, null, "min stack", Native.MinThreadStackBytes);
            try
            {
                var job = w.RentJob(64 * 48 * 4);
                for (int i = 0; i < 64 * 48 * 4; i++) job.Pixels[i] = (byte)(i % 251);
                job.Width = 64; job.Height = 48; job.Timestamp = double.NaN;
                job.Options = new EstimatorOptions { Method = EnvLightMethod.Cnn, ModelPath = model, FallbackToClassical = false };
                w.Submit(job);
                Assert.IsTrue(w.WaitIdle(60000));
                EstimationOutput o;
                Assert.IsTrue(w.TryTakeResult(out o));
                Assert.AreEqual((int)EnvLightStatus.Ok, o.Status, o.Error);
                Assert.IsFalse(o.UsedFallback, "the CNN itself ran on the " + (Native.MinThreadStackBytes / 1024) + " KiB stack");
            }
            finally { w.Dispose(); Assert.IsTrue(w.WaitForExit(10000)); }
        }
    }

    [TestFixture]
    public class StreamTagTests
    {
        [Test]
        public void TagsAreUniqueAndNeverTheGlobalStreamEvenFromManyThreads()
        {
            var seen = new HashSet<int>();
            var threads = new Thread[4];
            var results = new int[4][];
            for (int t = 0; t < threads.Length; t++)
            {
                int k = t;
                results[k] = new int[2000];
                threads[t] = new Thread(() => { for (int i = 0; i < 2000; i++) results[k][i] = StreamTags.Next(); });
                threads[t].Start();
            }
            foreach (var t in threads) t.Join();
            foreach (var r in results)
                foreach (int tag in r)
                {
                    Assert.AreNotEqual(StreamTags.Global, tag);
                    Assert.Greater(tag, 0);
                    Assert.IsTrue(seen.Add(tag), "tag " + tag + " given twice");
                }
        }
    }
}
