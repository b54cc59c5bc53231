// "One capture at a time" for the main frame, robust to captures that never finish. The old
// boolean was set before TryAcquireFrame and cleared by the sink, so an exception in the frame
// source, or a readback/conversion whose callback never came (texture destroyed, source disabled
// mid-conversion), stopped estimation for good. Pure C#.
namespace EnvLight
{
    public sealed class InFlightGuard
    {
        double _since = double.NaN;

        /// <summary>True while a capture is running.</summary>
        public bool IsBusy { get { return !double.IsNaN(_since); } }

        /// <summary>Starts a capture at <paramref name="now"/>; false when one is already running.</summary>
        public bool TryBegin(double now)
        {
            if (IsBusy) return false;
            _since = now;
            return true;
        }

        /// <summary>The capture finished (delivered, failed or threw).</summary>
        public void End() { _since = double.NaN; }

        /// <summary>
        /// Ends a capture that has run longer than <paramref name="timeoutSeconds"/> (its callback is
        /// presumed lost). Returns true when it did, so the caller can log it once.
        /// </summary>
        public bool ExpireIfStuck(double now, double timeoutSeconds)
        {
            if (!IsBusy || !(now - _since > timeoutSeconds)) return false;
            End();
            return true;
        }
    }
}
