// The hysteresis left in C# after moving smoothing and world space to the native library.
using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class HysteresisTests
    {
        static float[] V(float dc, float extra = 0f)
        {
            var v = new float[30];
            v[0] = dc; v[9] = dc; v[18] = dc; v[27] = extra;
            return v;
        }

        [Test]
        public void FirstValueIsTakenAndSmallNoiseNeverMovesTheOutput()
        {
            var h = new Hysteresis(30, 27);
            Assert.IsTrue(h.Update(V(1f)));
            var rng = new Random(3);
            var o = new float[30];
            for (int i = 0; i < 200; i++)
            {
                Assert.IsFalse(h.Update(V(1f + (float)(rng.NextDouble() * 0.06 - 0.03))), "noise below 4 % must not move it (" + i + ")");
                h.CopyOutput(o);
                Assert.AreEqual(1f, o[0]);
            }
            Assert.IsFalse(h.IsTracking);
        }

        [Test]
        public void ALargeChangeIsFollowedUntilTheNativeValueStopsMoving()
        {
            var h = new Hysteresis(30, 27);
            h.Update(V(1f));
            // the native smoother converging toward 2 (10 % of the remaining gap per update)
            float x = 1f;
            var o = new float[30];
            bool settled = false;
            for (int i = 0; i < 60 && !settled; i++)
            {
                x += (2f - x) * 0.3f;
                h.Update(V(x, 7f));
                h.CopyOutput(o);
                if (h.IsTracking) Assert.AreEqual(x, o[0], 1e-6f, "tracking output is the native value");
                settled = !h.IsTracking;
            }
            Assert.IsTrue(settled);
            Assert.AreEqual(2f, o[0], 2f * 0.04f, "settles within Enter of the converged value");
            Assert.AreEqual(7f, o[27], "non-metric values travel with the SH");
        }

        [Test]
        public void ZeroEnterFollowsEveryUpdate()
        {
            var h = new Hysteresis(30, 27) { EnterThreshold = 0f, ExitThreshold = 0f };
            h.Update(V(1f));
            Assert.IsTrue(h.Update(V(1.001f)));
            var o = new float[30];
            h.CopyOutput(o);
            Assert.AreEqual(1.001f, o[0]);
        }

        [Test]
        public void NonFiniteInputIsRejectedAndResetForgets()
        {
            var h = new Hysteresis(30, 27);
            h.Update(V(1f));
            Assert.IsFalse(h.Update(V(float.NaN)));
            var o = new float[30];
            h.CopyOutput(o);
            Assert.AreEqual(1f, o[0]);
            h.Reset();
            Assert.IsFalse(h.HasValue);
            Assert.IsTrue(h.Update(V(5f)));
            h.CopyOutput(o);
            Assert.AreEqual(5f, o[0]);
            Assert.Throws<ArgumentException>(() => h.Update(new float[3]));
        }
    }
}
