// Helpers shared by the tests that run both under mono (tests/unity/run.sh) and in the Unity Test
// Framework. No UnityEngine dependency.
using System;

namespace EnvLight.Tests
{
    internal static class TestUtil
    {
        /// <summary>
        /// ShadeSH9 as written in UnityCG.cginc (SHEvalLinearL0L1 + SHEvalLinearL2), transcribed
        /// independently of ShPacking so the test checks the packing against Unity's shader formula:
        ///   x.r = dot(unity_SHAr, float4(n, 1))
        ///   vB = n.xyzz * n.yzzx;  x1.r = dot(unity_SHBr, vB)
        ///   vC = n.x*n.x - n.y*n.y; x2 = unity_SHC.rgb * vC
        /// (linear colour space, so no LinearToGammaSpace at the end).
        /// </summary>
        public static float[] ShadeSH9(ShShaderConstants k, float nx, float ny, float nz)
        {
            float[] n4 = { nx, ny, nz, 1f };
            float[] vB = { nx * ny, ny * nz, nz * nz, nz * nx };
            float vC = nx * nx - ny * ny;
            return new[]
            {
                Dot(k.SHAr, n4) + Dot(k.SHBr, vB) + k.SHC.x * vC,
                Dot(k.SHAg, n4) + Dot(k.SHBg, vB) + k.SHC.y * vC,
                Dot(k.SHAb, n4) + Dot(k.SHBb, vB) + k.SHC.z * vC,
            };
        }

        static float Dot(Float4 a, float[] b) { return a.x * b[0] + a.y * b[1] + a.z * b[2] + a.w * b[3]; }

        public static float[] RandomUnitVector(Random rng)
        {
            while (true)
            {
                double x = rng.NextDouble() * 2 - 1, y = rng.NextDouble() * 2 - 1, z = rng.NextDouble() * 2 - 1;
                double n = Math.Sqrt(x * x + y * y + z * z);
                if (n > 0.1 && n <= 1.0) return new[] { (float)(x / n), (float)(y / n), (float)(z / n) };
            }
        }

        public static float[] RandomQuaternion(Random rng)
        {
            while (true)
            {
                double x = rng.NextDouble() * 2 - 1, y = rng.NextDouble() * 2 - 1, z = rng.NextDouble() * 2 - 1, w = rng.NextDouble() * 2 - 1;
                double n = Math.Sqrt(x * x + y * y + z * z + w * w);
                if (n > 0.1 && n <= 1.0) return new[] { (float)(x / n), (float)(y / n), (float)(z / n), (float)(w / n) };
            }
        }

        /// <summary>Random SH27 (contract layout): coefficients in [-1, 1], a DC term in [0, 3].</summary>
        public static float[] RandomSh(Random rng)
        {
            var sh = new float[27];
            for (int i = 0; i < 27; i++) sh[i] = (float)(rng.NextDouble() * 2 - 1);
            for (int c = 0; c < 3; c++) sh[c * 9] = (float)(rng.NextDouble() * 3);
            return sh;
        }

        public static float MaxAbs(float[] a)
        {
            float m = 0f;
            foreach (var v in a) m = Math.Max(m, Math.Abs(v));
            return m;
        }

        /// <summary>A synthetic RGBA8 frame, top row first: rows above <paramref name="splitRow"/> get top, the rest bottom.</summary>
        public static byte[] TwoToneFrame(int w, int h, int splitRow, byte[] top, byte[] bottom)
        {
            var px = new byte[w * h * 4];
            for (int y = 0; y < h; y++)
            {
                var c = y < splitRow ? top : bottom;
                for (int x = 0; x < w; x++)
                {
                    int o = (y * w + x) * 4;
                    px[o] = c[0]; px[o + 1] = c[1]; px[o + 2] = c[2]; px[o + 3] = 255;
                }
            }
            return px;
        }

        /// <summary>The same pixels with the row order reversed (top-first <-> bottom-first).</summary>
        public static byte[] FlipRows(byte[] px, int w, int h)
        {
            var o = new byte[px.Length];
            int row = w * 4;
            for (int y = 0; y < h; y++) Buffer.BlockCopy(px, y * row, o, (h - 1 - y) * row, row);
            return o;
        }
    }
}
