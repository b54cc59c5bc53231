// The dedicated estimation thread. Pure C# (System.Threading only), so its behaviour is tested
// under mono with the real native library.
//
// Data flow (main thread <-> worker):
//   main:   job = RentJob(bytes); copy the readback into job.Pixels; Submit(job)     (never blocks)
//   worker: takes the newest pending job per tag, runs the processor (the native call) into a
//           pooled output, stores it, returns the job to the pool
//   main:   TryTakeResult(out output) each frame, applies it, Recycle(output)
//
// Ownership rule: everything the processor creates (the native estimator handles) is created,
// used and freed on the worker thread only. Dispose() just asks the thread to stop and returns at
// once: it never waits for a running native call (which could take a while while ONNX Runtime
// loads), and the processor's Shutdown() runs on the worker after its last job, so a handle can
// never be freed while a call is using it.
//
// Double buffering: one job may run while the next waits in the pending slot; a newer job for the
// same tag replaces (drops) the waiting one, so latency never grows. Jobs, pixel buffers and
// outputs are pooled: the steady state allocates nothing.
using System;
using System.Collections.Generic;
using System.Diagnostics;
using System.Threading;

namespace EnvLight
{
    /// <summary>Row order of the pixels in a <see cref="FrameJob"/>.</summary>
    public enum FrameOrigin
    {
        /// <summary>First row in memory is the top of the image.</summary>
        TopLeft = 0,
        /// <summary>First row in memory is the bottom of the image (Unity textures, AsyncGPUReadback).</summary>
        BottomLeft = 1,
    }

    /// <summary>One frame handed to the worker. The worker owns it (and <see cref="Pixels"/>) from Submit until it is done.</summary>
    public sealed class FrameJob
    {
        /// <summary>Tightly packed RGBA8; at least Width*Height*4 bytes (pooled buffers may be longer).</summary>
        public byte[] Pixels;
        public int Width;
        public int Height;
        public FrameOrigin Origin = FrameOrigin.BottomLeft;
        public EnvLightEncoding Encoding = EnvLightEncoding.Srgb;
        /// <summary>Camera-to-world rotation of the image's own axes at capture (Unity axes, x y z w), passed to envlight_estimate.</summary>
        public float Qx, Qy, Qz, Qw = 1f;
        /// <summary>Capture time in seconds on the frame source's clock; drives the native smoothing. NaN = no smoothing step.</summary>
        public double Timestamp;
        /// <summary>
        /// Relative exposure of the frame (envlight_frame.exposure): linear pixel value = scene radiance x
        /// Exposure, in any unit that stays the same from frame to frame (only ratios matter). 0 = unknown:
        /// the native world probe then estimates the ratio from the overlap with what it has seen.
        /// </summary>
        public float Exposure;
        /// <summary>Which stream this is: 0 = the global ambient estimate, others = per-renderer targets.</summary>
        public int Tag;
        /// <summary>The estimator configuration this stream wants; the processor recreates the stream's estimator when it changes.</summary>
        public EstimatorOptions Options;
        /// <summary>Face size of a reflection cube map to write after this frame (envlight_estimator_cubemap, half floats,
        /// a power of two up to <see cref="Native.CubemapMaxFaceSize"/>); 0 = none.</summary>
        public int CubemapFaceSize;
        /// <summary>Mip levels of that cube map; 0 = the full chain.</summary>
        public int CubemapMipCount;
    }

