// The dedicated estimation thread. Pure C# (System.Threading only), so its behaviour is tested
// under mono with the real native library.
//
// Data flow (main thread <-> worker):
//   main:   buffer = RentBuffer(n); copy the readback into it; Submit(job)      (never blocks)
//   worker: takes the newest pending job per tag, runs the processor (the native call), stores
//           the output, returns the pixel buffer to the pool
//   main:   TryTakeResult(out output) each frame and applies it
//
// Double buffering: one job may run while the next one waits in the pending slot; a newer job for
// the same tag replaces (drops) the waiting one, so latency never grows. Pixel buffers come from a
// small pool, so steady state allocates nothing.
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

    /// <summary>One frame handed to the worker. The worker owns <see cref="Pixels"/> until it is done.</summary>
    public sealed class FrameJob
    {
        /// <summary>Tightly packed RGBA8, sRGB-encoded; at least Width*Height*4 bytes (buffers from the pool may be longer).</summary>
        public byte[] Pixels;
        public int Width;
        public int Height;
        public FrameOrigin Origin = FrameOrigin.BottomLeft;
        /// <summary>Camera-to-world rotation of the image's axes at capture (Unity axes, x y z w).</summary>
        public float Qx, Qy, Qz, Qw = 1f;
        /// <summary>Capture time in seconds (any monotonic clock).</summary>
        public double Timestamp;
        /// <summary>Which consumer this is for: 0 = the global ambient estimate, others = per-renderer targets.</summary>
        public int Tag;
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
        /// <summary>Wall time spent in the processor, milliseconds.</summary>
        public double ProcessingMilliseconds;

        public bool Succeeded { get { return Status >= 0; } }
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
        readonly Func<FrameJob, EstimationOutput> _process;
        readonly IWorkerInstrumentation _instrumentation;
        readonly object _lock = new object();
        readonly Dictionary<int, FrameJob> _pending = new Dictionary<int, FrameJob>();
        readonly Queue<int> _pendingOrder = new Queue<int>();
        readonly Dictionary<int, EstimationOutput> _results = new Dictionary<int, EstimationOutput>();
        readonly Stack<byte[]> _pool = new Stack<byte[]>();
        readonly Thread _thread;
        int _runningTag = int.MinValue;
        bool _running;
        bool _stop;
        long _dropped, _processed;

        const int MaxPooledBuffers = 4;

        /// <param name="process">Runs on the worker thread. Exceptions are caught and become an output with Status &lt; 0.</param>
        public EstimationWorker(Func<FrameJob, EstimationOutput> process, IWorkerInstrumentation instrumentation = null, string threadName = "EnvLight estimator")
        {
            if (process == null) throw new ArgumentNullException("process");
            _process = process;
            _instrumentation = instrumentation;
            _thread = new Thread(Run);
            _thread.IsBackground = true;
            _thread.Name = threadName;
            _thread.Start();
        }

        /// <summary>Jobs replaced before the worker got to them.</summary>
        public long DroppedJobs { get { return Interlocked.Read(ref _dropped); } }
        /// <summary>Jobs the processor has finished.</summary>
        public long ProcessedJobs { get { return Interlocked.Read(ref _processed); } }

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

        /// <summary>A pixel buffer of at least <paramref name="minBytes"/> bytes, from the pool when possible.</summary>
        public byte[] RentBuffer(int minBytes)
        {
            if (minBytes <= 0) throw new ArgumentOutOfRangeException("minBytes");
            lock (_lock)
            {
                while (_pool.Count > 0)
                {
                    var b = _pool.Pop();
                    if (b.Length >= minBytes) return b;
                }
            }
            return new byte[minBytes];
        }

        /// <summary>Returns a buffer that was rented but not submitted.</summary>
        public void ReturnBuffer(byte[] buffer)
        {
            if (buffer == null) return;
            lock (_lock) if (_pool.Count < MaxPooledBuffers) _pool.Push(buffer);
        }

        /// <summary>Queues a job; a job still waiting for the same tag is dropped (its buffer recycled). Never blocks.</summary>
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
                    if (old.Pixels != null && _pool.Count < MaxPooledBuffers) _pool.Push(old.Pixels);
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

        /// <summary>Takes the newest finished output of any tag (oldest tag first). Main thread, each frame.</summary>
        public bool TryTakeResult(out EstimationOutput output)
        {
            lock (_lock)
            {
                foreach (var kv in _results)
                {
                    output = kv.Value;
                    _results.Remove(kv.Key);
                    return true;
                }
            }
            output = null;
            return false;
        }

        /// <summary>Blocks until idle or the timeout passes (tests, shutdown). Returns true when idle.</summary>
        public bool WaitIdle(int timeoutMs)
        {
            var sw = Stopwatch.StartNew();
            lock (_lock)
            {
                while (_pending.Count > 0 || _running)
                {
                    int left = timeoutMs - (int)sw.ElapsedMilliseconds;
                    if (left <= 0) return false;
                    Monitor.Wait(_lock, left);
                }
            }
            return true;
        }

        void Run()
        {
            if (_instrumentation != null) _instrumentation.OnThreadStart();
            try { Loop(); }
            finally { if (_instrumentation != null) _instrumentation.OnThreadEnd(); }
        }

        void Loop()
        {
            while (true)
            {
                FrameJob job;
                lock (_lock)
                {
                    while (!_stop && _pending.Count == 0) Monitor.Wait(_lock);
                    if (_stop) return;
                    int tag = _pendingOrder.Dequeue();
                    job = _pending[tag];
                    _pending.Remove(tag);
                    _running = true;
                    _runningTag = tag;
                }

                EstimationOutput output;
                var sw = Stopwatch.StartNew();
                if (_instrumentation != null) _instrumentation.BeginProcess();
                try
                {
                    output = _process(job) ?? Failed(job, -14, "processor returned null");
                }
                catch (Exception e)
                {
                    // Never let an exception kill the thread; the main thread logs it once.
                    var ee = e as EnvLightException;
                    output = Failed(job, ee != null ? (int)ee.Status : -14, e.GetType().Name + ": " + e.Message);
                }
                finally
                {
                    if (_instrumentation != null) _instrumentation.EndProcess();
                }
                output.ProcessingMilliseconds = sw.Elapsed.TotalMilliseconds;
                output.Tag = job.Tag;
                output.Timestamp = job.Timestamp;

                lock (_lock)
                {
                    _results[job.Tag] = output;       // newest wins if the main thread has not taken the last one
                    if (_pool.Count < MaxPooledBuffers) _pool.Push(job.Pixels);
                    _running = false;
                    _runningTag = int.MinValue;
                    _processed++;
                    Monitor.PulseAll(_lock);
                }
            }
        }

        static EstimationOutput Failed(FrameJob job, int status, string message)
        {
            return new EstimationOutput { Tag = job.Tag, Timestamp = job.Timestamp, Status = status, Error = message };
        }

        /// <summary>Stops the thread after the running job (waits up to 2 s). Pending jobs are discarded.</summary>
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
            if (Thread.CurrentThread != _thread) _thread.Join(2000);
        }
    }
}
