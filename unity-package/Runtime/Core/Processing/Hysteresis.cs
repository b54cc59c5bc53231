// Hysteresis on the native estimator's (already world-space, already time-smoothed) output, so
// that estimator noise around a steady room does not make virtual objects shimmer. This is the
// only temporal filter left in C#: the exponential smoothing, the rotation to world space and
// the dominant-light extraction belong to the native library (envlight_estimate with the capture
// orientation and timestamp). It is Unity-specific for now; the planned native version
// (envlight_config.hysteresis_enter/_exit, src/temporal.rs) will replace it.
//
// Two thresholds on relative changes of the first MetricLength values (the 27 SH):
//   Settled  --(|x - held| > Enter * |held|)-->  Tracking  --(|x - x_prev| < Exit * |x|)-->  Settled
// While settled the held output does not move, so noise below Enter never reaches the scene.
// While tracking the output is the native value itself; it settles once the native filter has
// (almost) stopped moving, i.e. its change per update falls below Exit. Because the input is
// smoothed natively, "change per update" is the right exit test: the raw target is not visible
// here. A settled output can therefore be up to Enter away from the converged native value.
using System;

namespace EnvLight
{
    public sealed class Hysteresis
    {
        readonly float[] _held;
        readonly float[] _previousInput;
        readonly int _metricLength;
        bool _hasValue;
        bool _tracking;

        /// <summary>Relative change that wakes up a settled output (0.04 = 4 %). 0 = always follow.</summary>
        public float EnterThreshold { get; set; }
        /// <summary>Relative change per update under which a tracking output settles (should be &lt;= EnterThreshold).</summary>
        public float ExitThreshold { get; set; }

        /// <param name="length">Floats filtered together (e.g. 27 SH + 3 light colour + 3 light direction).</param>
        /// <param name="metricLength">The first <paramref name="metricLength"/> floats define the change metric.</param>
        public Hysteresis(int length, int metricLength)
        {
            if (length <= 0) throw new ArgumentOutOfRangeException("length");
            if (metricLength <= 0 || metricLength > length) throw new ArgumentOutOfRangeException("metricLength");
            _held = new float[length];
            _previousInput = new float[length];
            _metricLength = metricLength;
            EnterThreshold = 0.04f;
            ExitThreshold = 0.01f;
        }

        public int Length { get { return _held.Length; } }
        public bool HasValue { get { return _hasValue; } }
        /// <summary>True while the output follows the input (false = settled, holding still).</summary>
        public bool IsTracking { get { return _tracking; } }

        /// <summary>Copies the current output into <paramref name="destination"/> (no allocation).</summary>
        public void CopyOutput(float[] destination)
        {
            Array.Copy(_held, destination, _held.Length);
        }

        public void Reset()
        {
            _hasValue = false;
            _tracking = false;
            Array.Clear(_held, 0, _held.Length);
            Array.Clear(_previousInput, 0, _previousInput.Length);
        }

        /// <summary>
        /// Feeds the newest native output. Returns true when the output changed. Non-finite input is
        /// rejected (returns false, state untouched). The first input is taken as is.
        /// </summary>
        public bool Update(float[] input)
        {
            if (input == null) throw new ArgumentNullException("input");
            if (input.Length != _held.Length) throw new ArgumentException("input length must match the filter length", "input");
            if (!ShPacking.IsFinite(input)) return false;
            if (!_hasValue)
            {
                Array.Copy(input, _held, input.Length);
                Array.Copy(input, _previousInput, input.Length);
                _hasValue = true;
                _tracking = false;
                return true;
            }
            float stepChange = Relative(input, _previousInput);
            Array.Copy(input, _previousInput, input.Length);
            if (!_tracking)
            {
                if (Relative(input, _held) <= EnterThreshold) return false;
                _tracking = true;
            }
            Array.Copy(input, _held, input.Length);
            if (stepChange < Math.Min(ExitThreshold, EnterThreshold)) _tracking = false;
            return true;
        }

        /// <summary>|a - b| / max(|b|, 1e-6) over the metric floats.</summary>
        float Relative(float[] a, float[] b)
        {
            double diff = 0.0, norm = 0.0;
            for (int i = 0; i < _metricLength; i++)
            {
                double e = a[i] - b[i];
                diff += e * e;
                norm += (double)b[i] * b[i];
            }
            return (float)(Math.Sqrt(diff) / Math.Max(Math.Sqrt(norm), 1e-6));
        }
    }
}
