// Helpers shared by the tests that run both under mono (tests/unity/run.sh) and in the Unity Test
// Framework. No UnityEngine dependency.
using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    internal static class TestUtil
    {
        /// <summary>
        /// The environment variable <paramref name="name"/> (set by tests/unity/run.sh); when it is unset or
        /// empty the test is ignored with "NAME not set" (and " (<paramref name="why"/>)" when given).
        /// </summary>
        public static string EnvOrIgnore(string name, string why = null)
        {
            var value = Environment.GetEnvironmentVariable(name);
            if (string.IsNullOrEmpty(value)) Assert.Ignore(name + " not set" + (why == null ? "" : " (" + why + ")"));
            return value;
        }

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
    
        // ---- test oracle for rotations (Hamilton product, v' = q v q^-1: UnityEngine.Quaternion's and
        // glam's convention). The package has no C# rotation code any more (the native library owns
        // world space); these exist only to state expected results.

        public static float[] AngleAxis(float degrees, float ax, float ay, float az)
        {
            double h = degrees * Math.PI / 360.0, s = Math.Sin(h);
            return new[] { (float)(ax * s), (float)(ay * s), (float)(az * s), (float)Math.Cos(h) };
        }

        public static float[] Multiply(float[] a, float[] b)
        {
            return new[]
            {
                a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
                a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
                a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
                a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
            };
        }

        public static float[] Rotate(float[] q, float[] v)
        {
            double n = Math.Sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2] + (double)q[3] * q[3]);
            double x = q[0] / n, y = q[1] / n, z = q[2] / n, w = q[3] / n;
            double tx = 2.0 * (y * v[2] - z * v[1]), ty = 2.0 * (z * v[0] - x * v[2]), tz = 2.0 * (x * v[1] - y * v[0]);
            return new[]
            {
                (float)(v[0] + w * tx + (y * tz - z * ty)),
                (float)(v[1] + w * ty + (z * tx - x * tz)),
                (float)(v[2] + w * tz + (x * ty - y * tx)),
            };
        }

        /// <summary>A frame (top row first) of uniform <paramref name="background"/> with a bright square lamp of side <paramref name="size"/> centred at (cx, cy) pixels.</summary>
        public static byte[] LampFrame(int w, int h, int cx, int cy, int size, byte background, byte lamp)
        {
            var px = new byte[w * h * 4];
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++)
                {
                    bool on = Math.Abs(x - cx) * 2 < size && Math.Abs(y - cy) * 2 < size;
                    byte v = on ? lamp : background;
                    int o = (y * w + x) * 4; px[o] = v; px[o + 1] = v; px[o + 2] = v; px[o + 3] = 255;
                }
            return px;
        }
    }
}
