// The worker thread's processor: one native estimator per stream (tag 0 = the global ambient
// estimate, other tags = per-renderer probe targets). Each stream has its own native smoothing
// state in world space, so a target's crops never mix with the full-frame estimate (and, once the
// library fuses frames into a world probe, crops will not be fused into the global one).
//
// Thread rule: this object lives on the EstimationWorker thread. Handles are created lazily in
// Process (loading ONNX Runtime and the model is the slow call), recreated when a stream's
// EstimatorOptions change, freed in ReleaseTag / Shutdown — all on that thread, so a handle is
// never freed while a call uses it and the main thread never touches one.
using System;
using System.Collections.Generic;

namespace EnvLight
{
    public sealed class EstimatorPool : IEstimationProcessor
    {
        sealed class Stream
        {
            public EstimatorHandle Handle;
            public EstimatorOptions Options;
            public string CreationError;
        }

        readonly Dictionary<int, Stream> _streams = new Dictionary<int, Stream>();
        readonly NativeEstimate _scratch = new NativeEstimate();
        readonly float[] _orientation = new float[4];
        readonly Func<EstimatorOptions, EstimatorHandle> _create;
        int _created, _freed;

        /// <param name="create">Estimator factory (tests count calls); default <see cref="EstimatorHandle.Create"/>.</param>
        public EstimatorPool(Func<EstimatorOptions, EstimatorHandle> create = null)
        {
            _create = create ?? EstimatorHandle.Create;
        }

        /// <summary>Handles created / freed so far (worker thread; read after the worker has exited).</summary>
        public int HandlesCreated { get { return _created; } }
        public int HandlesFreed { get { return _freed; } }
        public int LiveStreams { get { return _streams.Count; } }

        public void Process(FrameJob job, EstimationOutput output)
        {
            try
            {
                var stream = StreamFor(job);
                if (stream.Handle == null)
                {
                    output.Status = (int)EnvLightStatus.InvalidArgument;
                    output.Error = "the estimator could not be created: " + stream.CreationError;
                    output.Fatal = job.Tag == 0;      // without the global estimator there is nothing to do
                    return;
                }
                NativeEstimator.Process(stream.Handle, job, output, _scratch, _orientation);
                if (stream.Handle.CreationStatus == EnvLightStatus.OkFallback) output.UsedFallback = true;
            }
            // A missing or mismatched library is permanent: stop estimating instead of failing at 10 Hz.
            catch (DllNotFoundException e) { Fatal(output, "the envlight native library was not found (" + e.Message + "). Check Runtime/Plugins for this platform."); }
            catch (EntryPointNotFoundException e) { Fatal(output, "the envlight native library is too old or incomplete (" + e.Message + ")."); }
            catch (BadImageFormatException e) { Fatal(output, "the envlight native library is for another CPU architecture (" + e.Message + ")."); }
        }

        static void Fatal(EstimationOutput output, string message)
        {
            output.Status = (int)EnvLightStatus.Panic;
            output.Error = message;
            output.Fatal = true;
        }

        Stream StreamFor(FrameJob job)
        {
            Stream s;
            if (!_streams.TryGetValue(job.Tag, out s))
            {
                s = new Stream();
                _streams.Add(job.Tag, s);
            }
            var wanted = job.Options ?? s.Options ?? new EstimatorOptions();
            if (s.Options != null && s.Options.SameConfig(wanted) && (s.Handle != null || s.CreationError != null)) return s;
            Free(s);
            s.Options = wanted.Clone();
            try
            {
                s.Handle = _create(s.Options);
                _created++;
            }
            catch (EnvLightException e)
            {
                s.CreationError = e.Message;   // reported on every job of the stream until its options change
            }
            return s;
        }

        void Free(Stream s)
        {
            if (s.Handle != null)
            {
                s.Handle.Dispose();
                s.Handle = null;
                _freed++;
            }
            s.CreationError = null;
        }

        public void ReleaseTag(int tag)
        {
            Stream s;
            if (!_streams.TryGetValue(tag, out s)) return;
            Free(s);
            _streams.Remove(tag);
        }

        public void Shutdown()
        {
            foreach (var s in _streams.Values) Free(s);
            _streams.Clear();
        }
    }
}