    /// <summary>The result of one job, in Unity form and world space.</summary>
    public sealed class EstimationOutput
    {
        public int Tag;
        public double Timestamp;
        /// <summary>The native status (0 = OK, 1 = OK with classical fallback, negative = error).</summary>
        public int Status;
        /// <summary>Error text when Status &lt; 0 (from envlight_last_error_message or the exception).</summary>
        public string Error;
        public bool UsedFallback;
        /// <summary>True when the estimator cannot run at all (native library missing, creation failed): stop submitting.</summary>
        public bool Fatal;
        /// <summary>Full world-space lighting, Unity form (SphericalHarmonicsL2[c,i] = [c*9+i]).</summary>
        public readonly float[] UnityShWorld = new float[27];
        /// <summary>World-space lighting minus the dominant directional light, Unity form.</summary>
        public readonly float[] UnityAmbientWorld = new float[27];
        /// <summary>Unit vector TOWARD the dominant light, world space (Unity axes).</summary>
        public readonly float[] LightDirectionWorld = new float[3];
        /// <summary>RGB irradiance of the dominant light at normal incidence (radiance x solid angle).</summary>
        public readonly float[] LightColor = new float[3];
        /// <summary>Fraction of the sphere the native world probe has seen (envlight_result.coverage); null when
        /// the stream does not use the world probe (EstimatorOptions.WorldProbe off).</summary>
        public float? Coverage;
        /// <summary>Frames fused into the native world probe since it last (re)started (envlight_result.frames_fused);
        /// null when the stream does not use the world probe.</summary>
        public long? FramesFused;
        /// <summary>Wall time spent in the processor, milliseconds.</summary>
        public double ProcessingMilliseconds;
        /// <summary>True when <see cref="Cubemap"/> holds the reflection cube map the job asked for.</summary>
        public bool HasCubemap;
        /// <summary>The world probe's radiance as envlight_estimator_cubemap writes it (RGBA half floats, level by level,
        /// faces in CubemapFace order, rows from the top); kept between uses of this pooled output.</summary>
        public byte[] Cubemap;
        public int CubemapFaceSize, CubemapMipCount;

        public bool Succeeded { get { return Status >= 0; } }

        internal void Clear()
        {
            Tag = 0; Timestamp = 0; Status = 0; Error = null; UsedFallback = false; Fatal = false;
            Coverage = null; FramesFused = null; ProcessingMilliseconds = 0; HasCubemap = false;
        }
    }

    /// <summary>Runs on the worker thread only. Implemented by <see cref="EstimatorPool"/> (native) and by tests.</summary>
    public interface IEstimationProcessor
    {
        /// <summary>Fills <paramref name="output"/> for <paramref name="job"/>. Exceptions become a failed output.</summary>
        void Process(FrameJob job, EstimationOutput output);
        /// <summary>The main thread no longer needs stream <paramref name="tag"/> (e.g. a probe target was disabled).</summary>
        void ReleaseTag(int tag);
        /// <summary>Called once, on the worker thread, after the last job: free everything.</summary>
        void Shutdown();
    }

    /// <summary>Optional hooks around the processor call (the Unity layer plugs ProfilerMarkers in).</summary>
    public interface IWorkerInstrumentation
    {
        void OnThreadStart();
        void OnThreadEnd();
        void BeginProcess();
        void EndProcess();
    }

    public sealed class EstimationWorker : IDisposable
    {
        sealed class FuncProcessor : IEstimationProcessor
        {
            readonly Func<FrameJob, EstimationOutput> _f;
            public FuncProcessor(Func<FrameJob, EstimationOutput> f) { _f = f; }
            public void Process(FrameJob job, EstimationOutput output)
            {
                var o = _f(job);
                if (o == null) throw new InvalidOperationException("processor returned null");
                output.Status = o.Status; output.Error = o.Error; output.UsedFallback = o.UsedFallback; output.Fatal = o.Fatal;
                Array.Copy(o.UnityShWorld, output.UnityShWorld, 27); Array.Copy(o.UnityAmbientWorld, output.UnityAmbientWorld, 27);
                Array.Copy(o.LightDirectionWorld, output.LightDirectionWorld, 3); Array.Copy(o.LightColor, output.LightColor, 3);
                output.Coverage = o.Coverage; output.FramesFused = o.FramesFused;
            }
            public void ReleaseTag(int tag) { }
            public void Shutdown() { }
        }

