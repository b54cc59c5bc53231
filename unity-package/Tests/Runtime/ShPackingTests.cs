// The SH packing must reproduce Unity's ShadeSH9: for random SH and normals, the seven packed
// constants evaluated with UnityCG.cginc's formula equal the native irradiance / pi (after
// envlight_sh_to_unity). The first tests need no native library; the cross-check needs it.
using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class ShPackingTests
    {
        [Test]
        public void ConstantAmbientShadesToItsColourEverywhere()
        {
            // SphericalHarmonicsL2.AddAmbientLight(c) stores c in [ch, 0]; ShadeSH9 must return c.
            var u = new float[27];
            u[0] = 0.25f; u[9] = 0.5f; u[18] = 0.75f;
            var k = ShPacking.Pack(u);
            var rng = new Random(1);
            for (int t = 0; t < 50; t++)
            {
                var n = TestUtil.RandomUnitVector(rng);
                var rgb = TestUtil.ShadeSH9(k, n[0], n[1], n[2]);
                Assert.AreEqual(0.25f, rgb[0], 1e-6f);
                Assert.AreEqual(0.5f, rgb[1], 1e-6f);
                Assert.AreEqual(0.75f, rgb[2], 1e-6f);
            }
        }

        [Test]
        public void EachCoefficientLandsInItsUnityConstant()
        {
            // Published mapping (Unity's GetShaderConstantsFromNormalizedSH): SHA = (L[3], L[1], L[2], L[0] - L[6]),
            // SHB = (L[4], L[5], 3 L[6], L[7]), SHC = (L_r[8], L_g[8], L_b[8], 1).
            var u = new float[27];
            for (int i = 0; i < 27; i++) u[i] = 1 + i;   // distinct values: 1..27
            var k = ShPacking.Pack(u);
            Assert.AreEqual(new Float4(4, 2, 3, 1 - 7), k.SHAr);
            Assert.AreEqual(new Float4(13, 11, 12, 10 - 16), k.SHAg);
            Assert.AreEqual(new Float4(22, 20, 21, 19 - 25), k.SHAb);
            Assert.AreEqual(new Float4(5, 6, 21, 8), k.SHBr);
            Assert.AreEqual(new Float4(14, 15, 48, 17), k.SHBg);
            Assert.AreEqual(new Float4(23, 24, 75, 26), k.SHBb);
            Assert.AreEqual(new Float4(9, 18, 27, 1), k.SHC);
        }

        [Test]
        public void PackedConstantsEvaluateTheUnityPolynomial()
        {
            // ShadeSH9(pack(u), n) == sum_i u[i] p_i(n) with p = 1, y, z, x, xy, yz, 3z^2-1, xz, x^2-y^2.
            var rng = new Random(2);
            var viaPoly = new float[3];
            for (int s = 0; s < 20; s++)
            {
                var u = TestUtil.RandomSh(rng);
                var k = ShPacking.Pack(u);
                for (int t = 0; t < 50; t++)
                {
                    var n = TestUtil.RandomUnitVector(rng);
                    var viaShader = TestUtil.ShadeSH9(k, n[0], n[1], n[2]);
                    ShPacking.EvaluateUnitySh(u, n[0], n[1], n[2], viaPoly);
                    for (int c = 0; c < 3; c++) Assert.AreEqual(viaPoly[c], viaShader[c], 1e-5f);
                }
            }
        }

        [Test]
        public void PackedConstantsMatchNativeIrradianceOverPi()
        {
            // THE key test: contract SH -> envlight_sh_to_unity -> C# packing -> ShadeSH9
            // must equal envlight_sh_irradiance / pi, for random SH and random normals.
            var rng = new Random(3);
            int checkedCount = 0;
            double worst = 0;
            for (int s = 0; s < 25; s++)
            {
                var sh = TestUtil.RandomSh(rng);
                var k = ShPacking.Pack(Native.ShToUnity(sh));
                for (int t = 0; t < 40; t++)
                {
                    var n = TestUtil.RandomUnitVector(rng);
                    var e = Native.ShIrradiance(sh, n);
                    var shaded = TestUtil.ShadeSH9(k, n[0], n[1], n[2]);
                    for (int c = 0; c < 3; c++)
                    {
                        double expected = e[c] / Math.PI;
                        double err = Math.Abs(shaded[c] - expected);
                        worst = Math.Max(worst, err);
                        Assert.AreEqual(expected, shaded[c], 2e-5 * (1 + Math.Abs(expected)),
                            string.Format("sh #{0}, n=({1},{2},{3}), channel {4}", s, n[0], n[1], n[2], c));
                        checkedCount++;
                    }
                }
            }
            Assert.AreEqual(25 * 40 * 3, checkedCount);
            Console.WriteLine("ShadeSH9 vs irradiance/pi: worst abs error {0:E2} over {1} values", worst, checkedCount);
        }

        [Test]
        public void PackingRejectsWrongLengths()
        {
            Assert.Throws<ArgumentException>(() => ShPacking.Pack(new float[26]));
            Assert.Throws<ArgumentNullException>(() => ShPacking.Pack(null));
        }
    }
}
