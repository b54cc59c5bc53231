// Estimates per second over a sliding window, for the debug overlay and the inspector. Pure C#,
// fixed-size ring of timestamps (no allocation per event).
using System;

namespace EnvLight
{
    public sealed class RateMeter
    {
        readonly double[] _times;
        readonly double _window;
        int _count, _next;

        /// <param name="windowSeconds">Events older than this (relative to the newest query time) are forgotten.</param>
        public RateMeter(double windowSeconds = 2.0, int capacity = 128)
        {
            if (!(windowSeconds > 0.0)) throw new ArgumentOutOfRangeException("windowSeconds");
            if (capacity < 2) throw new ArgumentOutOfRangeException("capacity");
            _window = windowSeconds;
            _times = new double[capacity];
        }

        public void Record(double now)
        {
            _times[_next] = now;
            _next = (_next + 1) % _times.Length;
            if (_count < _times.Length) _count++;
        }

        /// <summary>Events per second in the window ending at <paramref name="now"/> (0 with fewer than 2 events).</summary>
        public float PerSecond(double now)
        {
            int n = 0;
            double oldest = double.PositiveInfinity;
            for (int i = 0; i < _count; i++)
            {
                double t = _times[i];
                if (now - t > _window || t > now) continue;
                n++;
                if (t < oldest) oldest = t;
            }
            if (n < 2) return 0f;
            // n events span (now - oldest); the first one opens the interval.
            double span = Math.Max(now - oldest, 1e-6);
            return (float)((n - 1) / span);
        }

        public void Reset() { _count = 0; _next = 0; }
    }
}