        readonly IEstimationProcessor _processor;
        readonly IWorkerInstrumentation _instrumentation;
        readonly object _lock = new object();
        readonly Dictionary<int, FrameJob> _pending = new Dictionary<int, FrameJob>();
        readonly Queue<int> _pendingOrder = new Queue<int>();
        readonly Dictionary<int, EstimationOutput> _results = new Dictionary<int, EstimationOutput>();
        readonly List<int> _resultOrder = new List<int>();
        readonly Queue<int> _released = new Queue<int>();
        readonly List<FrameJob> _jobPool = new List<FrameJob>();
        readonly Stack<EstimationOutput> _outputPool = new Stack<EstimationOutput>();
        readonly Thread _thread;
        int _runningTag = int.MinValue;
        bool _running;
        bool _stop;
        volatile bool _exited;
        long _dropped, _processed;

        const int MaxPooled = 6;

        /// <summary>
        /// Stack of the worker thread: explicit, because the native library needs at least
        /// <see cref="Native.MinThreadStackBytes"/> (ONNX Runtime runs on the calling thread) and a host's default
        /// for new threads is not guaranteed (mono and IL2CPP take it from the platform). 1 MiB, Android's default.
        /// </summary>
        public const int DefaultStackBytes = 1024 * 1024;

        /// <param name="processor">Runs on the worker thread; it owns whatever it creates there.</param>
        /// <param name="stackBytes">The thread's stack; at least <see cref="Native.MinThreadStackBytes"/>.</param>
        public EstimationWorker(IEstimationProcessor processor, IWorkerInstrumentation instrumentation = null, string threadName = "EnvLight estimator",
            int stackBytes = DefaultStackBytes)
        {
            if (processor == null) throw new ArgumentNullException("processor");
            if (stackBytes < Native.MinThreadStackBytes)
                throw new ArgumentOutOfRangeException("stackBytes", stackBytes, "the native library needs a stack of at least " + Native.MinThreadStackBytes + " bytes (ENVLIGHT_MIN_THREAD_STACK_BYTES)");
            _processor = processor;
            _instrumentation = instrumentation;
            StackBytes = stackBytes;
            _thread = new Thread(Run, stackBytes);
            _thread.IsBackground = true;      // never keeps the player from quitting
            _thread.Name = threadName;
            _thread.Start();
        }

        /// <summary>Convenience for tests: a stateless processor function.</summary>
        public EstimationWorker(Func<FrameJob, EstimationOutput> process, IWorkerInstrumentation instrumentation = null)
            : this(new FuncProcessor(process ?? throw new ArgumentNullException("process")), instrumentation) { }

        /// <summary>The stack size the worker thread was created with (bytes).</summary>
        public int StackBytes { get; private set; }

        /// <summary>Jobs replaced before the worker got to them.</summary>
        public long DroppedJobs { get { return Interlocked.Read(ref _dropped); } }
        /// <summary>Jobs the processor has finished.</summary>
        public long ProcessedJobs { get { return Interlocked.Read(ref _processed); } }
        /// <summary>True once the thread has run the processor's Shutdown and ended.</summary>
        public bool HasExited { get { return _exited; } }
        public int ManagedThreadId { get { return _thread.ManagedThreadId; } }

        /// <summary>True when a job for <paramref name="tag"/> is waiting or running.</summary>
        public bool IsBusy(int tag)
        {
            lock (_lock) return _pending.ContainsKey(tag) || (_running && _runningTag == tag);
        }

        /// <summary>True when nothing is waiting or running.</summary>
        public bool IsIdle
        {
            get { lock (_lock) return _pending.Count == 0 && !_running; }
        }

