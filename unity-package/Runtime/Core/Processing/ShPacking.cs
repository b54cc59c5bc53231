// SH packing into the seven float4 shader constants Unity's built-in render pipeline and URP read
// in ShadeSH9 / SampleSH9 (unity_SHAr, unity_SHAg, unity_SHAb, unity_SHBr, unity_SHBg, unity_SHBb,
// unity_SHC). Pure C#, no UnityEngine dependency, so it is unit-tested under mono.
//
// Input layout: the envlight SH contract's Unity form (src/sh.rs, "Unity"):
//   u[c*9 + i] == SphericalHarmonicsL2[c, i] == c_i * UNITY_SCALE[i]
// i.e. the basis constant and the Lambert convolution divided by pi are already folded in, so that
//   ShadeSH9(n) = sum_i u[c*9+i] * p_i(n),   p = 1, y, z, x, xy, yz, 3z^2-1, xz, x^2-y^2
// equals irradiance(n)/pi, the outgoing radiance of a white Lambertian surface.
//
// UnityCG.cginc evaluates that polynomial as
//   L0L1 = dot(unity_SHAr, float4(n, 1))                    (per channel)
//   L2   = dot(unity_SHBr, n.xyzz * n.yzzx) + unity_SHC.r * (n.x^2 - n.y^2)
// so the constant term of 3z^2-1 moves into SHA*.w and its z^2 factor (x3) into SHB*.z.
using System;

namespace EnvLight
{
    /// <summary>A plain float4 (no UnityEngine dependency); converts to Vector4 in the Unity layer.</summary>
    [Serializable]
    public struct Float4 : IEquatable<Float4>
    {
        public float x, y, z, w;

        public Float4(float x, float y, float z, float w)
        {
            this.x = x; this.y = y; this.z = z; this.w = w;
        }

        public bool Equals(Float4 o) { return x == o.x && y == o.y && z == o.z && w == o.w; }
        public override bool Equals(object obj) { return obj is Float4 && Equals((Float4)obj); }
        public override int GetHashCode() { return x.GetHashCode() ^ (y.GetHashCode() << 2) ^ (z.GetHashCode() >> 2) ^ (w.GetHashCode() << 1); }
        public override string ToString() { return string.Format("({0:G6}, {1:G6}, {2:G6}, {3:G6})", x, y, z, w); }
    }

    /// <summary>The seven shader constants that Unity derives from a SphericalHarmonicsL2.</summary>
    [Serializable]
    public struct ShShaderConstants
    {
        public Float4 SHAr, SHAg, SHAb, SHBr, SHBg, SHBb, SHC;

        /// <summary>Shader property names, in the order of <see cref="ToArray"/>.</summary>
        public static readonly string[] PropertyNames =
        {
            "unity_SHAr", "unity_SHAg", "unity_SHAb", "unity_SHBr", "unity_SHBg", "unity_SHBb", "unity_SHC"
        };

        public Float4[] ToArray()
        {
            return new[] { SHAr, SHAg, SHAb, SHBr, SHBg, SHBb, SHC };
        }
    }

    public static class ShPacking
    {
        /// <summary>Floats in a packed SH27 array.</summary>
        public const int ShFloats = 27;
        /// <summary>Coefficients per channel (bands 0..2).</summary>
        public const int ShCoeffs = 9;

        /// <summary>
        /// Packs Unity-form SH (<c>u[c*9+i] = SphericalHarmonicsL2[c,i]</c>) into the ShadeSH9 constants,
        /// exactly as Unity does for the ambient probe and for light probes.
        /// </summary>
        public static ShShaderConstants Pack(float[] unitySh)
        {
            CheckLength(unitySh);
            var k = new ShShaderConstants();
            k.SHAr = PackA(unitySh, 0);
            k.SHAg = PackA(unitySh, 1);
            k.SHAb = PackA(unitySh, 2);
            k.SHBr = PackB(unitySh, 0);
            k.SHBg = PackB(unitySh, 1);
            k.SHBb = PackB(unitySh, 2);
            // x^2 - y^2 of all three channels; w is unused by ShadeSH9 and set to 1 as Unity does.
            k.SHC = new Float4(unitySh[0 * 9 + 8], unitySh[1 * 9 + 8], unitySh[2 * 9 + 8], 1f);
            return k;
        }

