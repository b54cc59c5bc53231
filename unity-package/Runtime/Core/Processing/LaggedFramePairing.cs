// Pairs a camera texture with the pose of ITS OWN image when the texture content lags the
// metadata. MRUK's PassthroughCameraAccess documents that its texture is updated on the render
// thread before the frame is displayed, so a Graphics.Blit issued during Update reads the image
// of the previous frame, while Timestamp and GetCameraPose() already describe the newest image.
// Rotating the estimate with the newest pose would put the lighting one camera frame (~17-33 ms of
// head motion) off. The frame source records (Unity frame, timestamp, pose) whenever a new image
// arrives; at acquisition the entry the GPU will actually read is the newest one recorded in an
// EARLIER Unity frame. Pure C#, no allocation after construction.
using System;

namespace EnvLight
{
    public struct TimedPose
    {
        public int Frame;
        public double Timestamp;
        public float Px, Py, Pz;
        public float Qx, Qy, Qz, Qw;
    }

    public sealed class LaggedFramePairing
    {
        readonly TimedPose[] _ring;
        int _count, _next;
        double _lastSubmitted = double.NegativeInfinity;

        /// <param name="capacity">History length (a few entries suffice: only the previous frame's image is read).</param>
        public LaggedFramePairing(int capacity = 8)
        {
            if (capacity < 2) throw new ArgumentOutOfRangeException("capacity");
            _ring = new TimedPose[capacity];
        }

        public int Count { get { return _count; } }

        /// <summary>Records the metadata of a new image that arrived in Unity frame <paramref name="frame"/>.</summary>
        public void Record(TimedPose entry)
        {
            if (_count > 0)
            {
                var last = _ring[(_next + _ring.Length - 1) % _ring.Length];
                if (entry.Timestamp == last.Timestamp) return;        // same image reported twice
                if (entry.Timestamp < last.Timestamp || entry.Frame < last.Frame) Reset();  // camera restarted
            }
            _ring[_next] = entry;
            _next = (_next + 1) % _ring.Length;
            if (_count < _ring.Length) _count++;
        }

        /// <summary>
        /// The metadata of the image a blit issued in Unity frame <paramref name="currentFrame"/> reads
        /// (the newest entry recorded before that frame), if it has not been submitted yet.
        /// </summary>
        public bool TryGetImageForBlit(int currentFrame, out TimedPose entry)
        {
            entry = default(TimedPose);
            for (int i = 1; i <= _count; i++)
            {
                var e = _ring[(_next + _ring.Length - i) % _ring.Length];
                if (e.Frame >= currentFrame) continue;
                if (!(e.Timestamp > _lastSubmitted)) return false;
                entry = e;
                return true;
            }
            return false;
        }

        /// <summary>Marks the image with <paramref name="timestamp"/> as estimated (it is not offered again).</summary>
        public void MarkSubmitted(double timestamp) { _lastSubmitted = timestamp; }

        public void Reset()
        {
            _count = 0;
            _next = 0;
            _lastSubmitted = double.NegativeInfinity;
        }
    }
}
