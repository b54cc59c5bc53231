// "Estimate at most N times a second": a rate limiter on a monotonic clock. Pure C#.
using System;

namespace EnvLight
{
    public sealed class FrameBudget
    {
        double _next = double.NegativeInfinity;

        /// <summary>Maximum estimates per second; &lt;= 0 means no estimates at all.</summary>
        public float MaxPerSecond { get; set; }

        public FrameBudget(float maxPerSecond)
        {
            MaxPerSecond = maxPerSecond;
        }

        /// <summary>True when an estimate may start at <paramref name="now"/> (seconds); does not consume.</summary>
        public bool IsDue(double now)
        {
            if (!(MaxPerSecond > 0f)) return false;
            return now >= _next;
        }

        /// <summary>Records that an estimate started at <paramref name="now"/>.</summary>
        public void Consume(double now)
        {
            if (!(MaxPerSecond > 0f)) return;
            double period = 1.0 / MaxPerSecond;
            // Keep a steady cadence without bursts after a stall: schedule from now, not from the old slot,
            // unless we are only slightly late (then keep phase).
            _next = (now - _next) < period ? _next + period : now + period;
            if (_next < now) _next = now + period;
        }

        /// <summary>Checks and consumes in one step.</summary>
        public bool TryConsume(double now)
        {
            if (!IsDue(now)) return false;
            Consume(now);
            return true;
        }

        public void Reset() { _next = double.NegativeInfinity; }
    }
}