        // Constant + linear: swizzled to (x, y, z, constant) so the shader can dot with (n, 1).
        // The constant absorbs -1 * coefficient of (3z^2 - 1).
        static Float4 PackA(float[] u, int c)
        {
            int o = c * 9;
            return new Float4(u[o + 3], u[o + 1], u[o + 2], u[o + 0] - u[o + 6]);
        }

        // Quadratic: matches vB = n.xyzz * n.yzzx = (xy, yz, z^2, zx); z^2 carries 3 * coefficient of (3z^2 - 1).
        static Float4 PackB(float[] u, int c)
        {
            int o = c * 9;
            return new Float4(u[o + 4], u[o + 5], 3f * u[o + 6], u[o + 7]);
        }

        /// <summary>
        /// Evaluates Unity-form SH at unit normal n directly from the basis polynomials
        /// (= ShadeSH9 without the final colour-space conversion). Used by the inspector preview.
        /// </summary>
        public static void EvaluateUnitySh(float[] unitySh, float nx, float ny, float nz, float[] rgb)
        {
            CheckLength(unitySh);
            if (rgb == null || rgb.Length < 3) throw new ArgumentException("rgb must hold 3 floats", "rgb");
            float p0 = 1f, p1 = ny, p2 = nz, p3 = nx, p4 = nx * ny, p5 = ny * nz, p6 = 3f * nz * nz - 1f, p7 = nx * nz, p8 = nx * nx - ny * ny;
            for (int c = 0; c < 3; c++)
            {
                int o = c * 9;
                rgb[c] = u(unitySh, o, 0) * p0 + u(unitySh, o, 1) * p1 + u(unitySh, o, 2) * p2 + u(unitySh, o, 3) * p3
                       + u(unitySh, o, 4) * p4 + u(unitySh, o, 5) * p5 + u(unitySh, o, 6) * p6 + u(unitySh, o, 7) * p7
                       + u(unitySh, o, 8) * p8;
            }
        }

        static float u(float[] a, int o, int i) { return a[o + i]; }

        /// <summary>Linear interpolation of two SH27 arrays into <paramref name="result"/> (may alias a or b).</summary>
        public static void Lerp(float[] a, float[] b, float t, float[] result)
        {
            CheckLength(a); CheckLength(b); CheckLength(result);
            for (int i = 0; i < ShFloats; i++) result[i] = a[i] + (b[i] - a[i]) * t;
        }

        /// <summary>Multiplies every coefficient by k in place.</summary>
        public static void Scale(float[] sh, float k)
        {
            CheckLength(sh);
            for (int i = 0; i < ShFloats; i++) sh[i] *= k;
        }

        public static bool IsFinite(float[] values)
        {
            if (values == null) return false;
            for (int i = 0; i < values.Length; i++)
                if (float.IsNaN(values[i]) || float.IsInfinity(values[i])) return false;
            return true;
        }

        /// <summary>
        /// Mean radiance over the sphere, per channel, of Unity-form SH: the band-0 coefficient
        /// (c_0 * Y_0 = (4 pi mean * Y_0) * Y_0 = mean, since Y_0^2 = 1/(4 pi)).
        /// </summary>
        public static void MeanRadiance(float[] unitySh, float[] rgb)
        {
            CheckLength(unitySh);
            rgb[0] = unitySh[0]; rgb[1] = unitySh[9]; rgb[2] = unitySh[18];
        }

        /// <summary>Throws unless <paramref name="sh"/> holds exactly 27 floats.</summary>
        public static void CheckLengthPublic(float[] sh) { CheckLength(sh); }

        internal static void CheckLength(float[] sh)
        {
            if (sh == null) throw new ArgumentNullException("sh");
            if (sh.Length != ShFloats) throw new ArgumentException("SH arrays hold exactly 27 floats (sh[c*9+i])", "sh");
        }
    }
}
