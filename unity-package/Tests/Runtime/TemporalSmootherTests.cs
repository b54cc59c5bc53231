using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class TemporalSmootherTests
    {
        static float[] Filled(int n, float v) { var a = new float[n]; for (int i = 0; i < n; i++) a[i] = v; return a; }

        [Test]
        public void FirstSampleIsTakenAsIs()
        {
            var s = new TemporalSmoother(27, 27);
            Assert.IsTrue(s.Update(Filled(27, 2f), 10.0));
            Assert.AreEqual(2f, s.Current[5]);
            Assert.IsFalse(s.IsTracking);
        }

        [Test]
        public void OneHalfLifeRemovesHalfTheError()
        {
            var s = new TemporalSmoother(1, 1) { HalfLifeSeconds = 0.5f, EnterThreshold = 0f, ExitThreshold = 0f };
            s.Update(new[] { 0f + 1f }, 0.0);        // start at 1
            s.Update(new[] { 3f }, 0.5);             // target 3, one half-life later -> 2
            Assert.AreEqual(2f, s.Current[0], 1e-5f);
            s.Update(new[] { 3f }, 1.0);             // another half-life -> 2.5
            Assert.AreEqual(2.5f, s.Current[0], 1e-5f);
        }

        [Test]
        public void SmoothingIsFrameRateIndependent()
        {
            var a = new TemporalSmoother(1, 1) { HalfLifeSeconds = 0.3f, EnterThreshold = 0f, ExitThreshold = 0f };
            var b = new TemporalSmoother(1, 1) { HalfLifeSeconds = 0.3f, EnterThreshold = 0f, ExitThreshold = 0f };
            a.Update(new[] { 1f }, 0); b.Update(new[] { 1f }, 0);
            for (int i = 1; i <= 10; i++) a.Update(new[] { 5f }, i * 0.1);   // 10 Hz
            for (int i = 1; i <= 100; i++) b.Update(new[] { 5f }, i * 0.01); // 100 Hz
            Assert.AreEqual(a.Current[0], b.Current[0], 1e-4f);
            Assert.AreEqual(5f - 4f * (float)Math.Pow(2, -1.0 / 0.3), a.Current[0], 1e-4f);
        }

        [Test]
        public void HysteresisHoldsStillUnderSmallNoise()
        {
            var s = new TemporalSmoother(27, 27) { HalfLifeSeconds = 0.2f, EnterThreshold = 0.05f, ExitThreshold = 0.01f };
            s.Update(Filled(27, 1f), 0);
            var rng = new Random(4);
            for (int i = 1; i < 200; i++)
            {
                var t = new float[27];
                for (int k = 0; k < 27; k++) t[k] = 1f + (float)(rng.NextDouble() * 2 - 1) * 0.02f; // <= 2% per coefficient
                Assert.IsFalse(s.Update(t, i * 0.1), "noise below the enter threshold must not move the output");
            }
            Assert.AreEqual(1f, s.Current[0]);
        }

        [Test]
        public void LargeStepIsTrackedThenSettles()
        {
            var s = new TemporalSmoother(27, 27) { HalfLifeSeconds = 0.2f, EnterThreshold = 0.05f, ExitThreshold = 0.01f };
            s.Update(Filled(27, 1f), 0);
            var target = Filled(27, 2f);
            Assert.IsTrue(s.Update(target, 0.1));
            Assert.IsTrue(s.IsTracking);
            int steps = 0;
            while (s.IsTracking && steps < 1000) { s.Update(target, 0.1 + 0.1 * ++steps); }
            Assert.IsFalse(s.IsTracking, "should settle");
            Assert.Less(s.RelativeChange(target), 0.01f);
            // ~log2(1/0.01*...) half-lives: well under 100 steps of half a half-life
            Assert.Less(steps, 100);
        }

        [Test]
        public void NonFiniteTargetsAndBackwardsTimeAreHarmless()
        {
            var s = new TemporalSmoother(2, 2) { HalfLifeSeconds = 1f, EnterThreshold = 0f, ExitThreshold = 0f };
            s.Update(new[] { 1f, 1f }, 5.0);
            Assert.IsFalse(s.Update(new[] { float.NaN, 2f }, 6.0));
            Assert.IsFalse(s.Update(new[] { float.PositiveInfinity, 2f }, 6.0));
            Assert.IsFalse(s.Update(new[] { 2f, 2f }, 4.0), "backwards time must not move the output");
            Assert.IsFalse(s.Update(new[] { 2f, 2f }, double.NaN));
            Assert.AreEqual(1f, s.Current[0]);
            Assert.IsTrue(s.Update(new[] { 2f, 2f }, 6.0));
            Assert.IsTrue(ShPacking.IsFinite(s.Current));
        }

        [Test]
        public void ABackwardsClockJumpRebasesInsteadOfFreezing()
        {
            // e.g. switching from a source with Unix timestamps to one with seconds since startup
            var s = new TemporalSmoother(1, 1) { HalfLifeSeconds = 1f, EnterThreshold = 0f, ExitThreshold = 0f };
            s.Update(new[] { 1f }, 1.7e9);
            Assert.IsFalse(s.Update(new[] { 3f }, 10.0), "the jump itself moves nothing");
            Assert.IsTrue(s.Update(new[] { 3f }, 11.0), "one second later the output moves again");
            Assert.AreEqual(2f, s.Current[0], 1e-5f, "by one half-life");
        }

        [Test]
        public void ZeroHalfLifeSnaps()
        {
            var s = new TemporalSmoother(1, 1) { HalfLifeSeconds = 0f, EnterThreshold = 0f, ExitThreshold = 0f };
            s.Update(new[] { 1f }, 0);
            s.Update(new[] { 7f }, 0.001);
            Assert.AreEqual(7f, s.Current[0]);
        }

        [Test]
        public void AlphaMatchesClosedForm()
        {
            Assert.AreEqual(0.5f, TemporalSmoother.Alpha(1.0, 1f), 1e-6f);
            Assert.AreEqual(0.75f, TemporalSmoother.Alpha(2.0, 1f), 1e-6f);
            Assert.AreEqual(0f, TemporalSmoother.Alpha(0.0, 1f));
            Assert.AreEqual(0f, TemporalSmoother.Alpha(-1.0, 1f));
            Assert.AreEqual(1f, TemporalSmoother.Alpha(0.1, 0f));
        }
    }

    [TestFixture]
    public class FrameBudgetTests
    {
        [Test]
        public void TenPerSecondAllowsTenInOneSecond()
        {
            var b = new FrameBudget(10f);
            int n = 0;
            for (int frame = 0; frame < 90; frame++)   // 90 fps for one second
                if (b.TryConsume(frame / 90.0)) n++;
            Assert.AreEqual(10, n);
        }

        [Test]
        public void ZeroBudgetNeverRuns()
        {
            var b = new FrameBudget(0f);
            Assert.IsFalse(b.TryConsume(0));
            Assert.IsFalse(b.TryConsume(100));
        }

        [Test]
        public void NoBurstAfterAStall()
        {
            var b = new FrameBudget(10f);
            Assert.IsTrue(b.TryConsume(0));
            Assert.IsTrue(b.TryConsume(5.0));        // after a 5 s stall: one estimate...
            Assert.IsFalse(b.TryConsume(5.01));      // ...not a burst of 50
            Assert.IsTrue(b.TryConsume(5.1));
        }
    }
}
