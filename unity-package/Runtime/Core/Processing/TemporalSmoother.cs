// Temporal smoothing of the lighting estimate in WORLD space: exponential smoothing with a
// half-life, plus hysteresis so that estimator noise around a steady room does not make virtual
// objects shimmer. Pure C#; unit-tested under mono.
//
// Why world space (and not the native estimator's own camera-space smoothing, which the Unity
// layer switches off): when the head turns, camera-space lighting legitimately rotates; smoothing
// it would make the lighting lag behind the head. In world space a static room is a constant.
//
// Half-life h: after a step change the remaining error halves every h seconds, independent of the
// frame rate: alpha(dt) = 1 - 2^(-dt/h)  (two steps of dt equal one step of 2*dt).
//
// Hysteresis (two thresholds on the relative change d = |target - current| / |current|):
//   Settled  --(d > EnterThreshold)-->  Tracking  --(d < ExitThreshold after a step)-->  Settled
// While settled the output holds still, so small fluctuations (d <= EnterThreshold) never move it;
// once tracking it follows until it is within ExitThreshold (< EnterThreshold) of the target.
using System;

namespace EnvLight
{
    public sealed class TemporalSmoother
    {
        readonly float[] _current;
        readonly int _metricLength;
        bool _hasValue;
        bool _tracking;
        double _lastTimestamp;

        /// <summary>Seconds for the remaining error to halve. 0 = no smoothing (snap to each target).</summary>
        public float HalfLifeSeconds { get; set; }
        /// <summary>Relative change above which a settled output starts following again (e.g. 0.04 = 4 %).</summary>
        public float EnterThreshold { get; set; }
        /// <summary>Relative change below which a following output settles (must be &lt;= EnterThreshold).</summary>
        public float ExitThreshold { get; set; }

        /// <param name="length">Number of floats smoothed together (e.g. 27 SH + 3 light colour + 3 light direction).</param>
        /// <param name="metricLength">The first <paramref name="metricLength"/> floats define the change metric (e.g. the 27 SH).</param>
        public TemporalSmoother(int length, int metricLength)
        {
            if (length <= 0) throw new ArgumentOutOfRangeException("length");
            if (metricLength <= 0 || metricLength > length) throw new ArgumentOutOfRangeException("metricLength");
            _current = new float[length];
            _metricLength = metricLength;
            HalfLifeSeconds = 0.5f;
            EnterThreshold = 0.04f;
            ExitThreshold = 0.01f;
        }

        public int Length { get { return _current.Length; } }
        public bool HasValue { get { return _hasValue; } }
        /// <summary>True while the output is following the target (false = settled, holding still).</summary>
        public bool IsTracking { get { return _tracking; } }

        /// <summary>The smoothed values (a copy).</summary>
        public float[] Current { get { return (float[])_current.Clone(); } }

        public void CopyCurrent(float[] destination)
        {
            Array.Copy(_current, destination, _current.Length);
        }

        public void Reset()
        {
            _hasValue = false;
            _tracking = false;
            Array.Clear(_current, 0, _current.Length);
        }

        /// <summary>
        /// Feeds a new target observed at <paramref name="timestampSeconds"/>. Returns true when the
        /// output changed. Non-finite targets are rejected (returns false, state untouched); a
        /// non-finite, equal or backwards timestamp moves nothing (a backwards one re-bases the clock) but may still arm tracking.
        /// </summary>
        public bool Update(float[] target, double timestampSeconds)
        {
            if (target == null) throw new ArgumentNullException("target");
            if (target.Length != _current.Length) throw new ArgumentException("target length must match the smoother length", "target");
            if (!ShPacking.IsFinite(target)) return false;

            if (!_hasValue)
            {
                Array.Copy(target, _current, target.Length);
                _hasValue = true;
                _tracking = false;
                _lastTimestamp = IsFinite(timestampSeconds) ? timestampSeconds : 0.0;
                return true;
            }

            double dt = 0.0;
            if (IsFinite(timestampSeconds))
            {
                dt = timestampSeconds - _lastTimestamp;
                // Equal or backwards timestamps never move the output. A backwards jump (a source with
                // another clock, a restarted camera) re-bases the clock so that later frames move again.
                if (!(dt > 0.0)) dt = 0.0;
                _lastTimestamp = timestampSeconds;
            }

            float d = RelativeChange(target);
            if (!_tracking)
            {
                if (d <= EnterThreshold) return false;
                _tracking = true;
            }

            float alpha = Alpha(dt, HalfLifeSeconds);
            if (alpha <= 0f) return false;
            for (int i = 0; i < _current.Length; i++)
                _current[i] += (target[i] - _current[i]) * alpha;

            if (RelativeChange(target) < ExitThreshold) _tracking = false;
            return true;
        }

        /// <summary>Fraction of the remaining error removed by a step of dt seconds.</summary>
        public static float Alpha(double dtSeconds, float halfLifeSeconds)
        {
            if (!(halfLifeSeconds > 0f) || float.IsInfinity(halfLifeSeconds)) return 1f;  // 0/NaN/inf half-life: no smoothing
            if (!(dtSeconds > 0.0)) return 0f;
            double a = 1.0 - Math.Pow(2.0, -dtSeconds / halfLifeSeconds);
            return (float)Math.Min(1.0, Math.Max(0.0, a));
        }

        /// <summary>|target - current| / max(|current|, 1e-6) over the metric floats.</summary>
        public float RelativeChange(float[] target)
        {
            double diff = 0.0, norm = 0.0;
            for (int i = 0; i < _metricLength; i++)
            {
                double e = target[i] - _current[i];
                diff += e * e;
                norm += (double)_current[i] * _current[i];
            }
            return (float)(Math.Sqrt(diff) / Math.Max(Math.Sqrt(norm), 1e-6));
        }

        static bool IsFinite(double v) { return !double.IsNaN(v) && !double.IsInfinity(v); }
    }
}