        /// <summary>A job whose Pixels hold at least <paramref name="minBytes"/> bytes, from the pool when possible.</summary>
        public FrameJob RentJob(int minBytes)
        {
            if (minBytes <= 0) throw new ArgumentOutOfRangeException("minBytes");
            FrameJob job = null;
            lock (_lock)
            {
                // Best fit: the smallest pooled buffer that is large enough, else the largest (grown below),
                // so full frames and small crops do not keep trading buffers and reallocating.
                int best = -1;
                for (int i = 0; i < _jobPool.Count; i++)
                {
                    int len = _jobPool[i].Pixels == null ? 0 : _jobPool[i].Pixels.Length, bestLen = best < 0 ? -1 : (_jobPool[best].Pixels == null ? 0 : _jobPool[best].Pixels.Length);
                    bool fits = len >= minBytes, bestFits = bestLen >= minBytes;
                    if (best < 0 || (fits && (!bestFits || len < bestLen)) || (!fits && !bestFits && len > bestLen)) best = i;
                }
                if (best >= 0) { job = _jobPool[best]; _jobPool.RemoveAt(best); }
            }
            if (job == null) job = new FrameJob();
            if (job.Pixels == null || job.Pixels.Length < minBytes) job.Pixels = new byte[minBytes];
            job.Origin = FrameOrigin.BottomLeft; job.Encoding = EnvLightEncoding.Srgb;
            job.Qx = job.Qy = job.Qz = 0f; job.Qw = 1f; job.Timestamp = 0; job.Exposure = 0f; job.Tag = 0; job.Options = null;
            job.CubemapFaceSize = 0; job.CubemapMipCount = 0;
            return job;
        }

        /// <summary>Returns a job that was rented but not submitted.</summary>
        public void ReturnJob(FrameJob job)
        {
            if (job == null) return;
            lock (_lock) if (_jobPool.Count < MaxPooled) _jobPool.Add(job);
        }

        /// <summary>Queues a job; a job still waiting for the same tag is dropped (and recycled). Never blocks.</summary>
        public void Submit(FrameJob job)
        {
            if (job == null) throw new ArgumentNullException("job");
            if (job.Pixels == null) throw new ArgumentException("job.Pixels is null", "job");
            lock (_lock)
            {
                if (_stop) throw new ObjectDisposedException("EstimationWorker");
                FrameJob old;
                if (_pending.TryGetValue(job.Tag, out old))
                {
                    if (!ReferenceEquals(old, job) && _jobPool.Count < MaxPooled) _jobPool.Add(old);
                    _dropped++;
                }
                else
                {
                    _pendingOrder.Enqueue(job.Tag);
                }
                _pending[job.Tag] = job;
                Monitor.PulseAll(_lock);
            }
        }

        /// <summary>Takes the newest finished output of the stream that finished first. Main thread, each frame. Give it back with <see cref="Recycle"/>.</summary>
        public bool TryTakeResult(out EstimationOutput output)
        {
            lock (_lock)
            {
                if (_resultOrder.Count > 0)
                {
                    int tag = _resultOrder[0];
                    _resultOrder.RemoveAt(0);
                    output = _results[tag];
                    _results.Remove(tag);
                    return true;
                }
            }
            output = null;
            return false;
        }

        /// <summary>Returns an output taken with <see cref="TryTakeResult"/> to the pool.</summary>
        public void Recycle(EstimationOutput output)
        {
            if (output == null) return;
            lock (_lock) if (_outputPool.Count < MaxPooled) _outputPool.Push(output);
        }

        /// <summary>Tells the processor (on the worker thread, before its next job) that stream <paramref name="tag"/> is gone.</summary>
        public void ReleaseTag(int tag)
        {
            lock (_lock)
            {
                if (_stop) return;
                _released.Enqueue(tag);
                FrameJob old;
                if (_pending.TryGetValue(tag, out old)) { _pending.Remove(tag); if (_jobPool.Count < MaxPooled) _jobPool.Add(old); }
                Monitor.PulseAll(_lock);
            }
        }

