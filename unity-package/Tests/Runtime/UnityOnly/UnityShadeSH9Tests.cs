// Runs only inside Unity (needs the real engine): checks the C# packing against Unity's own
// SphericalHarmonicsL2 evaluation, and that RenderSettings accepts what the manager writes.
// tests/unity/run.sh only compile-checks this file against the API stub.
using NUnit.Framework;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight.Tests
{
    [TestFixture]
    public class UnityShadeSH9Tests
    {
        [Test]
        public void PackingMatchesSphericalHarmonicsL2Evaluate()
        {
            var rng = new System.Random(11);
            var dirs = new Vector3[64];
            var colors = new Color[64];
            for (int s = 0; s < 10; s++)
            {
                var u = TestUtil.RandomSh(rng);
                var sh = UnityShConversion.ToSphericalHarmonics(u);
                for (int i = 0; i < dirs.Length; i++) { var n = TestUtil.RandomUnitVector(rng); dirs[i] = new Vector3(n[0], n[1], n[2]); }
                sh.Evaluate(dirs, colors);
                var k = ShPacking.Pack(u);
                for (int i = 0; i < dirs.Length; i++)
                {
                    var mine = TestUtil.ShadeSH9(k, dirs[i].x, dirs[i].y, dirs[i].z);
                    Assert.AreEqual(colors[i].r, mine[0], 1e-4f);
                    Assert.AreEqual(colors[i].g, mine[1], 1e-4f);
                    Assert.AreEqual(colors[i].b, mine[2], 1e-4f);
                }
            }
        }

        [Test]
        public void AmbientProbeRoundTripsThroughRenderSettings()
        {
            var authoredMode = RenderSettings.ambientMode;
            var authored = RenderSettings.ambientProbe;
            try
            {
                var u = TestUtil.RandomSh(new System.Random(12));
                RenderSettings.ambientMode = AmbientMode.Skybox;
                RenderSettings.ambientProbe = UnityShConversion.ToSphericalHarmonics(u);
                var back = UnityShConversion.ToArray(RenderSettings.ambientProbe);
                for (int i = 0; i < 27; i++) Assert.AreEqual(u[i], back[i], 1e-6f);
            }
            finally
            {
                RenderSettings.ambientMode = authoredMode;
                RenderSettings.ambientProbe = authored;
            }
        }
    }
}
