// Quest: the blitted texture is the previous frame's image; it must be rotated with that image's pose.
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class LaggedFramePairingTests
    {
        static TimedPose P(int frame, double t, float yaw) { return new TimedPose { Frame = frame, Timestamp = t, Qy = yaw, Qw = 1f }; }

        [Test]
        public void ABlitThisFramePairsWithThePoseRecordedBeforeThisFrame()
        {
            var p = new LaggedFramePairing();
            p.Record(P(10, 1.000, 0.1f));
            TimedPose e;
            Assert.IsFalse(p.TryGetImageForBlit(10, out e), "in frame 10 the GPU still holds the image before the one that just arrived");
            p.Record(P(11, 1.033, 0.2f));
            Assert.IsTrue(p.TryGetImageForBlit(11, out e));
            Assert.AreEqual(1.000, e.Timestamp, "texture content of frame 11 = the image that arrived in frame 10");
            Assert.AreEqual(0.1f, e.Qy, "...with ITS pose, not the newest one");
            p.MarkSubmitted(e.Timestamp);
            Assert.IsFalse(p.TryGetImageForBlit(11, out e), "not offered twice");
            Assert.IsTrue(p.TryGetImageForBlit(12, out e));
            Assert.AreEqual(1.033, e.Timestamp);
        }

        [Test]
        public void SlowerCameraThanDisplayAndRestarts()
        {
            var p = new LaggedFramePairing(4);
            p.Record(P(1, 0.0, 0f));
            p.Record(P(1, 0.0, 0f));         // the same image reported twice is ignored
            Assert.AreEqual(1, p.Count);
            TimedPose e;
            Assert.IsTrue(p.TryGetImageForBlit(5, out e), "frames without a new image still read the last one");
            p.MarkSubmitted(e.Timestamp);
            Assert.IsFalse(p.TryGetImageForBlit(6, out e));
            p.Record(P(7, -5.0, 0f));        // clock went backwards: the camera restarted
            Assert.AreEqual(1, p.Count);
            Assert.IsTrue(p.TryGetImageForBlit(8, out e), "after a restart the new image is offered again");
        }
    }
}