        /// <summary>Blocks until idle or the timeout passes (tests). Returns true when idle.</summary>
        public bool WaitIdle(int timeoutMs)
        {
            var start = Stopwatch.GetTimestamp();
            lock (_lock)
            {
                while (_pending.Count > 0 || _running || _released.Count > 0)
                {
                    int left = timeoutMs - ElapsedMs(start);
                    if (left <= 0) return false;
                    Monitor.Wait(_lock, left);
                }
            }
            return true;
        }

        /// <summary>Blocks until the thread has ended (tests only; the Unity layer never waits).</summary>
        public bool WaitForExit(int timeoutMs) { return _thread.Join(timeoutMs); }

        static int ElapsedMs(long start) { return (int)((Stopwatch.GetTimestamp() - start) * 1000L / Stopwatch.Frequency); }

        void Run()
        {
            if (_instrumentation != null) _instrumentation.OnThreadStart();
            try { Loop(); }
            finally
            {
                try { DrainReleased(); _processor.Shutdown(); }
                finally
                {
                    if (_instrumentation != null) _instrumentation.OnThreadEnd();
                    _exited = true;
                }
            }
        }

        void DrainReleased()
        {
            while (true)
            {
                int tag;
                lock (_lock) { if (_released.Count == 0) return; tag = _released.Dequeue(); }
                try { _processor.ReleaseTag(tag); } catch (Exception) { /* a failing free must not kill the worker */ }
            }
        }

        void Loop()
        {
            while (true)
            {
                DrainReleased();
                FrameJob job = null;
                EstimationOutput output;
                lock (_lock)
                {
                    while (!_stop && _pending.Count == 0 && _released.Count == 0) Monitor.Wait(_lock);
                    if (_stop) return;
                    if (_released.Count > 0) continue;
                    while (_pendingOrder.Count > 0 && job == null)
                    {
                        int tag = _pendingOrder.Dequeue();
                        if (_pending.TryGetValue(tag, out job)) _pending.Remove(tag);
                    }
                    if (job == null) continue;
                    _running = true;
                    _runningTag = job.Tag;
                    output = _outputPool.Count > 0 ? _outputPool.Pop() : new EstimationOutput();
                }

                output.Clear();
                long start = Stopwatch.GetTimestamp();
                if (_instrumentation != null) _instrumentation.BeginProcess();
                try
                {
                    _processor.Process(job, output);
                }
                catch (Exception e)
                {
                    // Never let an exception kill the thread; the main thread logs it once.
                    var ee = e as EnvLightException;
                    output.Status = ee != null ? (int)ee.Status : (int)EnvLightStatus.Panic;
                    output.Error = e.GetType().Name + ": " + e.Message;
                }
                finally
                {
                    if (_instrumentation != null) _instrumentation.EndProcess();
                }
                output.ProcessingMilliseconds = (Stopwatch.GetTimestamp() - start) * 1000.0 / Stopwatch.Frequency;
                output.Tag = job.Tag;
                output.Timestamp = job.Timestamp;

                lock (_lock)
                {
                    EstimationOutput stale;
                    if (_results.TryGetValue(job.Tag, out stale))
                    {
                        if (_outputPool.Count < MaxPooled) _outputPool.Push(stale);   // newest wins
                    }
                    else
                    {
                        _resultOrder.Add(job.Tag);
                    }
                    _results[job.Tag] = output;
                    if (_jobPool.Count < MaxPooled) _jobPool.Add(job);
                    _running = false;
                    _runningTag = int.MinValue;
                    _processed++;
                    Monitor.PulseAll(_lock);
                }
            }
        }

        /// <summary>
        /// Asks the thread to stop after the running job and returns immediately (never blocks the
        /// caller). Pending jobs are discarded; the processor's Shutdown runs on the worker thread.
        /// </summary>
        public void Dispose()
        {
            lock (_lock)
            {
                if (_stop) return;
                _stop = true;
                _pending.Clear();
                _pendingOrder.Clear();
                Monitor.PulseAll(_lock);
            }
        }
    }
}
